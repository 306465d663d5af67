"""A first fit of one sensor log (:mod:`.sensorlog`) through the IMU and barometer model (:mod:`.imu`): the
declared aerodynamic model held, a throw's release, the board's place and the row period fitted. It is a
small, separate residual function, not yet part of the selection loop (:mod:`.select`).

Parameters (in this order; ``FIT_NAMES``):

* the release: ``speed`` (m/s), ``spin`` (rad/s, > 0 clockwise from above), ``pitch``, ``roll``, ``aoa`` (deg),
  ``height`` (m), and the wobble at release ``wobble_x``, ``wobble_y`` (rad/s, body axes: the thesis's
  release has none, a hand's has);
* the board: ``r`` (m off the axis), ``direction`` (rad, of the offset in the board's axes) and ``tilt_x``,
  ``tilt_y`` (rad, :class:`.imu.ImuMount`), shared by a board's throws; ``phase`` (rad), the throw's spin
  angle at release;
* ``p0`` (Pa at z = 0), and ``period`` (s per row, within the sensor's declared bounds) unless given;
* any aerodynamic coefficients named in ``coefficients`` (e.g. ``CNr``).

The residual of each channel is divided by ``scale`` (default: the flight's rest noise, :func:`.imu.rest_noise`,
floored at :data:`NOISE_FLOOR`, the quantization's LSB / sqrt 12) and whitened (the filters correlate the
noise from row to row, :func:`.imu.noise_correlation`; the barometer counts once per reading), so its sum
of squares is a chi^2 when the model is right, and ``std`` is the Gauss-Newton estimate
``sqrt(diag((J^T J)^-1) chi^2 / dof)``. One more term ties the flight to the log's landing: the centre of mass
reaches the ground half a row after ``impact_row``, within :data:`LANDING_M`. Gaussian priors on any parameter
(``priors``) add one row each, ``(value - mean) / std``: the fit is then a MAP estimate.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator, Mapping
from concurrent.futures import Executor
from contextlib import closing
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from frisbee_gym.physics import PARAM_INDEX, Air, Disc, get_model, param_matrix

from .imu import FlightStart, ImuMount, LogTiming, noise_correlation, predict_rows, release_state, rest_noise
from .priors import checked_prior
from .sensorlog import SensorFlight, SensorSpec, rows_per_reading
from .solver import one_blas_thread

#: chi^2 per degree of freedom at which a phase start of :func:`fit_sensor_flight` is taken to have reached the
#: noise, so that the remaining phases are not tried
AT_NOISE = 1.5
LANDING_M = 0.05  # m: the height at the impact is known to half a row of descent (3 m/s x 6 ms) and a disc's radius
RELEASE_NAMES = ("speed", "spin", "pitch", "roll", "aoa", "height", "wobble_x", "wobble_y")
FIT_NAMES = RELEASE_NAMES + ("r", "direction", "tilt_x", "tilt_y", "phase", "p0", "period")
#: the smallest per-row scale of a channel: quantization (0.488 mg, 0.14 deg/s over sqrt 12) and 0.1 Pa
NOISE_FLOOR = np.array([0.488e-3 * 9.80665 / math.sqrt(12)] * 3 + [math.radians(0.14) / math.sqrt(12)] * 3 + [0.1])
_LO = {"speed": 2.0, "pitch": -60.0, "roll": -180.0, "aoa": -40.0, "height": 0.1, "wobble_x": -20.0,
       "wobble_y": -20.0, "r": 0.0, "direction": -4 * math.pi, "phase": -4 * math.pi, "tilt_x": -0.2,
       "tilt_y": -0.2}
_HI = {"speed": 35.0, "pitch": 60.0, "roll": 180.0, "aoa": 40.0, "height": 4.0, "wobble_x": 20.0,
       "wobble_y": 20.0, "r": 0.1, "direction": 4 * math.pi, "phase": 4 * math.pi, "tilt_x": 0.2, "tilt_y": 0.2}
_XSCALE = {"speed": 1.0, "spin": 1.0, "pitch": 2.0, "roll": 2.0, "aoa": 2.0, "height": 0.2, "wobble_x": 0.5,
           "wobble_y": 0.5, "r": 1e-3, "direction": 0.1, "phase": 0.1, "p0": 5.0, "period": 1e-4, "tilt_x": 0.002,
           "tilt_y": 0.002}


@dataclass(frozen=True)
class SensorFit:
    """One flight's fit. ``values``/``std`` follow ``names``; ``rms`` (7,) is each channel's rms misfit over
    the flight rows, SI; ``predicted`` (M, 7) the model's log; ``chi2`` the scaled sum of squares."""

    names: tuple[str, ...]
    values: np.ndarray
    std: np.ndarray
    rms: np.ndarray
    predicted: np.ndarray
    chi2: float
    dof: int
    nfev: int
    success: bool
    #: posterior over prior std of each parameter with a prior (``priors`` of :func:`fit_sensor_flight`)
    prior_ratio: dict[str, float] = field(default_factory=dict)

    def value(self, name: str) -> float:
        return float(self.values[self.names.index(name)])

    def sigma(self, name: str) -> float:
        return float(self.std[self.names.index(name)])


