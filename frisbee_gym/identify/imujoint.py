"""The joint fit of several sensor logs of one disc with one board (issue 20's "first fit the declared
model"): the aerodynamic coefficients named and the board's place are shared by every throw, and each throw
has its own release, spin phase, ambient pressure and row period.

Each flight's rows go through :class:`.imufit.FlightResidual`, the residual :func:`.imufit.fit_sensor_flight`
minimises, so one flight fitted here alone is that fit. The Jacobian is formed by forward differences in
blocks: a flight's own parameters move only its own rows, so a step costs ``F x (shared + own)``
predicted logs rather than ``F x (F x own + shared)``.

Parameters:

* shared (:data:`SHARED_BOARD` then the coefficients): ``r``, ``direction``, ``tilt_x``, ``tilt_y``;
* each flight's own (:data:`OWN`): the release (``speed`` .. ``wobble_y``), ``phase``, ``p0`` and ``period``
  (without a clock).

The fit starts from per-flight values (e.g. each flight's :func:`.imufit.fit_sensor_flight`); the shared
start is the median of the flights' values.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from frisbee_gym.physics import PARAM_INDEX, Air, Disc

from .imufit import (
    _XSCALE,
    RELEASE_NAMES,
    FlightResidual,
    PriorRows,
    bounds,
    gauss_newton_std,
    inside,
    wrap_angles,
)
from .priors import checked_prior
from .sensorlog import SensorFlight, SensorSpec
from .solver import one_blas_thread

__all__ = ["SHARED_BOARD", "OWN", "JointSensorFit", "fit_sensor_flights", "release_table"]

SHARED_BOARD = ("r", "direction", "tilt_x", "tilt_y")
OWN = RELEASE_NAMES + ("phase", "p0", "period")
#: forward-difference step in the solver's scaled units (each parameter over its typical change, ``_XSCALE``)
FD_STEP = 1e-6


@dataclass(frozen=True)
class JointSensorFit:
    """What :func:`fit_sensor_flights` returns.

    Attributes:
        flights: the flights' names.
        shared_names: the shared parameters.
        shared: their values.
        shared_std: their standard deviations.
        own_names: each flight's own parameters.
        own: (F, len(own_names)) their values.
        own_std: (F, len(own_names)) their standard deviations.
        rms: (F, 7) each flight's rms misfit per channel over its flight rows, SI (ax..p).
        chi2: (F,) each flight's whitened, scaled sum of squares.
        dof: residuals less parameters.
        nfev: residual evaluations (each predicts every flight's log).
        success: whether the solver converged.
        wall_s: the fit's wall time.
        held: the parameters held (``fit_sensor_flights(held=...)``), as ``(name, value)``.
        prior_ratio: posterior std over prior std per parameter with a prior (a flight's own as
            ``"flight:name"``): near 1 the logs say nothing about it, well below 1 they determine it.
    """

    flights: tuple[str, ...]
    shared_names: tuple[str, ...]
    shared: np.ndarray
    shared_std: np.ndarray
    own_names: tuple[str, ...]
    own: np.ndarray
    own_std: np.ndarray
    rms: np.ndarray
    chi2: np.ndarray
    dof: int
    nfev: int
    success: bool
    wall_s: float
    held: tuple[tuple[str, float], ...] = ()
    prior_ratio: dict[str, float] = field(default_factory=dict)

    def values(self, flight: str) -> dict[str, float]:
        """Every parameter of one flight (its own, the shared and the held ones) by name."""
        i = self.flights.index(flight)
        return {**dict(self.held), **dict(zip(self.shared_names, map(float, self.shared), strict=True)),
                **dict(zip(self.own_names, map(float, self.own[i]), strict=True))}

    def std(self, flight: str) -> dict[str, float]:
        """The standard deviations of :meth:`values`."""
        i = self.flights.index(flight)
        return {**dict(zip(self.shared_names, map(float, self.shared_std), strict=True)),
                **dict(zip(self.own_names, map(float, self.own_std[i]), strict=True))}


@dataclass(frozen=True)
class _Layout:
    """Where each parameter sits in the solver's vector: the shared ones first, then flight by flight."""

    shared: tuple[str, ...]
    own: tuple[str, ...]
    n_flights: int
    held: tuple[tuple[str, float], ...] = ()  # parameters held at these values, in no flight's vector

    @property
    def n(self) -> int:
        return len(self.shared) + self.n_flights * len(self.own)

    def own_slice(self, i: int) -> slice:
        a = len(self.shared) + i * len(self.own)
        return slice(a, a + len(self.own))

    def flight_values(self, u: np.ndarray, i: int) -> dict[str, float]:
        return {**dict(self.held), **dict(zip(self.shared, u[: len(self.shared)], strict=True)),
                **dict(zip(self.own, u[self.own_slice(i)], strict=True))}


def fit_sensor_flights(flights: Sequence[SensorFlight], *, spec: SensorSpec, starts: Sequence[Mapping[str, float]],
                       coefficients: tuple[str, ...] = (), model="hummel-long", disc: Disc | None = None,
                       air: Air | None = None, period: float | None = None, scale: Sequence | None = None,
                       rtol: float = 1e-8, max_nfev: int = 60, horizon_rows: tuple[int, ...] = (40, 80, 160),
                       own_coefficients: tuple[str, ...] = (), held: Mapping[str, float] | None = None,
                       rows: int | None = None, typical: Mapping[str, float] | None = None,
                       limits: Mapping[str, tuple[float, float]] | None = None,
                       priors: Mapping[str, tuple[float, float]] | None = None, log=None) -> JointSensorFit:
    """Fit several flights of one board and disc together (module docstring).

    Args:
        flights: the flights, each with ``release_row`` and ``impact_row`` set.
        spec: the sensor's declared facts (one logger).
        starts: per flight, the starting value of every parameter by name (:data:`SHARED_BOARD`, :data:`OWN`
            and the coefficients), e.g. ``dict(zip(fit.names, fit.values))`` of a one-flight fit.
        coefficients: the aerodynamic coefficients fitted, shared by every flight.
        model: the declared model (held but for ``coefficients``).
        disc: the disc (default the thesis's Ultrastar).
        air: the air (default standard, still).
        period: the row period, s, if the logs have a clock (then not fitted).
        scale: per flight, (7,) residual scales (default each flight's rest noise).
        rtol: the flight core's tolerance.
        max_nfev: the solver's cap on residual evaluations, each stage.
        horizon_rows: the stages fit each flight's first this many rows after its release, then more, then
            all (a continuation, as :func:`.imufit.fit_sensor_flight`'s: the minimum is narrow in the
            period and the phase, its basin wide only early on).
        own_coefficients: parameter-matrix columns each flight has its own value of (an effect seen in
            each throw's own frame, e.g. a wind: the logs carry no heading).
        held: parameters held at these values in every flight (e.g. the board and the coefficients of an
            earlier fit, when only a held-out throw's release is fitted); they leave the vector.
        rows: fit only each flight's first this many rows after its release (None: to the impact, the
            landing included); the stages then stop there.
        typical: the solver's scale of parameters it has none for (an effect's columns; default
            ``max(|start|, 1e-4)``).
        limits: ``(low, high)`` bounds of parameters :func:`.imufit.bounds` has none for (an effect's).
        priors: Gaussian priors ``name -> (mean, std)`` on shared parameters and on every flight's own (one
            residual row ``(value - mean) / std`` each): the fit is then a MAP estimate, and the result's
            ``prior_ratio`` is the posterior std over the prior's.
        log: a callable taking a line of progress, or None.

    Returns:
        A :class:`JointSensorFit`.

    Raises:
        ValueError: no flights, a start per flight missing, or a start that lacks a parameter.
    """
    t_start = time.perf_counter()
    if not flights:
        raise ValueError("fit_sensor_flights needs at least one flight")
    if len(starts) != len(flights):
        raise ValueError(f"{len(flights)} flights but {len(starts)} starts: give one start per flight")
    scales = [None] * len(flights) if scale is None else list(scale)
    held = dict(held or {})
    # the parameter-matrix columns a flight's prediction sets: the fitted ones and the held ones (a held
    # coefficient is the model's, not the declared preset's)
    columns = tuple(dict.fromkeys((*coefficients, *own_coefficients, *(k for k in held if k in PARAM_INDEX))))
    res = [FlightResidual(f, spec=spec, model=model, disc=disc, air=air, period=period, coefficients=columns,
                          scale=s, rtol=rtol) for f, s in zip(flights, scales, strict=True)]
    lay = _Layout(shared=tuple(n for n in SHARED_BOARD + tuple(coefficients) if n not in held),
                  own=tuple(n for n in OWN + tuple(own_coefficients) if (n != "period" or period is None)
                            and n not in held),
                  n_flights=len(flights), held=tuple(held.items()))
    for f, st in zip(flights, starts, strict=True):
        missing = [n for n in lay.shared + lay.own if n not in st]
        if missing:
            raise ValueError(f"the start of flight {f.name!r} lacks {', '.join(missing)}")
    u0, lo, hi, xs = _start(lay, starts, spec, typical or {}, limits or {})

    stages = [h for h in sorted(set(horizon_rows)) if rows is None or h < rows] + [rows]
    prior = _prior_rows(lay, priors or {}, u0, xs)
    z = np.zeros(lay.n)
    zlo, zhi = (lo - u0) / xs, (hi - u0) / xs
    with one_blas_thread():
        # each flight's own parameters first, with the shared ones held at the flights' median: a flight's
        # minimum is narrow in its period and phase, and the median moves it off its own
        for i in range(lay.n_flights):
            z[lay.own_slice(i)] = _own_fit(z, i, u0, xs, zlo, zhi, lay, res, max_nfev, rows)
        for h in stages:
            def flight_res(u: np.ndarray, i: int, h=h) -> np.ndarray:
                fr = res[i]
                return fr.residual(lay.flight_values(u, i), None if h is None or fr.r0 + h > fr.r1 else fr.r0 + h)

            def fun(z: np.ndarray, flight_res=flight_res) -> np.ndarray:
                u = u0 + xs * z
                return np.concatenate([flight_res(u, i) for i in range(len(res))] + [prior.rows(z)])

            def jac(z: np.ndarray, flight_res=flight_res) -> np.ndarray:
                return np.vstack([_block_jacobian(z, u0, xs, lay, flight_res, lo, hi), prior.jac])

            sol = least_squares(fun, z, jac=jac, bounds=(zlo, zhi), method="trf", max_nfev=max_nfev, xtol=1e-12,
                                ftol=1e-12)
            z = sol.x
            if log:
                log(f"  rows {'all' if h is None else h}: chi2 {2 * sol.cost:.5g}, {sol.nfev} evaluations, "
                    f"{sol.message}")
    u = wrap_angles(lay.shared + lay.own * lay.n_flights, u0 + xs * sol.x)
    if log:
        log(f"joint fit of {len(res)} flights: chi2 {2 * sol.cost:.5g}, {sol.nfev} evaluations, {sol.message}")
    return _result(lay, res, flights, sol, u, xs, flight_res, time.perf_counter() - t_start, prior)


def _prior_rows(lay: _Layout, priors: Mapping[str, tuple[float, float]], u0: np.ndarray, xs: np.ndarray
                ) -> PriorRows:
    """The priors on the shared parameters and on every flight's own (labelled ``i:name``), as rows."""
    priors = {k: checked_prior(k, v) for k, v in priors.items()}
    idx, names = [], []
    for k, n in enumerate(lay.shared):
        if n in priors:
            idx.append(k)
            names.append(n)
    for i in range(lay.n_flights):
        sl = lay.own_slice(i)
        for k, n in zip(range(sl.start, sl.stop), lay.own, strict=True):
            if n in priors:
                idx.append(k)
                names.append(f"{i}:{n}")
    return PriorRows.at(idx, names, [priors[n.split(":")[-1]] for n in names], u0, xs)


def _own_fit(z, i, u0, xs, zlo, zhi, lay: _Layout, res, max_nfev: int, rows: int | None) -> np.ndarray:
    """Flight ``i``'s own parameters fitted on its rows (its first ``rows``, None all), everything else held
    at ``z``."""
    sl = lay.own_slice(i)
    fr = res[i]
    h = None if rows is None or fr.r0 + rows > fr.r1 else fr.r0 + rows

    def fun(zo: np.ndarray) -> np.ndarray:
        zz = z.copy()
        zz[sl] = zo
        return fr.residual(lay.flight_values(u0 + xs * zz, i), h)

    return least_squares(fun, z[sl], bounds=(zlo[sl], zhi[sl]), method="trf", max_nfev=max_nfev).x


def _start(lay: _Layout, starts: Sequence[Mapping[str, float]], spec: SensorSpec, typical: Mapping[str, float],
           limits: Mapping[str, tuple[float, float]]):
    """The solver's start ``u0`` (shared: the median over the flights), bounds (``limits`` where
    :func:`.imufit.bounds` has none) and scales."""
    shared = [float(np.median([st[n] for st in starts])) for n in lay.shared]
    u0 = np.concatenate([shared] + [[float(st[n]) for n in lay.own] for st in starts])
    lo = np.full(lay.n, -np.inf)
    hi = np.full(lay.n, np.inf)
    for i, st in enumerate(starts):
        names = lay.shared + lay.own
        blo, bhi = bounds(names, spec, spin=float(st["spin"]))
        k = len(lay.shared)
        lo[:k], hi[:k] = np.maximum(lo[:k], blo[:k]), np.minimum(hi[:k], bhi[:k])
        lo[lay.own_slice(i)], hi[lay.own_slice(i)] = blo[k:], bhi[k:]
    names = lay.shared + lay.own * lay.n_flights
    for k, n in enumerate(names):
        if n in limits:
            lo[k], hi[k] = max(lo[k], limits[n][0]), min(hi[k], limits[n][1])
    u0 = inside(u0, lo, hi)
    xs = np.array([_XSCALE.get(n, typical.get(n, max(abs(v), 1e-4))) for n, v in zip(names, u0, strict=True)])
    return u0, lo, hi, xs


def _block_jacobian(z, u0, xs, lay: _Layout, flight_res, lo, hi) -> np.ndarray:
    """d residual / d z by forward differences, block by block: a shared parameter moves every flight's
    rows, a flight's own parameters only its own (a step that would leave a bound is taken backwards)."""
    u = u0 + xs * z
    base = [flight_res(u, i) for i in range(lay.n_flights)]
    offs = np.concatenate([[0], np.cumsum([len(b) for b in base])])
    J = np.zeros((offs[-1], lay.n))

    def column(k: int, flights: range) -> None:
        h = FD_STEP if u[k] + FD_STEP * xs[k] <= hi[k] else -FD_STEP
        v = u.copy()
        v[k] += h * xs[k]
        for i in flights:
            J[offs[i]:offs[i + 1], k] = (flight_res(v, i) - base[i]) / h

    for k in range(len(lay.shared)):
        column(k, range(lay.n_flights))
    for i in range(lay.n_flights):
        for k in range(lay.own_slice(i).start, lay.own_slice(i).stop):
            column(k, range(i, i + 1))
    return J


def _result(lay: _Layout, res, flights, sol, u, xs, flight_res, wall_s: float, prior: PriorRows
            ) -> JointSensorFit:
    """The fit's record: values, Gauss-Newton standard deviations ``sqrt(diag((J^T J)^-1) chi^2 / dof)``,
    per-flight misfits."""
    r = [flight_res(u, i) for i in range(lay.n_flights)]
    chi2 = np.array([float(x @ x) for x in r])
    n_res = int(sum(np.count_nonzero(x) for x in r))
    dof = max(n_res - lay.n, 1)
    std = gauss_newton_std(sol.jac / xs, float(chi2.sum()), dof)
    rms = np.array([fr.misfit(lay.flight_values(u, i))[1] for i, fr in enumerate(res)])
    k = len(lay.shared)
    own = np.array([u[lay.own_slice(i)] for i in range(lay.n_flights)])
    own_std = np.array([std[lay.own_slice(i)] for i in range(lay.n_flights)])
    ratio = {}
    for k, name, sd in zip(prior.idx, prior.names, prior.std, strict=True):
        who, _, pname = name.rpartition(":")
        ratio[pname if not who else f"{flights[int(who)].name}:{pname}"] = float(std[k] / sd)
    if not np.all(np.isfinite(u)):
        raise FloatingPointError("the joint sensor fit ended at a non-finite parameter")
    return JointSensorFit(flights=tuple(f.name for f in flights), shared_names=lay.shared, shared=u[:k].copy(),
                          shared_std=std[:k].copy(), own_names=lay.own, own=own, own_std=own_std, rms=rms,
                          chi2=chi2, dof=dof, nfev=int(sol.nfev), success=bool(sol.success), wall_s=wall_s,
                          held=lay.held, prior_ratio=ratio)


def release_table(fit: JointSensorFit) -> dict[str, dict]:
    """Per flight, its release and std in the report's form (``release: {speed, spin, pitch, roll, aoa,
    height}``, ``release_std``; m/s, rad/s, deg, m)."""
    keys = RELEASE_NAMES[:6]
    out = {}
    for name in fit.flights:
        v, s = fit.values(name), fit.std(name)
        out[name] = {"release": {k: v[k] for k in keys}, "release_std": {k: s[k] for k in keys}}
    return out

