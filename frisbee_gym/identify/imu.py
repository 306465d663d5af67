"""The measurement model of an onboard IMU and barometer (beside :mod:`.camera`, the top view's).

Given a simulated flight (public-frame 13-states, :mod:`frisbee_gym.physics.frames`: body z along the
disc's top normal, the body frame turning with the spin), a sensor at offset ``r`` (body axes) from the
centre of mass, turned by ``R_bs`` (the sensor's axes in body coordinates), measures:

* **specific force** (what an accelerometer measures: acceleration minus gravity), sensor frame::

      f = F_aero / m + omegadot x r + omega x (omega x r),   f_s = R_bs^T R_wb^T f

  (world vectors; ``R_wb`` the state's body->world rotation). Gravity does not appear: in free fall a
  sensor at the centre reads zero, and a disc at rest on the ground reads the ground's push, ``+g`` up.
  ``omegadot`` comes from Euler's equations with the model's aerodynamic moment,
  ``I omegadot = M - omega x I omega`` (Sec. 2.3.2, eq. 2.12, the flight core's own); the centripetal
  ``omega x (omega x r)`` is ``omega^2 r`` towards the axis, constant in the turning sensor frame.
* **angular velocity** ``omega_s = R_bs^T R_wb^T omega``.
* **pressure** ``p = p0 - rho g z``: the hydrostatic ambient pressure at the disc's height (``p0`` at z = 0).

The sensor then does what the firmware does (:class:`~frisbee_gym.identify.sensorlog.SensorSpec`):
clips each axis at its full scale (at the ADC, before any filter); low-passes at its output data rate,
modelled as a first-order IIR ``y += a (x - y)``, ``a = 1 - exp(-2 pi f_c / rate)``; and the logger takes
the newest IMU sample at each row (rows ``sample_period`` apart, no clock). The barometer is read once per
``baro_every`` rows, each reading moving its IIR output ``1 / (c + 1)`` of the way, and held in between.

Which filters matter (the flatball-ins logger, :data:`~frisbee_gym.identify.sensorlog.FLATBALL_INS`):

* The accelerometer's LPF2 at ODR/100 = 1.04 Hz (time constant 0.15 s, about 12 rows) matters everywhere:
  the in-plane components that turn with the spin (drag and lift's in-plane part, the wobble's terms) are at
  the spin frequency, about 9-10 Hz, and pass at ``|H| = 0.11`` and 68 deg of lag (the one-pole recursion's
  figures; ST does not publish the filter's structure); the centripetal term and
  the normal force are slow and pass with 0.15 s of lag; the hand's acceleration before the release lingers
  for 0.5 s (the forehand's in-plane reading swings from +8 g to -8 g after the release).
* The gyroscope's 33 Hz chain passes the spin (slow) unchanged and the wobble seen from the board (about the
  spin frequency) at ``|H| = 0.97``, 5 deg of lag.
* Sampling: at ~12.5 ms a row and ~9.3 rev/s the spin turns about 42 deg a row, 8-9 rows a turn: what turns
  with the spin is sampled below its Nyquist rate in the world frame but is slow in the sensor frame, where
  it is modelled; the spin angle is the state's, and a throw's phase at release is a parameter
  (:meth:`ImuMount.turned`).
* The barometer's IIR (coefficient 7, one reading per 10 Hz task) has a time constant of about 7.5 readings,
  0.75 s: it shrinks and delays a throw's climb.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.signal import lfilter

from frisbee_gym.physics import (
    PARAM_INDEX,
    Air,
    Disc,
    aero_loads,
    get_model,
    param_matrix,
    release_states,
    simulate_batch,
)
from frisbee_gym.physics.frames import quat_to_matrix, rot_x, rot_y, rot_z

from .sensorlog import CHANNELS, SensorFlight, SensorLog, SensorSpec


@dataclass(frozen=True)
class ImuMount:
    """Where the sensor sits in the disc and how it is turned.

    Attributes:
        offset: (x, y, z) of the sensor from the centre of mass, body axes (z along the top normal), m.
        azimuth: the sensor's x axis is the body x axis turned by this about the body z axis, rad.
        z_up: +1: the sensor's z axis along the top normal; -1: mounted upside down (turned 180 deg about
            its x axis, so that a disc at rest right side up reads -1 g on z).
        tilt: (about the sensor's x, about its y), rad: a small misalignment of the sensor's axes with the
            disc's (the flatball-ins logs show 0.3-0.4 deg: their gyro reads 13-22 deg/s of the spin in-plane).
    """

    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    azimuth: float = 0.0
    z_up: int = -1
    tilt: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        r = np.asarray(self.offset, dtype=float)
        if r.shape != (3,) or not np.all(np.isfinite(r)):
            raise ValueError(f"mount offset must be 3 finite numbers (m), got {self.offset!r}")
        if np.linalg.norm(r) > 0.2:
            raise ValueError(f"mount offset {self.offset!r} m lies outside a disc (|r| > 0.2 m)")
        object.__setattr__(self, "offset", tuple(float(v) for v in r))
        if not math.isfinite(self.azimuth):
            raise ValueError(f"mount azimuth must be finite, got {self.azimuth!r}")
        if self.z_up not in (1, -1):
            raise ValueError(f"mount z_up must be +1 or -1, got {self.z_up!r}")
        t = np.asarray(self.tilt, dtype=float)
        if t.shape != (2,) or not np.all(np.abs(t) < 0.5):
            raise ValueError(f"mount tilt must be 2 angles below 0.5 rad, got {self.tilt!r}")
        object.__setattr__(self, "tilt", tuple(float(v) for v in t))

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) ``R_bs``: the sensor's axes (columns) in body coordinates; ``v_sensor = R_bs.T v_body``."""
        flip = np.diag([1.0, float(self.z_up), float(self.z_up)])
        return rot_z(self.azimuth) @ flip @ rot_x(self.tilt[0]) @ rot_y(self.tilt[1])

    def turned(self, phase: float) -> ImuMount:
        """The same board with the disc's body frame turned by ``phase`` about its axis: offset and axes turn
        together. A throw's spin angle at release (the flight core starts every release at spin angle 0)."""
        c, s = math.cos(phase), math.sin(phase)
        x, y, z = self.offset
        return replace(self, offset=(c * x - s * y, s * x + c * y, z), azimuth=self.azimuth + phase)


def angular_acceleration(states: np.ndarray, moment_world: np.ndarray, disc: Disc) -> np.ndarray:
    """(n, 3) ``omegadot`` in world axes from Euler's equations, ``I omegadot = M - omega x (I omega)``, with
    ``I = R diag(Id, Id, Ia) R^T`` (Sec. 2.3.2, eq. 2.12; the flight core integrates the same equations)."""
    R = quat_to_matrix(states[:, 6:10])
    w = states[:, 10:13]
    inertia = np.array([disc.Id, disc.Id, disc.Ia])
    w_b = np.einsum("nji,nj->ni", R, w)
    m_b = np.einsum("nji,nj->ni", R, moment_world)
    dw_b = (m_b - np.cross(w_b, inertia * w_b)) / inertia
    return np.einsum("nij,nj->ni", R, dw_b)


def specific_force(states: np.ndarray, force_world: np.ndarray, omega_dot: np.ndarray, mount: ImuMount,
                   mass: float) -> np.ndarray:
    """(n, 3) specific force at the sensor, sensor frame: ``F / m + omegadot x r + omega x (omega x r)``.

    Args:
        states: (n, 13) public states.
        force_world: (n, 3) every force on the disc but gravity (aerodynamic in flight; the ground's push
            ``m g`` up at rest), N.
        omega_dot: (n, 3) angular acceleration, world axes, rad/s^2.
        mount: the sensor's place and turn.
        mass: kg.
    """
    R = quat_to_matrix(states[:, 6:10])
    w = states[:, 10:13]
    r_w = np.einsum("nij,j->ni", R, np.asarray(mount.offset))
    f = force_world / mass + np.cross(omega_dot, r_w) + np.cross(w, np.cross(w, r_w))
    return _to_sensor(R, f, mount)


def angular_rate(states: np.ndarray, mount: ImuMount) -> np.ndarray:
    """(n, 3) the angular velocity in the sensor frame, rad/s."""
    return _to_sensor(quat_to_matrix(states[:, 6:10]), states[:, 10:13], mount)


def _to_sensor(R: np.ndarray, v_world: np.ndarray, mount: ImuMount) -> np.ndarray:
    v_b = np.einsum("nji,nj->ni", R, v_world)
    return v_b @ mount.rotation


def lowpass(x: np.ndarray, *, cutoff_hz: float | None, rate_hz: float, start: np.ndarray | None = None) -> np.ndarray:
    """First-order IIR low-pass along axis 0 at ``rate_hz``: ``y[n] = y[n-1] + a (x[n] - y[n-1])``,
    ``a = 1 - exp(-2 pi cutoff / rate)`` (a single pole at the continuous filter's; -3 dB at ``cutoff`` for
    ``cutoff << rate``). ``y[-1] = start`` (default ``x[0]``: the input held before the first sample). None:
    no filter."""
    x = np.asarray(x, dtype=float)
    if cutoff_hz is None or x.shape[0] == 0:
        return x.copy()
    a = 1.0 - math.exp(-2.0 * math.pi * cutoff_hz / rate_hz)
    prev = x[0] if start is None else np.asarray(start, dtype=float)
    # y[n] = (1 - a) y[n-1] + a x[n] as one IIR pass (scipy's lfilter; the loop in Python was half of a
    # predicted log's time), its state at n = -1 the filter's start
    zi = (1.0 - a) * np.broadcast_to(prev, x.shape[1:]).astype(float)
    return lfilter([a], [1.0, a - 1.0], x, axis=0, zi=zi[None])[0]


def lowpass_gain(f_hz: float, *, cutoff_hz: float, rate_hz: float) -> complex:
    """The frequency response of :func:`lowpass` at ``f_hz`` (magnitude and phase of a sinusoid's passage)."""
    a = 1.0 - math.exp(-2.0 * math.pi * cutoff_hz / rate_hz)
    z = np.exp(-2j * math.pi * f_hz / rate_hz)
    return complex(a / (1.0 - (1.0 - a) * z))


def hold(t_samples: np.ndarray, values: np.ndarray, t_rows: np.ndarray, before: np.ndarray | float) -> np.ndarray:
    """Sample-and-hold: at each row time the newest sample at or before it; ``before`` for rows earlier than
    the first sample."""
    j = np.searchsorted(t_samples, t_rows + 1e-12, side="right") - 1
    out = values[np.clip(j, 0, None)].astype(float)
    out[j < 0] = before
    return out


def barometer(t_rows: np.ndarray, z: np.ndarray, *, period: float, p0: float, density: float, gravity: float,
              iir: int, first: float = 0.0, start: float | None = None, t_read: np.ndarray | None = None) -> np.ndarray:
    """(M,) the logged pressure at ``t_rows``: readings of ``p0 - density gravity z`` (``z`` at the rows, linearly
    interpolated to the readings) at ``first, first + period, ...``, each moving the IIR output
    ``1 / (iir + 1)`` of the way, held until the next; rows before the first reading hold ``start`` (default
    the first reading's raw value). ``t_read`` (s) gives the reading times instead of ``first`` and ``period``."""
    t_rows = np.asarray(t_rows, dtype=float)
    if t_read is None:
        t_read = np.arange(first, t_rows[-1] + 1e-12, period)
    t_read = np.asarray(t_read, dtype=float)
    if t_read.size == 0:
        return np.full(t_rows.shape, p0 - density * gravity * z[0] if start is None else float(start))
    raw = p0 - density * gravity * np.interp(t_read, t_rows, z)
    alpha = 1.0 / (iir + 1)
    y = np.empty_like(raw)
    prev = raw[0] if start is None else float(start)
    for k in range(len(raw)):
        prev = prev + alpha * (raw[k] - prev)
        y[k] = prev
    return hold(t_read, y, t_rows, raw[0] if start is None else start)


@dataclass(frozen=True)
class LogTiming:
    """How the rows of one flight fall in time (no clock: declared bounds, fitted values).

    Attributes:
        sample_period: s per row.
        release_row: the row at the release (t = 0 of the simulated flight).
        imu_phase: the first IMU sample after the release, in IMU sample periods, in [0, 1).
        imu_delay: None: each row holds the newest IMU sample (the firmware). A number (s): each row reads the
            IMU's output interpolated at the row's time less this delay: a stand-in for the hold that is
            smooth in the sample period, for fitting (the hold's mean delay is half an IMU period).
        baro_first: the first barometer reading after the release, s.
        baro_period: s between barometer readings (default ``spec.baro_every x sample_period``).
        baro_rows: the rows at which readings appear (a log's own: where its pressure changes); overrides
            ``baro_first`` and ``baro_period``, and is smooth in the sample period.
    """

    sample_period: float
    release_row: int = 0
    imu_phase: float = 0.0
    imu_delay: float | None = None
    baro_first: float = 0.0
    baro_period: float | None = None
    baro_rows: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.sample_period) and self.sample_period > 0):
            raise ValueError(f"sample_period must be positive, got {self.sample_period!r}")
        if not 0.0 <= self.imu_phase < 1.0:
            raise ValueError(f"imu_phase must lie in [0, 1), got {self.imu_phase!r}")
        if self.baro_period is not None and not self.baro_period > 0:
            raise ValueError(f"baro_period must be positive, got {self.baro_period!r}")