def bounds(names: tuple[str, ...], spec: SensorSpec, *, spin: float) -> tuple[np.ndarray, np.ndarray]:
    """The physical bounds of the parameters ``names``: the release's and the board's (:data:`_LO`,
    :data:`_HI`), the period within the sensor's declared bounds, the spin within 15 rad/s of ``spin`` (the
    gyro's at release)."""
    lo = np.array([_LO.get(n, -np.inf) for n in names])
    hi = np.array([_HI.get(n, np.inf) for n in names])
    if "period" in names:
        k = names.index("period")
        lo[k], hi[k] = spec.sample_period
    k = names.index("spin")
    lo[k], hi[k] = spin - 15.0, spin + 15.0
    return lo, hi


def inside(u0: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``u0`` moved just inside its bounds (1e-9 of each finite range), where a bounded solver can start."""
    with np.errstate(invalid="ignore"):
        margin = np.where(np.isfinite(hi - lo), 1e-9 * (hi - lo), 0.0)
    return np.clip(u0, lo + margin, hi - margin)


def gauss_newton_std(J: np.ndarray, chi2: float, dof: int) -> np.ndarray:
    """The parameters' standard deviations ``sqrt(diag((J^T J)^-1) chi^2 / dof)`` (NaN where J^T J is singular)."""
    try:
        cov = np.linalg.inv(J.T @ J) * chi2 / dof
    except np.linalg.LinAlgError:
        return np.full(J.shape[1], np.nan)
    return np.sqrt(np.clip(np.diag(cov), 0.0, None))


ANGLES = ("direction", "phase")  # radians, reported in (-pi, pi]


def wrap_angles(names: tuple[str, ...], values: np.ndarray) -> np.ndarray:
    """``values`` with the angles among ``names`` (:data:`ANGLES`) wrapped into (-pi, pi]."""
    out = np.array(values, dtype=float)
    for n in ANGLES:
        if n in names:
            k = names.index(n)
            out[k] = math.pi - (math.pi - out[k]) % (2 * math.pi)
    return out


def _whitened(r: np.ndarray, rho: np.ndarray, reads: np.ndarray) -> np.ndarray:
    """The scaled residual rows ``r`` (H, 7) made white: each IMU channel's first-order autoregressive noise
    (row-to-row correlation ``rho``) undone, ``(r[n] - rho r[n-1]) / sqrt(1 - rho^2)``; the barometer taken
    at its reading rows ``reads`` only (held rows repeat a reading's noise) and undone across readings.
    Missing values give zeros."""
    w = r[:, :6].copy()
    w[1:] = (r[1:, :6] - rho[:6] * r[:-1, :6]) / np.sqrt(1.0 - rho[:6] ** 2)
    b = r[reads, 6].copy()
    b[1:] = (b[1:] - rho[6] * b[:-1]) / math.sqrt(1.0 - rho[6] ** 2)
    return np.nan_to_num(np.concatenate([w.ravel(), b]), nan=0.0)


def _invariants(rows: np.ndarray) -> np.ndarray:
    """(M, 5) per row: |a_xy|, az, |g_xy|, gz, p."""
    return np.column_stack([np.hypot(rows[:, 0], rows[:, 1]), rows[:, 2], np.hypot(rows[:, 3], rows[:, 4]),
                            rows[:, 5], rows[:, 6]])


def _timing(flight: SensorFlight, spec: SensorSpec, period: float) -> LogTiming:
    """The flight's rows in time for fitting: the IMU interpolated at half an IMU period's delay, the
    barometer read at the rows where the log's pressure changes (both smooth in the period)."""
    p = flight.data[:, 6]
    ok = np.isfinite(p)
    rows = np.nonzero(ok)[0]
    change = rows[1:][np.diff(p[ok]) != 0]
    return LogTiming(sample_period=period, release_row=flight.release_row, imu_delay=0.5 / spec.imu_rate_hz,
                     baro_rows=tuple(int(k) for k in change))


def _check_hold(flight: SensorFlight, spec: SensorSpec) -> None:
    """Warn where the log's pressure changes far more often than the sensor reads its barometer: each change
    is taken as a reading (:func:`_timing`), so held rows that differ (e.g. perturbed row by row) would make
    every row a reading and the barometer's model wrong (issue 19's checks did this once)."""
    per = rows_per_reading(flight.data[:, 6])
    if spec.baro_every > 1 and per is not None and per < 0.5 * spec.baro_every:
        warnings.warn(f"flight {flight.name!r}: the pressure changes every {per:.3g} rows on average, but the sensor "
                      f"reads its barometer every {spec.baro_every} rows; each change is taken as a reading (were "
                      "the held rows changed one by one?)", stacklevel=3)


class FlightResidual:
    """One flight's rows through the sensor model, by parameter name: what :func:`fit_sensor_flight` and
    the joint fit of several flights (:mod:`.imujoint`) both minimise.

    Args:
        flight: with ``release_row`` and ``impact_row`` set (and ``rest`` for the default scale).
        spec: the sensor's declared facts.
        model: the declared model (held but for ``coefficients``).
        disc: the disc (default the thesis's Ultrastar).
        air: the air (default standard, still).
        period: the row period, s, if known; None: a parameter (``period``).
        coefficients: aerodynamic coefficients that are parameters.
        scale: (7,) per-channel residual scale; default the flight's rest noise, floored at
            :data:`NOISE_FLOOR`.
        rtol: the flight core's tolerance.

    Raises:
        ValueError: a flight without release or impact rows.
    """

    def __init__(self, flight: SensorFlight, *, spec: SensorSpec, model="hummel-long", disc: Disc | None = None,
                 air: Air | None = None, period: float | None = None, coefficients: tuple[str, ...] = (),
                 scale: np.ndarray | None = None, rtol: float = 1e-8) -> None:
        if flight.release_row is None or flight.impact_row is None:
            raise ValueError(f"flight {flight.name!r} has no release_row or impact_row to fit between")
        self.flight, self.spec, self.period, self.coefficients, self.rtol = flight, spec, period, coefficients, rtol
        self.disc = disc or Disc()
        self.air = air or Air()
        self.model = get_model(model) if isinstance(model, str) else model
        self.r0, self.r1 = flight.release_row, flight.impact_row
        self.data = flight.data[: self.r1 + 1]
        self.sig = (np.maximum(rest_noise(flight).std, NOISE_FLOOR) if scale is None
                    else np.asarray(scale, dtype=float))
        self.P_base = param_matrix(self.model, self.disc, self.air)
        self.start = FlightStart(accel=tuple(self.data[self.r0, :3]), pressure=float(self.data[self.r0, 6]))
        _check_hold(flight, spec)
        reads = _timing(flight, spec, 1.0).baro_rows
        self.reads = np.concatenate([[self.r0], [k for k in reads if self.r0 < k <= self.r1]]).astype(int)
        self.inv_data = _invariants(self.data[self.r0:])
        self.inv_sig = np.array([self.sig[0], self.sig[2], self.sig[3], self.sig[5], self.sig[6]])

    @property
    def names(self) -> tuple[str, ...]:
        """The flight's parameters, :data:`FIT_NAMES` order (``period`` only without a clock), then the
        coefficients."""
        return FIT_NAMES[:-1] + (("period",) if self.period is None else ()) + tuple(self.coefficients)

    def predict(self, v: Mapping[str, float]) -> tuple[np.ndarray, float]:
        """The model's rows up to the impact row (r1 + 1, 7) and the centre of mass's height half a row after it."""
        P = self.P_base.copy()
        for c in self.coefficients:
            P[:, PARAM_INDEX[c]] = v[c]
        y0 = release_state(*(v[n] for n in RELEASE_NAMES))
        mount = ImuMount(offset=(v["r"] * math.cos(v["direction"]), v["r"] * math.sin(v["direction"]), 0.0),
                         z_up=self.spec.sensor_z_up, tilt=(v["tilt_x"], v["tilt_y"])).turned(v["phase"])
        tim = _timing(self.flight, self.spec, v["period"] if self.period is None else self.period)
        rows, z = predict_rows(y0, self.r1 + 2, timing=tim, mount=mount, spec=self.spec, model=self.model, params=P,
                               disc=self.disc, air=self.air, p0=v["p0"], start=self.start, rtol=self.rtol,
                               with_height=True)
        return rows[: self.r1 + 1], 0.5 * (z[self.r1] + z[self.r1 + 1])

    def misfit(self, v: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
        """The model's rows (:meth:`predict`) and each channel's rms misfit over the flight rows, SI (7,)."""
        pred = self.predict(v)[0]
        return pred, np.sqrt(np.nanmean((pred[self.r0:] - self.data[self.r0:]) ** 2, axis=0))

    def residual(self, v: Mapping[str, float], h: int | None = None) -> np.ndarray:
        """The whitened, scaled residual of the rows from the release to row ``h`` (None: to the impact,
        the landing term included)."""
        h = self.r1 + 1 if h is None else h
        rho = noise_correlation(self.spec, v["period"] if self.period is None else self.period)
        rows, z_land = self.predict(v)
        land = [z_land / LANDING_M] if h > self.r1 else []
        r0 = self.r0
        return np.concatenate([_whitened((rows[r0:h] - self.data[r0:h]) / self.sig, rho,
                                         self.reads[self.reads < h] - r0), land])

    def invariant_residual(self, v: Mapping[str, float], h: int | None = None) -> np.ndarray:
        """The scaled residual of what neither the spin angle nor the board's direction changes (|a_xy|, az,
        |g_xy|, gz, p), rows from the release to ``h``."""
        h = self.r1 + 1 if h is None else h
        rows, z_land = self.predict(v)
        land = [z_land / LANDING_M] if h > self.r1 else []
        return np.concatenate([np.nan_to_num((_invariants(rows[self.r0:h]) - self.inv_data[:h - self.r0])
                                             / self.inv_sig, nan=0.0).ravel(), land])


def guess_start(flight: SensorFlight, spec: SensorSpec) -> dict[str, float]:
    """A first guess of a throw's parameters from its log alone, for :func:`fit_sensor_flight`.

    * ``r`` and ``direction``: the centripetal specific force ``-omega^2 r`` in the board's plane, over
      the 25 rows after the first 5 of the flight (the board's axes are the sensor's, y and z turned over
      when it is mounted upside down);
    * ``roll``: 5 deg right side up, 175 deg inverted, by the sign of the normal specific force (the lift
      pushes along the disc's top normal);
    * ``speed`` 12 m/s, ``pitch`` 8 deg, ``aoa`` 0, ``height`` 1 m (the thesis's backhand, Sec. 4.3); the
      spin, ``p0`` and ``period`` are :func:`fit_sensor_flight`'s defaults (the gyro's, the barometer's,
      the declared bounds' middle).

    Raises:
        ValueError: a flight without release or impact rows, or with no finite in-flight rows.
    """
    if flight.release_row is None or flight.impact_row is None:
        raise ValueError(f"flight {flight.name!r} has no release_row or impact_row to guess from")
    r0, r1 = flight.release_row, flight.impact_row
    early = flight.data[r0 + 5:min(r0 + 30, r1)]
    ok = np.all(np.isfinite(early[:, [0, 1, 5]]), axis=1)
    if not np.any(ok):
        raise ValueError(f"flight {flight.name!r}: no finite accelerometer and gyro rows after the release")
    ax, ay, gz = early[ok, 0], early[ok, 1], early[ok, 5]
    w2 = float(np.median(gz) ** 2)
    r = float(np.clip(np.median(np.hypot(ax, ay)) / max(w2, 1.0), 0.002, 0.09))
    ang = np.arctan2(-ay, -ax)
    direction = spec.sensor_z_up * math.atan2(float(np.mean(np.sin(ang))), float(np.mean(np.cos(ang))))
    normal = spec.sensor_z_up * float(np.nanmedian(flight.data[r0:r1 + 1, 2]))
    return dict(speed=12.0, pitch=8.0, roll=5.0 if normal >= 0 else 175.0, aoa=0.0, height=1.0, r=r,
                direction=direction)


@dataclass(frozen=True)
class PriorRows:
    """Gaussian priors as residual rows ``(u[idx] - mean) / std``, in the data's chi^2 units, linear in the
    solver's ``z = (u - u0) / xs``: ``rows(z) = c + jac @ z``. One sensor fit's (:func:`fit_sensor_flight`)
    or several logs' (:mod:`.imujoint`)."""

    idx: np.ndarray
    names: tuple[str, ...]
    std: np.ndarray
    c: np.ndarray  # rows at z = 0
    jac: np.ndarray  # (n_priors, n)

    @classmethod
    def at(cls, idx: list[int], names: list[str], pairs: list[tuple[float, float]], u0: np.ndarray,
           xs: np.ndarray) -> PriorRows:
        """The rows of priors ``pairs[k] = (mean, std)`` on the parameters ``u[idx[k]]``, labelled ``names[k]``."""
        idx_a = np.array(idx, dtype=int)
        mean = np.array([m for m, _ in pairs], dtype=float)
        std = np.array([sd for _, sd in pairs], dtype=float)
        jac = np.zeros((len(idx_a), len(u0)))
        jac[np.arange(len(idx_a)), idx_a] = xs[idx_a] / std if len(idx_a) else 0.0
        return cls(idx=idx_a, names=tuple(names), std=std, c=(u0[idx_a] - mean) / std, jac=jac)

    def rows(self, z: np.ndarray) -> np.ndarray:
        return self.c + self.jac @ z


def _prior_rows(names: tuple[str, ...], priors: Mapping[str, tuple[float, float]] | None, u0: np.ndarray,
                xs: np.ndarray) -> PriorRows:
    """The priors checked (:func:`.priors.checked_prior`) against the fit's parameters, as rows."""
    items = {k: checked_prior(k, v) for k, v in (priors or {}).items()}
    unknown = [k for k in items if k not in names]
    if unknown:
        raise ValueError(f"prior {unknown[0]}: not a parameter of this fit; choose from {', '.join(names)}")
    keys = [n for n in names if n in items]
    return PriorRows.at([names.index(k) for k in keys], keys, [items[k] for k in keys], u0, xs)


def _continuation(fr: FlightResidual, names: tuple[str, ...], u0: np.ndarray, xs: np.ndarray, horizons: tuple[int, ...],
                  max_nfev: int, prior: PriorRows, free: np.ndarray | None, z: np.ndarray, zl: np.ndarray,
                  zh: np.ndarray):
    """One start of :func:`fit_sensor_flight`: least squares over the growing ``horizons``, on the invariant
    channels (``free``: the parameters solved for, the others held at ``u0``) or on every channel (None),
    the priors' rows after the data's. Returns the last horizon's result and one progress line per horizon
    (a top-level function: a worker process runs it)."""
    r0 = fr.r0
    if free is None:
        def fun(zz, h):
            return np.concatenate([fr.residual(dict(zip(names, u0 + xs * zz, strict=True)), h), prior.rows(zz)])
    else:
        def fun(zf, h):
            zz = np.zeros(len(names))
            zz[free] = zf
            return np.concatenate([fr.invariant_residual(dict(zip(names, u0 + xs * zz, strict=True)), h),
                                   prior.rows(zz)])
    lines = []
    with one_blas_thread():
        for h in horizons:
            res = least_squares(fun, z, bounds=(zl, zh), max_nfev=max_nfev, args=(h,))
            z = res.x
            lines.append(f"  rows to {h - r0}: chi2 {2 * res.cost:.4g}, {res.nfev} evaluations")
    return res, lines


@dataclass(frozen=True)
class _Runs:
    """What every start of one :func:`fit_sensor_flight` shares, and where the starts run."""

    fr: FlightResidual
    names: tuple[str, ...]
    u0: np.ndarray
    xs: np.ndarray
    horizons: tuple[int, ...]
    max_nfev: int
    pool: Executor | None
    prior: PriorRows

    def solve_each(self, starts: list[np.ndarray], *, free: np.ndarray | None, zl: np.ndarray, zh: np.ndarray
                   ) -> Iterator:
        """:func:`_continuation` from each start, yielded in the starts' order. With a pool every start is
        submitted at once; those not begun when the caller stops reading are cancelled."""
        head = (self.fr, self.names, self.u0, self.xs, self.horizons, self.max_nfev, self.prior, free)
        if self.pool is None or len(starts) < 2:
            for z in starts:
                yield _continuation(*head, z, zl, zh)
            return
        futures = [self.pool.submit(_continuation, *head, z, zl, zh) for z in starts]
        try:
            for f in futures:
                yield f.result()
        finally:
            for f in futures:
                f.cancel()


def fit_sensor_flight(flight: SensorFlight, *, spec: SensorSpec, guess: dict[str, float],
                      model="hummel-long", disc: Disc | None = None, air: Air | None = None,
                      period: float | None = None, coefficients: tuple[str, ...] = (),
                      scale: np.ndarray | None = None, rtol: float = 1e-8, max_nfev: int = 200,
                      n_phases: int = 12, n_periods: int = 4, horizon_rows: tuple[int, ...] = (40, 80, 160),
                      pool: Executor | None = None, log=None,
                      priors: Mapping[str, tuple[float, float]] | None = None) -> SensorFit:
    """Fit one flight's rows from its release to its impact (:data:`FIT_NAMES`, module docstring).

    Args:
        flight: with ``release_row`` and ``impact_row`` set (and ``rest`` for the default scale).
        spec: the sensor's declared facts (ranges, filters, barometer, period bounds).
        guess: starting values by name; the release's, ``r`` and ``direction`` are needed; ``spin`` defaults
            to the gyro's at release, ``p0`` to the barometer's plus ``rho g height``, ``period`` to the bounds'
            middle, the wobble and ``phase`` to 0, a coefficient to the model's.
        model: the declared model (held but for ``coefficients``).
        disc: the disc (default the thesis's Ultrastar).
        air: the air (default standard, still).
        period: the row period, s, if known (a clock); None: fitted within ``spec.sample_period``.
        coefficients: aerodynamic coefficients to fit beside (e.g. ``("CNr",)``).
        scale: (7,) per-channel residual scale; default the flight's rest noise.
        n_phases: spin phases tried in the second stage, evenly spaced (on the synthetic backhand of the
            tests 3 of 12 starts reach the minimum, not the ones nearest the true phase).
        n_periods: row periods, spread over the declared bounds, the first stage starts from (period free).
        horizon_rows: each stage fits the first this many rows after the release, then more, then all.
        pool: a ``concurrent.futures`` executor of processes to run the stages' starts in, or None: in turn,
            here. The fit does not depend on it.
        log: a callable taking a line of progress, or None.
        priors: Gaussian priors ``{parameter: (mean, std)}`` on any of the fit's parameters (e.g. ``speed``,
            ``height``, a coefficient), in their units: the fit is then a MAP estimate, ``chi2`` includes
            the priors' rows and the result's ``prior_ratio`` gives each one's posterior over prior std.

    The fit runs in two stages: first on what neither the spin angle nor the board's direction changes
    (|a_xy|, az, |g_xy|, gz, p) from ``n_periods`` row periods, then from the best of those on every
    channel from ``n_phases`` spin phases; the best is kept (the phases stop early once one reaches the noise,
    chi^2/dof <= :data:`AT_NOISE`).

    Raises:
        ValueError: a flight without release or impact rows, a guess that lacks a needed value, or a prior
            on an unknown parameter or with a non-finite mean or a std that is not positive.
    """
    fr = FlightResidual(flight, spec=spec, model=model, disc=disc, air=air, period=period,
                        coefficients=coefficients, scale=scale, rtol=rtol)
    r0, r1, data = fr.r0, fr.r1, fr.data
    names = fr.names
    g = dict(guess)
    g.setdefault("spin", float(data[r0 + 1, 5]) if np.isfinite(data[r0 + 1, 5]) else 50.0)
    g.setdefault("p0", float(data[r0, 6]) + fr.air.density * fr.air.gravity * g.get("height", 1.0))
    g.setdefault("period", float(np.mean(spec.sample_period)))
    for k in ("wobble_x", "wobble_y", "tilt_x", "tilt_y", "phase"):
        g.setdefault(k, 0.0)
    for c in coefficients:
        g.setdefault(c, float(fr.P_base[0, PARAM_INDEX[c]]))
    missing = [n for n in names if n not in g]
    if missing:
        raise ValueError(f"guess lacks {', '.join(missing)}")
    u0 = np.array([g[n] for n in names], dtype=float)
    lo, hi = bounds(names, spec, spin=u0[names.index("spin")])
    u0 = inside(u0, lo, hi)
    xs = np.array([_XSCALE.get(n, max(abs(g[n]), 1e-4)) for n in names])
    prior = _prior_rows(names, priors, u0, xs)

    # the solver works in z = (u - u0) / xs: dimensionless, so that its step tolerance means the same for
    # every parameter (in u, p0's 1e5 Pa would make any period step look converged)
    fixed = [names.index(n) for n in ("direction", "phase")]
    free = np.array([i for i in range(len(names)) if i not in fixed])
    zlo, zhi = (lo - u0) / xs, (hi - u0) / xs
    # each stage grows the rows it fits (a continuation): the minimum is narrow (a 0.1 % error of the
    # period turns the wobble seen by the gyro by 0.1 rad at the end), its basin wide only early on
    horizons = tuple(r0 + h for h in horizon_rows if r0 + h < r1 + 1) + (r1 + 1,)
    runs = _Runs(fr=fr, names=tuple(names), u0=u0, xs=xs, horizons=horizons, max_nfev=max_nfev, pool=pool,
                 prior=prior)

    # stage 1: what the spin angle and the board's direction leave alone (|a_xy|, az, |g_xy|, gz, p)
    # from several row periods across the declared bounds (the period trades against the release speed)
    starts = [np.zeros(len(free))]
    if period is None:
        kf = list(free).index(names.index("period"))
        starts = []
        for per in np.linspace(*spec.sample_period, n_periods + 2)[1:-1]:
            z = np.zeros(len(free))
            z[kf] = (per - u0[names.index("period")]) / xs[names.index("period")]
            starts.append(z)
    s1 = None
    for trial, lines in runs.solve_each(starts, free=free, zl=zlo[free], zh=zhi[free]):
        if log:
            u = u0.copy()
            u[free] += xs[free] * trial.x
            for line in lines:
                log(line)
            log(f"stage 1: chi2 {2 * trial.cost:.4g}, {trial.nfev} evaluations, {trial.message}; "
                + ", ".join(f"{n} {v:.5g}" for n, v in zip(names, u, strict=True)))
        if s1 is None or trial.cost < s1.cost:
            s1 = trial
    z1 = np.zeros(len(names))
    z1[free] = s1.x
    # stage 2: every channel, from several spin phases (the in-plane terms turn with it); the results are read
    # in the phases' order, so the fit is the one a single process finds
    sol = None
    kp = names.index("phase")
    phases = np.arange(n_phases) * 2 * math.pi / n_phases
    zs = []
    for ph in phases:
        z1[kp] = ph / xs[kp]
        zs.append(z1.copy())
    with closing(runs.solve_each(zs, free=None, zl=zlo, zh=zhi)) as trials:
        for ph, (trial, lines) in zip(phases, trials, strict=False):
            if log:
                for line in lines:
                    log(line)
                log(f"stage 2 from phase {u0[kp] + ph:.2f}: chi2 {2 * trial.cost:.4g}, {trial.nfev} evaluations, "
                    f"{trial.message}")
            if sol is None or trial.cost < sol.cost:
                sol = trial
            if 2 * sol.cost <= AT_NOISE * max(np.count_nonzero(sol.fun) - len(names), 1):
                break  # at the noise: no other phase can do better than chance
    x_best = wrap_angles(names, u0 + xs * sol.x)
    n_res = int(np.count_nonzero(sol.fun))
    dof = max(n_res - len(names), 1)
    chi2 = float(2 * sol.cost)
    std = gauss_newton_std(sol.jac / xs, chi2, dof)  # J in d residual / d u
    pred, rms = fr.misfit(dict(zip(names, x_best, strict=True)))
    ratio = {n: float(std[k] / sd) for k, n, sd in zip(prior.idx, prior.names, prior.std, strict=True)}
    return SensorFit(names=names, values=x_best, std=std, rms=rms, predicted=pred, chi2=chi2, dof=dof,
                     nfev=int(sol.nfev), success=bool(sol.success), prior_ratio=ratio)