@dataclass(frozen=True)
class FlightStart:
    """The sensors' state at the release (their filters hold the hand's motion before it): None = the first
    sample's value, as if it had held still before."""

    accel: tuple[float, float, float] | None = None  # the accelerometer filter's output, sensor frame, m/s^2
    pressure: float | None = None  # the barometer's IIR output, Pa


def predict_rows(initial: np.ndarray, n_rows: int, *, timing: LogTiming, mount: ImuMount, spec: SensorSpec,
                 model="hummel-long", params: np.ndarray | None = None, disc: Disc | None = None,
                 air: Air | None = None, p0: float = 101325.0, start: FlightStart = FlightStart(),
                 rtol: float = 1e-9, with_height: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """The log the sensors would write for one flight: (n_rows, 7) ``ax..p`` in the sensor frame, SI.

    The flight is flown from ``initial`` (a public 13-state, at ``timing.release_row``) with the flight core;
    rows before the release are NaN (the hand is not modelled); rows after the landing see the landing state.

    Args:
        initial: (13,) public state at the release.
        n_rows: rows to return.
        timing: the row times.
        mount: the board's place and turn.
        spec: the sensor's declared facts.
        model: as :func:`~frisbee_gym.physics.simulate_batch`.
        params: a full parameter-matrix row, as :func:`~frisbee_gym.physics.simulate_batch` takes it; the
            sensors measure the disc it flies (its mass, Ia, Id and area columns).
        disc: the disc (the parameter row's when ``params`` is None).
        air: the air.
        p0: the ambient pressure at z = 0, Pa.
        start: the filters' state at the release.
        with_height: also return the centre of mass's height at each row, (n_rows,) m (NaN before the
            release), as ``(rows, heights)``.
    """
    disc = disc or Disc()
    air = air or Air()
    m = get_model(model) if isinstance(model, str) else model
    P = param_matrix(m, disc, air) if params is None else np.atleast_2d(params)
    dt = timing.sample_period
    k = np.arange(n_rows)
    t_rows = (k - timing.release_row) * dt
    after = t_rows >= 0
    # the IMU's samples run one past the last row's time, so that the last row interpolates between two
    # samples rather than holding the one before it (a row's value must not depend on how many are asked for)
    t_end = max(float(t_rows[-1]), dt) + 1.0 / spec.imu_rate_hz
    t_imu = np.arange(timing.imu_phase / spec.imu_rate_hz, t_end + 1e-12, 1.0 / spec.imu_rate_hz)
    t_all = np.concatenate([t_imu, t_rows[after]])
    res = simulate_batch(np.asarray(initial, dtype=float)[None], model=m, params=P, t_eval=t_all,
                         t_end=t_end + 1e-6, ground=True, rtol=rtol, atol=rtol)
    states = res.states[0]
    s_imu, s_rows = states[: len(t_imu)], states[len(t_imu):]
    loads = aero_loads(s_imu, params=P, model=m)
    landed = t_imu > res.flight_time_s[0]
    force = np.where(landed[:, None], 0.0, loads["force_world"])  # after the landing: not modelled (held)
    # the disc the flight core flew: the parameter row's mass and inertias (a fit may free them), not ``disc``'s
    row = P[0]
    flown = Disc(mass=float(row[PARAM_INDEX["mass"]]), Ia=float(row[PARAM_INDEX["Ia"]]),
                 Id=float(row[PARAM_INDEX["Id"]]), area=float(row[PARAM_INDEX["area"]]))
    wdot = angular_acceleration(s_imu, np.where(landed[:, None], 0.0, loads["moment_world"]), flown)
    f = np.clip(specific_force(s_imu, force, wdot, mount, flown.mass), -spec.accel_range, spec.accel_range)
    w = np.clip(angular_rate(s_imu, mount), -spec.gyro_range, spec.gyro_range)
    f0 = None if start.accel is None else np.asarray(start.accel, dtype=float)
    f = lowpass(f, cutoff_hz=spec.accel_lowpass_hz, rate_hz=spec.imu_rate_hz, start=f0)
    w = lowpass(w, cutoff_hz=spec.gyro_lowpass_hz, rate_hz=spec.imu_rate_hz)
    out = np.full((n_rows, len(CHANNELS)), np.nan)
    tr = t_rows[after]
    if timing.imu_delay is None:
        out[after, 0:3] = hold(t_imu, f, tr, f[0] if f0 is None else f0)
        out[after, 3:6] = hold(t_imu, w, tr, w[0])
    else:
        ti = np.concatenate([[-1.0], t_imu])  # before the first sample: the filters' start
        fi = np.vstack([f[0] if f0 is None else f0, f])
        wi = np.vstack([w[0], w])
        for c in range(3):
            out[after, c] = np.interp(tr - timing.imu_delay, ti, fi[:, c])
            out[after, 3 + c] = np.interp(tr - timing.imu_delay, ti, wi[:, c])
    period = timing.baro_period or spec.baro_every * dt
    t_read = None
    if timing.baro_rows is not None:
        t_read = (np.asarray(timing.baro_rows, dtype=float) - timing.release_row) * dt
        t_read = t_read[(t_read >= 0) & (t_read <= tr[-1])]
    out[after, 6] = barometer(tr, s_rows[:, 2], period=period, p0=p0, density=air.density, gravity=air.gravity,
                              iir=spec.baro_iir, first=timing.baro_first, start=start.pressure, t_read=t_read)
    if with_height:
        z = np.full(n_rows, np.nan)
        z[after] = s_rows[:, 2]
        return out, z
    return out


def at_rest(mount: ImuMount, *, gravity: float, upside_down: bool = False) -> np.ndarray:
    """(6,) what a still disc lying level reads: ``ax..gz``; the ground pushes ``+g`` up (1 g on the disc's
    top normal, -1 g on a sensor z mounted upside down); ``upside_down``: the disc lies on its top."""
    up = -1.0 if upside_down else 1.0
    f_body = np.array([0.0, 0.0, up * gravity])
    return np.concatenate([f_body @ mount.rotation, np.zeros(3)])


def noise_correlation(spec: SensorSpec, sample_period: float) -> np.ndarray:
    """(7,) the row-to-row correlation of each channel's noise after the sensors' filters: a first-order
    low-pass at ``f_c`` leaves ``rho = exp(-2 pi f_c dt)`` between rows ``dt`` apart (0: white); for ``p`` the
    correlation from one barometer reading to the next, ``c / (c + 1)`` (the IIR's)."""
    rho = np.zeros(7)
    for sl, fc in ((slice(0, 3), spec.accel_lowpass_hz), (slice(3, 6), spec.gyro_lowpass_hz)):
        if fc is not None:
            rho[sl] = math.exp(-2.0 * math.pi * fc * sample_period)
    rho[6] = spec.baro_iir / (spec.baro_iir + 1)
    return rho


@dataclass(frozen=True)
class RestNoise:
    """One flight's at-rest statistics per channel (7,): the mean (the reading at rest: bias plus the
    gravity it sees) and the standard deviation about a parabola through the rest rows (the barometer's
    IIR still settles and drifts there; for ``p`` over its distinct readings), and the number of rows
    (readings for ``p``) used."""

    mean: np.ndarray
    std: np.ndarray
    n: np.ndarray


def rest_noise(flight: SensorFlight) -> RestNoise:
    """The yardstick: each channel's mean and noise over the flight's ``rest`` rows."""
    mask = flight.rest_mask
    if not mask.any():
        raise ValueError(f"flight {flight.name!r} has no rest rows")
    rows = np.nonzero(mask)[0]
    mean, std, n = np.full(7, np.nan), np.full(7, np.nan), np.zeros(7, dtype=int)
    for c in range(7):
        x = flight.data[rows, c]
        k = rows[np.isfinite(x)]
        x = x[np.isfinite(x)]
        if c == 6 and x.size:  # the barometer: its distinct readings, not the rows that hold them
            first = np.concatenate([[True], np.diff(x) != 0])
            k, x = k[first], x[first]
        if x.size < 4:
            continue
        fit = np.polyval(np.polyfit(k, x, 2), k)
        mean[c], std[c], n[c] = float(x.mean()), float(np.std(x - fit, ddof=3)), x.size
    return RestNoise(mean=mean, std=std, n=n)


def release_state(speed, spin, pitch, roll, aoa, height, wobble_x=0.0, wobble_y=0.0) -> np.ndarray:
    """(13,) a public release state with a wobble: ``(wobble_x, wobble_y, 0)`` body-axis angular velocity (rad/s)
    added to :func:`~frisbee_gym.physics.release_states`' spin."""
    y = release_states(speed, spin, pitch, roll, aoa, height)[0]
    y[10:13] += quat_to_matrix(y[6:10]) @ np.array([wobble_x, wobble_y, 0.0])
    return y


def synthetic_sensor_log(releases, *, mount: ImuMount, spec: SensorSpec, sample_period: float,
                         noise: np.ndarray, bias: np.ndarray | None = None, model="hummel-long",
                         disc: Disc | None = None, air: Air | None = None, p0: float = 94940.0,
                         pre_rows: int = 5, rest_rows: int = 200, settle_rows: int = 60,
                         imu_delay: float | None = None, seed: int | np.random.Generator = 0) -> SensorLog:
    """Sensor logs made by the simulator: each release flown, measured by :func:`predict_rows`, with noise
    like the real logs' at rest, and a rest stretch after the landing (the disc lying level, right side up).

    Args:
        releases: rows ``(speed, spin, pitch, roll, aoa, height)`` (see :data:`.synth.THESIS_LIKE`), or with
            the release's wobble ``(..., wobble_x, wobble_y)`` (body-axis rad/s, :func:`release_state`).
        mount: the planted board.
        spec: the sensor's facts.
        sample_period: the planted row period, s.
        noise: (7,) per-row noise std after the sensors' filters (:func:`rest_noise`'s ``std``), correlated
            from row to row as white noise through the filters leaves it (:func:`noise_correlation`).
        bias: (7,) added to every row (default none).
        pre_rows: empty rows before the release (the hand, not modelled).
        rest_rows: rows at rest after the landing.
        settle_rows: empty rows between the landing and the rest rows.
        imu_delay: as :class:`LogTiming` (None: each row holds the newest IMU sample, as the firmware).
        seed: random seed or generator.

    Returns:
        A :class:`SensorLog` without a clock, flights ``s1, s2, ...`` with ``release_row``, ``impact_row``
        and ``rest`` set; the truth (mount, period) is the caller's.
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    disc = disc or Disc()
    air = air or Air()
    rel = np.atleast_2d(np.asarray(releases, dtype=float))
    if rel.shape[1] not in (6, 8):
        raise ValueError(f"releases must be rows of 6 or 8 numbers (speed, spin, pitch, roll, aoa, height"
                         f"[, wobble_x, wobble_y]), got shape {rel.shape}")
    y0 = np.array([release_state(*row) for row in rel])
    m = get_model(model) if isinstance(model, str) else model
    P = param_matrix(m, disc, air)
    land = simulate_batch(y0, model=m, params=P, t_end=30.0, ground=True, rtol=1e-9, atol=1e-9).flight_time_s
    sigma = np.asarray(noise, dtype=float)
    rho = noise_correlation(spec, sample_period)
    flights = []
    for i in range(len(rel)):
        impact = pre_rows + int(land[i] / sample_period)
        n_fly = impact + 1
        timing = LogTiming(sample_period=sample_period, release_row=pre_rows, imu_delay=imu_delay)
        clean = predict_rows(y0[i], n_fly, timing=timing, mount=mount, spec=spec, model=m, params=P, disc=disc,
                             air=air, p0=p0)
        rest = np.tile(np.concatenate([at_rest(mount, gravity=air.gravity), [p0]]), (rest_rows, 1))
        data = np.vstack([clean, np.full((settle_rows, 7), np.nan), rest])
        data = data + _noise(data.shape[0], sigma, rho, spec.baro_every, rng, pre_rows)
        if bias is not None:
            data = data + np.asarray(bias, dtype=float)
        a = n_fly + settle_rows
        flights.append(SensorFlight(name=f"s{i + 1}", data=data, rest=((a, a + rest_rows),), release_row=pre_rows,
                                    impact_row=impact, info={"synthetic": True}))
    return SensorLog(flights=tuple(flights), sensor=spec, source="synthetic")


def _noise(n: int, sigma: np.ndarray, rho: np.ndarray, every: int, rng: np.random.Generator,
           first_read: int) -> np.ndarray:
    """(n, 7) noise per row: stationary first-order autoregressive, std ``sigma`` (7,) and row-to-row
    correlation ``rho`` (7,) (:func:`noise_correlation`), as white noise through the sensors' filters leaves
    it; the barometer's per reading (rows ``first_read + k every``), held."""
    out = np.empty((n, 7))
    e = rng.normal(size=(n, 7))
    prev = e[0] * sigma
    out[0] = prev
    for k in range(1, n):
        prev = rho * prev + np.sqrt(1.0 - rho ** 2) * sigma * e[k]
        out[k] = prev
    reads = np.arange(first_read % every, n, every)
    baro = np.empty(len(reads))
    prev6 = e[0, 6] * sigma[6]
    for j in range(len(reads)):
        prev6 = rho[6] * prev6 + math.sqrt(1.0 - rho[6] ** 2) * sigma[6] * rng.normal()
        baro[j] = prev6
    out[:, 6] = hold(reads.astype(float), baro, np.arange(n, dtype=float), baro[0])
    return out
