"""Simulate disc flights: ``simulate`` (one flight, trajectory) and ``simulate_batch`` (N flights, one call).

Both run the same compiled integrator (:mod:`frisbee_gym.physics.kernels`): adaptive Dormand-Prince
5(4) with cubic-Hermite dense output; the landing (centre of mass at z = 0) is located on the dense
output, not taken as the last step. A single flight is the batch with N = 1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from types import MappingProxyType
from typing import Any, Literal, NamedTuple

import numpy as np

from . import kernels
from .coefficients import EXTRA_START, N_PARAMS, PARAM_INDEX, AeroModel, get_model, tables_for
from .disc import Air, Disc
from .frames import Release, normalize_quaternions, public_to_thesis, release_state, thesis_to_public
from .result import BatchResult, FlightResult

#: Default tolerances: the landing point agrees with a 1e-12-tolerance reference to well under 1 mm
#: over the documented release ranges (tests/test_flight_numerics.py).
RTOL = 1e-7
ATOL = 1e-8
#: Largest step, s, per integrator (``method``). DP5's is 0.05 s; the IMEX method's step is set by
#: accuracy alone (see :mod:`.kernels`), capped so that apex and landing stay well resolved.
H_MAX_METHOD = {"dp5": 0.05, "ark3": 0.5}
#: The integrator names ``method`` takes.
METHOD_NAMES = tuple(H_MAX_METHOD)
#: The fast setting the envs fly every released disc with, and :class:`Flyer`'s default: IMEX ``ark3`` at
#: rtol 3e-3 (over 4,000 random releases the landing is within 0.6 mm of the converged solution at the
#: median and 2 cm at the 99th percentile, docs/envs.md). Read-only; pass it as ``**FLIGHT_INTEGRATOR``.
FLIGHT_INTEGRATOR: Mapping[str, Any] = MappingProxyType({"method": "ark3", "rtol": 3e-3, "atol": 3e-4})
MAX_STEPS = 200_000
_WIND = PARAM_INDEX["wind_x"]
#: Above this many flights the batch runs on all cores (numba prange).
PARALLEL_MIN = 8

Formulation = Literal["quaternion", "euler"]
Method = Literal["dp5", "ark3"]


def param_matrix(model: AeroModel | str = "potts-crowther", disc: Disc | None = None, air: Air | None = None,
                 n: int = 1) -> np.ndarray:
    """The (n, N_PARAMS) parameter rows the kernels read (columns :data:`PARAM_INDEX`)."""
    model = get_model(model) if isinstance(model, str) else model
    return np.tile(_param_row(model, disc or _default_disc(), air or _default_air()), (int(n), 1))


@lru_cache(maxsize=64)
def _param_row(model: AeroModel, disc: Disc, air: Air) -> np.ndarray:
    """One validated, read-only parameter row (the values are immutable, so it is cached)."""
    row = np.zeros(N_PARAMS)
    for k, v in model.coefficients().items():
        row[PARAM_INDEX[k]] = v
    row[PARAM_INDEX["mass"]] = disc.mass
    row[PARAM_INDEX["Ia"]] = disc.Ia
    row[PARAM_INDEX["Id"]] = disc.Id
    row[PARAM_INDEX["area"]] = disc.area
    row[PARAM_INDEX["diameter"]] = disc.diameter
    row[PARAM_INDEX["rho"]] = air.density
    row[PARAM_INDEX["g"]] = air.gravity
    row[PARAM_INDEX["wind_x"]: PARAM_INDEX["wind_z"] + 1] = air.wind
    row[PARAM_INDEX["wind_z0"]] = air.wind_z0
    row[PARAM_INDEX["wind_zref"]] = air.wind_zref
    start = PARAM_INDEX["x_D_1"]
    row[start: start + len(model.extra)] = model.extra
    _check_params(row[None, :], 1)
    row.setflags(write=False)
    return row


@lru_cache(maxsize=1)
def _default_disc() -> Disc:
    return Disc()


@lru_cache(maxsize=1)
def _default_air() -> Air:
    return Air()


@lru_cache(maxsize=16)
def _preset(name: str) -> AeroModel:
    return get_model(name)


def _as_model(model: AeroModel | str) -> AeroModel:
    return _preset(model) if isinstance(model, str) else model


def _check_params(P: np.ndarray, n: int) -> np.ndarray:
    P = np.ascontiguousarray(np.atleast_2d(np.asarray(P, dtype=float)))
    if P.ndim != 2 or P.shape[1] != N_PARAMS or P.shape[0] not in (1, n):
        raise ValueError(f"params must have shape (1, {N_PARAMS}) or ({n}, {N_PARAMS}), got {P.shape}")
    if not np.all(np.isfinite(P)):
        bad = np.argwhere(~np.isfinite(P))[0]
        raise ValueError(f"params row {bad[0]} column {bad[1]} is not finite")
    for name in ("mass", "Ia", "Id", "area", "diameter", "g"):
        if np.any(P[:, PARAM_INDEX[name]] <= 0):
            raise ValueError(f"params column {name} must be positive")
    if np.any(P[:, PARAM_INDEX["rho"]] < 0):
        raise ValueError("params column rho must be >= 0")
    if np.any(P[:, PARAM_INDEX["wind_z0"]] < 0):
        raise ValueError("params column wind_z0 must be >= 0 (0 = uniform wind)")
    if np.any((P[:, PARAM_INDEX["wind_z0"]] > 0) & (P[:, PARAM_INDEX["wind_zref"]] <= 0)):
        raise ValueError("params column wind_zref must be positive where wind_z0 > 0")
    if np.any(P[:, PARAM_INDEX["CLa"]] == 0):
        raise ValueError("params column CLa must be non-zero")
    return P


def _kind(model: AeroModel, P: np.ndarray) -> int:
    """The kernels' kind code: the model's, plus KIND_EXTRA if any row has extra-force terms."""
    extra = P[:, EXTRA_START:].any()
    return int(model.kind_code) | (kernels.KIND_EXTRA if extra else 0)


def _kernel_model(model: AeroModel, P: np.ndarray) -> kernels.KernelModel:
    """The model as the kernels read it, for parameter rows ``P`` (n, N_PARAMS)."""
    return kernels.KernelModel(_kind(model, P), *tables_for(model).as_tuple())


def _check_initial(Y0: np.ndarray, ground: bool) -> np.ndarray:
    Y0 = np.array(Y0, dtype=float, ndmin=2, order="C")  # a private copy
    if Y0.ndim != 2 or Y0.shape[1] != 13:
        raise ValueError(f"initial states must have shape (N, 13), got {Y0.shape}")
    finite = np.isfinite(Y0)
    if not finite.all():
        i = int(np.argwhere(~finite.all(axis=1))[0, 0])
        raise ValueError(f"initial state {i} contains NaN or inf")
    if normalize_quaternions(Y0) < 1e-9:
        raise ValueError("initial quaternion has zero norm")
    if ground and (Y0[:, 2] < 0).any():
        i = int(np.argmax(Y0[:, 2] < 0))
        raise ValueError(f"initial state {i} starts below the ground (z = {Y0[i, 2]:.3g} m); use ground=False")
    return Y0


def _to_internal(Y0: np.ndarray, formulation: str) -> np.ndarray:
    if formulation == "quaternion":
        return Y0
    if formulation != "euler":
        raise ValueError(f"formulation must be 'quaternion' or 'euler', got {formulation!r}")
    th = public_to_thesis(Y0)
    if np.any(np.abs(np.cos(th[:, 7])) < 1e-6):
        raise ValueError("the Euler-angle formulation is singular at pitch +-90 deg; use 'quaternion'")
    out = np.zeros((Y0.shape[0], 13))
    out[:, :12] = th
    return out


def _from_internal(states: np.ndarray, formulation: str) -> np.ndarray:
    if formulation == "quaternion":
        return states
    out = np.full(states.shape, np.nan)
    ok = np.all(np.isfinite(states[..., :12]), axis=-1)
    out[ok] = thesis_to_public(states[ok][..., :12])
    return out


def _check_t_eval(t_eval: np.ndarray | Sequence[float] | None, n: int) -> tuple[np.ndarray, np.ndarray | None]:
    """Sorted (n or 1, M) sample times (NaN last) and the permutation that undoes the sort."""
    if t_eval is None:
        return np.zeros((1, 0)), None
    te = np.asarray(t_eval, dtype=float)
    if te.ndim == 1:
        te = te[None, :]
    if te.ndim != 2 or te.shape[0] not in (1, n):
        raise ValueError(f"t_eval must have shape (M,) or ({n}, M), got {np.shape(t_eval)}")
    if np.isfinite(te).all():
        if te.size and te.min() < 0:
            raise ValueError("t_eval must hold finite times >= 0 (NaN marks a missing sample)")
        if (te[:, 1:] >= te[:, :-1]).all():  # already ascending (simulate's grids): no permutation
            return np.ascontiguousarray(te), None
    elif np.isinf(te).any() or (te[np.isfinite(te)] < 0).any():
        raise ValueError("t_eval must hold finite times >= 0 (NaN marks a missing sample)")
    order = np.argsort(te, axis=1, kind="stable")  # NaN sort last
    te_sorted = np.ascontiguousarray(np.take_along_axis(te, order, axis=1))
    return te_sorted, order


def simulate_batch(
    initial: np.ndarray,
    *,
    model: AeroModel | str = "potts-crowther",
    disc: Disc | None = None,
    air: Air | None = None,
    wind: np.ndarray | Sequence[float] | None = None,
    params: np.ndarray | None = None,
    t_end: float = 30.0,
    ground: bool = True,
    t_eval: np.ndarray | Sequence[float] | None = None,
    rtol: float = RTOL,
    atol: float = ATOL,
    h_max: float | None = None,
    formulation: Formulation = "quaternion",
    method: Method = "dp5",
    parallel: bool | None = None,
) -> BatchResult:
    """Fly N discs from public-frame initial states ``initial`` (N, 13) in one compiled call.

    Args:
        initial: (N, 13) states ``[x y z vx vy vz qw qx qy qz wx wy wz]`` (see :mod:`.frames`);
            :func:`~frisbee_gym.physics.frames.release_states` makes them from release conditions.
        model: preset name or :class:`AeroModel`. Its ``kind`` (linear or table) applies to all flights.
        disc: the disc's physical values (default: the thesis's Ultrastar).
        air: the air's physical values (default: App. A's still air).
        wind: (3,) or (N, 3) wind, m/s, public frame; overrides ``air.wind``.
        params: (1 or N, N_PARAMS) full parameter rows (see :func:`param_matrix`); overrides model
            coefficients, disc, air and wind. The model's kind still selects linear or table.
        t_end: s, stop time if the disc has not landed (extended to cover ``t_eval``).
        ground: stop when the centre of mass reaches z = 0.
        t_eval: (M,) or (N, M) times, s, at which to return states (NaN entries are skipped).
        rtol: the integrator's relative tolerance.
        atol: the integrator's absolute tolerance.
        h_max: the largest step, s (default: :data:`H_MAX_METHOD` of ``method``).
        formulation: ``"quaternion"`` (singularity-free, default) or ``"euler"`` (the thesis's form).
        method: ``"dp5"`` (Dormand-Prince 5(4), default: best at tight tolerances) or ``"ark3"`` (IMEX
            ARK3(2)4L[2]SA on the gyroscopic split: not limited by the nutation mode, so 2-5x fewer
            evaluations at loose tolerances; landing within 1 cm at ``rtol=1e-2``). ``"ark3"`` needs the
            quaternion formulation.
        parallel: force the multi-core kernel on or off (default: on for N >= 8).

    Returns:
        A :class:`BatchResult`: per flight ``landed``, ``flight_time_s`` (the landing time, or ``t_end``),
        ``peak_height_m``, ``final_state`` (N, 13) (the landing state), ``states`` (N, M, 13) at
        ``t_eval`` (None without it), ``n_rhs`` (right-hand-side evaluations, scipy's ``nfev``),
        ``n_steps`` and ``failed`` (the step cap or a non-finite state stopped it).

    Raises:
        ValueError: an initial state that is not finite, starts below the ground or has a zero
            quaternion; a bad parameter row, wind, ``t_eval``, tolerance, method or formulation.
    """
    model = _as_model(model)
    Y0 = _check_initial(initial, ground)
    n = Y0.shape[0]
    if params is None and wind is None:
        P = _param_row(model, disc or _default_disc(), air or _default_air())[None, :].copy()  # writable
    elif params is None:
        P = param_matrix(model, disc, air)
        if wind is not None:
            w = np.asarray(wind, dtype=float)
            if w.shape not in ((3,), (n, 3)) or not np.all(np.isfinite(w)):
                raise ValueError(f"wind must be 3 finite numbers or an ({n}, 3) array, got shape {w.shape}")
            if w.ndim == 2 and n > 1:
                P = np.repeat(P, n, axis=0)
            P[:, PARAM_INDEX["wind_x"]: PARAM_INDEX["wind_z"] + 1] = w
        P = _check_params(P, n)
    else:
        P = _check_params(params, n)
    te, order = _check_t_eval(t_eval, n)
    t_end = float(t_end)
    if not np.isfinite(t_end) or t_end <= 0:
        raise ValueError(f"t_end must be a positive number of seconds, got {t_end}")
    if te.size and np.any(np.isfinite(te)):
        t_end = max(t_end, float(np.nanmax(te)))
    if method not in H_MAX_METHOD:
        raise ValueError(f"method must be one of {sorted(H_MAX_METHOD)}, got {method!r}")
    if method == "ark3" and formulation != "quaternion":
        raise ValueError("method 'ark3' integrates the quaternion formulation only; use method='dp5'")
    if h_max is None:
        h_max = H_MAX_METHOD[method]
    for name, v in (("rtol", rtol), ("atol", atol), ("h_max", h_max)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be positive, got {v}")
    Yi = _to_internal(Y0, formulation)
    form = kernels.FORM_QUAT if formulation == "quaternion" else kernels.FORM_EULER
    M = te.shape[1]
    out_states = np.empty((n if M else 1, M, 13))
    out_final = np.empty((n, 13))
    out_summary = np.empty((n, 6))
    use_parallel = (n >= PARALLEL_MIN) if parallel is None else bool(parallel)
    kern = kernels.fly_batch_parallel if use_parallel else kernels.fly_batch_serial
    meth = kernels.METHOD_ARK3 if method == "ark3" else kernels.METHOD_DP5
    cfg = kernels.Integration(form, meth, t_end, bool(ground), float(rtol), float(atol), float(h_max), MAX_STEPS)
    kern(Yi, P, _kernel_model(model, P), cfg, te, out_states, out_final, out_summary)
    states = None
    if M:
        states = _from_internal(out_states, formulation)
        if order is not None:
            inv = np.argsort(order, axis=1)
            if inv.shape[0] == 1 and n > 1:
                inv = np.repeat(inv, n, axis=0)
            states = np.take_along_axis(states, inv[:, :, None], axis=1)
    final = _from_internal(out_final, formulation)
    return BatchResult(
        landed=out_summary[:, 0] > 0.5,
        flight_time_s=out_summary[:, 1].copy(),
        peak_height_m=out_summary[:, 2].copy(),
        final_state=final,
        states=states,
        n_rhs=out_summary[:, 3].astype(np.int64),
        n_steps=out_summary[:, 4].astype(np.int64),
        failed=out_summary[:, 5] > 0.5,
    )


def simulate(
    initial: Release | np.ndarray | Sequence[float],
    *,
    model: AeroModel | str = "potts-crowther",
    disc: Disc | None = None,
    air: Air | None = None,
    params: np.ndarray | None = None,
    t_end: float = 30.0,
    ground: bool = True,
    dt_out: float = 0.01,
    t_eval: np.ndarray | Sequence[float] | None = None,
    rtol: float = RTOL,
    atol: float = ATOL,
    h_max: float | None = None,
    loads: bool = False,
    formulation: Formulation = "quaternion",
    method: Method = "dp5",
) -> FlightResult:
    """Fly one disc and return its trajectory (like ``scipy.integrate.solve_ivp``: function in, result out).

    ``model``, ``disc``, ``air``, ``params``, ``t_end``, ``ground``, ``rtol``, ``atol``, ``h_max``,
    ``formulation`` and ``method`` are as in :func:`simulate_batch`.

    Args:
        initial: a :class:`Release` or a public 13-state (see :mod:`.frames`).
        dt_out: spacing of the returned samples, s (ignored when ``t_eval`` is given). The landing is
            always the last sample.
        t_eval: explicit ascending sample times, s.
        loads: also return the aerodynamic forces and moments along the trajectory.

    Returns:
        A :class:`FlightResult`: ``t`` (n,) and ``state`` (n, 13) sampled every ``dt_out`` (or at
        ``t_eval``) with the landing as the last sample, ``landed``, ``t_land``, ``peak_height_m``,
        ``n_rhs`` (scipy's ``nfev``), ``n_steps``, ``message``, ``loads`` (with ``loads=True``), and on first
        use ``alpha``, ``euler`` and ``thesis_state``.

    Raises:
        ValueError: as :func:`simulate_batch`, and a bad ``dt_out`` or ``t_eval``.
    """
    model = _as_model(model)
    y0 = release_state(initial) if isinstance(initial, Release) else np.asarray(initial, dtype=float)
    if t_eval is None:
        if not (np.isfinite(dt_out) and dt_out > 0):
            raise ValueError(f"dt_out must be positive, got {dt_out}")
        grid = np.arange(0.0, float(t_end) + 0.5 * dt_out, dt_out)
        grid = grid[grid <= t_end]
    else:
        grid = np.asarray(t_eval, dtype=float)
        if grid.ndim != 1 or np.any(~np.isfinite(grid)) or np.any(np.diff(grid) <= 0):
            raise ValueError("t_eval must be a 1-D ascending array of finite times")
    res = simulate_batch(y0[None, :], model=model, disc=disc, air=air, params=params, t_end=t_end,
                         ground=ground, t_eval=grid, rtol=rtol, atol=atol, h_max=h_max,
                         formulation=formulation, method=method, parallel=False)
    landed = bool(res.landed[0])
    t_final = float(res.flight_time_s[0])
    if landed or t_eval is None:  # the samples before the end (grid ascending), then the end itself
        k = int(np.searchsorted(grid, t_final - 1e-12, side="left"))
        t = np.empty(k + 1)
        t[:k] = grid[:k]
        t[k] = t_final
        states = np.empty((k + 1, 13))
        states[:k] = res.states[0, :k]
        states[k] = res.final_state[0]
    else:
        t, states = grid, res.states[0]
    P = param_matrix(model, disc, air) if params is None else np.atleast_2d(params)
    return FlightResult(
        t=t, state=states, landed=landed, t_land=t_final if landed else float("nan"),
        peak_height_m=float(max(res.peak_height_m[0], states[:, 2].max())),
        n_rhs=int(res.n_rhs[0]), n_steps=int(res.n_steps[0]), model=model.name, formulation=formulation,
        loads=aero_loads(states, params=P, model=model) if loads else None,
        message="landed" if landed else ("integration failed" if res.failed[0] else "reached t_end"),
        aero=(P, _kernel_model(model, P)),
    )


def aero_loads(states: np.ndarray, params: np.ndarray | None = None,
               model: AeroModel | str = "potts-crowther", disc: Disc | None = None,
               air: Air | None = None) -> dict[str, np.ndarray]:
    """Aerodynamic forces and moments along public states (n, 13) (Hummel 2003 App. A/B).

    Returns arrays: ``alpha`` (rad), ``spin_parameter`` (AdvR), ``lift``, ``drag`` (N), ``roll_moment``,
    ``pitch_moment``, ``spin_moment`` (N m), ``dynamic_pressure`` (Pa), ``force_world`` (n, 3) and
    ``moment_world`` (n, 3) (aerodynamic only, gravity excluded).
    """
    model = _as_model(model)
    states = np.ascontiguousarray(np.atleast_2d(np.asarray(states, dtype=float)))
    P = param_matrix(model, disc, air) if params is None else _check_params(params, states.shape[0])
    out = np.empty((states.shape[0], 14))
    kernels.loads_quat(states, P, _kernel_model(model, P), out)
    return {
        "alpha": out[:, 0], "spin_parameter": out[:, 1], "lift": out[:, 2], "drag": out[:, 3],
        "roll_moment": out[:, 4], "pitch_moment": out[:, 5], "spin_moment": out[:, 6],
        "dynamic_pressure": out[:, 7], "force_world": out[:, 8:11], "moment_world": out[:, 11:14],
    }


def aero_coefficients(alpha: np.ndarray | Sequence[float] | float, *, model: AeroModel | str = "potts-crowther",
                      spin_parameter: float = 0.0, speed: float = 14.0, disc: Disc | None = None,
                      air: Air | None = None) -> dict[str, np.ndarray]:
    """The model's lift, drag, pitch- and roll-moment coefficients over the full circle of attitudes.

    Args:
        alpha: angle of attack, rad, in [-pi, pi]: the angle from the flight path to the disc plane as
            the disc pitches through a whole turn, > 0 = air from below. ``|alpha| > pi/2`` is the disc
            upside down: the air then meets the same face at the body angle ``sign(alpha) pi - alpha``,
            and lift and both moments change sign with the flipped in-plane direction (so the camber's
            lift at alpha = pi is minus that at 0).
        model: a preset name or an :class:`AeroModel`.
        spin_parameter: AdvR = d omega / (2 v), for the roll moment (the P&C CRr table).
        speed: airspeed, m/s, used with ``spin_parameter`` for the linear models' roll moment
            ``sqrt(d/g) CRr omega``.
        disc: the disc (default: the thesis's Ultrastar).
        air: the air (default: App. A's air).

    Returns:
        ``{"CL", "CD", "CM", "CRoll", "blend"}``, arrays shaped like ``alpha``; ``blend`` is the weight of
        the flat-plate model (0 inside the measured range, 1 beyond the blends).

    Raises:
        ValueError: alpha not finite or outside [-pi, pi], or a non-finite spin parameter or speed.
    """
    model = _as_model(model)
    a = np.asarray(alpha, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(np.abs(a) > np.pi):
        raise ValueError("alpha must be finite and within [-pi, pi] rad")
    if not (np.isfinite(spin_parameter) and np.isfinite(speed)):
        raise ValueError(f"spin_parameter and speed must be finite, got {spin_parameter!r}, {speed!r}")
    flipped = np.abs(a) > np.pi / 2
    body = np.where(flipped, np.sign(a) * np.pi - a, a).ravel()
    P = param_matrix(model, disc, air)
    wspin = 2.0 * float(speed) * float(spin_parameter) / P[0, PARAM_INDEX["diameter"]]
    out = np.empty((body.size, 5))
    kernels.coefficient_curves(np.ascontiguousarray(body), float(spin_parameter), wspin, P[0],
                               _kernel_model(model, P), out)
    sign = np.where(flipped.ravel(), -1.0, 1.0)
    shape = a.shape
    return {
        "CL": (sign * out[:, 0]).reshape(shape), "CD": out[:, 1].reshape(shape),
        "CM": (sign * out[:, 2]).reshape(shape), "CRoll": (sign * out[:, 3]).reshape(shape),
        "blend": out[:, 4].reshape(shape),
    }


class ReleaseOutcome(NamedTuple):
    """Where one release lands (:meth:`Flyer.fly_release`); public frame, SI units.

    ``range_m`` / ``lateral_m`` are x / y at landing (or at ``t_end``), the names
    :class:`~frisbee_gym.physics.FlightResult` uses.
    """

    landed: bool
    flight_time_s: float
    peak_height_m: float
    range_m: float
    lateral_m: float
    landing_speed_m_s: float
    n_rhs: int
    failed: bool


@dataclass(frozen=True)
class Flyer:
    """The flight core prepared for many single flights of one model, disc and air.

    ``Flyer(model=...).fly_release(speed=14, spin=50, pitch=11, roll=0, aoa=5)`` flies one release
    (by default at :data:`FLIGHT_INTEGRATOR`, the envs' setting) with one compiled call: the parameter
    row, tables and settings are validated once, here, and the release state is built inside the kernel.
    It is what the envs call per step; :func:`simulate` and :func:`simulate_batch` are the general entry
    points (trajectories, batches, any initial state), and give the same landing for the same settings.

    Attributes:
        model, disc, air: as for :func:`simulate_batch` (``air.wind`` is the default wind).
        method, rtol, atol, h_max, t_end, ground: integrator settings, as for :func:`simulate_batch`.
    """

    model: AeroModel | str = "potts-crowther"
    disc: Disc | None = None
    air: Air | None = None
    method: Method = FLIGHT_INTEGRATOR["method"]
    rtol: float = FLIGHT_INTEGRATOR["rtol"]
    atol: float = FLIGHT_INTEGRATOR["atol"]
    h_max: float | None = None
    t_end: float = 30.0
    ground: bool = True
    _call: tuple = field(init=False, repr=False, compare=False)
    _flat: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        model = _as_model(self.model)
        if self.method not in H_MAX_METHOD:
            raise ValueError(f"method must be one of {sorted(H_MAX_METHOD)}, got {self.method!r}")
        h_max = H_MAX_METHOD[self.method] if self.h_max is None else self.h_max
        for name, v in (("rtol", self.rtol), ("atol", self.atol), ("h_max", h_max), ("t_end", self.t_end)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive number, got {v!r}")
        P = _param_row(model, self.disc or _default_disc(), self.air or _default_air())
        meth = kernels.METHOD_ARK3 if self.method == "ark3" else kernels.METHOD_DP5
        cfg = kernels.Integration(kernels.FORM_QUAT, meth, float(self.t_end), bool(self.ground), float(self.rtol),
                                  float(self.atol), float(h_max), MAX_STEPS)
        object.__setattr__(self, "_call", (P, _kernel_model(model, P[None, :]), cfg))
        wind0 = tuple(float(w) for w in self._wind(None))  # the default wind, as fly_state gets it
        object.__setattr__(self, "_flat", (*wind0, P, *self._call[1], *cfg))  # kernels.fly_state_flat's tail

    def fly_release(self, speed: float, spin: float, pitch: float, roll: float, aoa: float, height: float = 1.0,
                    wind: Sequence[float] | None = None) -> ReleaseOutcome:
        """Fly one release (m/s, rad/s, deg, deg, deg, m; thrown along +x, see :class:`Release`) in a
        uniform ``wind`` (3,) m/s (default: ``air.wind``).

        Raises:
            ValueError: a non-finite value, a negative speed or height, or a wind that is not 3 numbers.
        """
        args = (float(speed), float(spin), float(pitch), float(roll), float(aoa), float(height))
        if not all(map(math.isfinite, args)) or args[0] < 0 or args[5] < 0:
            raise ValueError(f"release (speed, spin, pitch, roll, aoa, height) must be finite with speed and "
                             f"height >= 0, got {args}")
        return self._outcome(kernels.fly_release(*args, *self._wind(wind), *self._call))

    def fly_state(self, state: np.ndarray, wind: Sequence[float] | None = None) -> ReleaseOutcome:
        """Fly one public 13-state ``state`` (see :mod:`.frames`; the quaternion is normalised as
        :func:`simulate_batch` does) in a uniform ``wind``: the landing of :func:`simulate_batch` for the
        same state, to the last bit.

        Raises:
            ValueError: a state that is not 13 finite numbers, starts below the ground, or has a zero
                quaternion; a bad wind.
        """
        y = np.asarray(state, dtype=float)
        if y.shape != (13,) or not np.isfinite(y).all():
            raise ValueError(f"state must be 13 finite numbers, got shape {y.shape}")
        if self.ground and y[2] < 0:
            raise ValueError(f"the state starts below the ground (z = {y[2]:.3g} m)")
        if not y[6:10].any():
            raise ValueError("the state's quaternion has zero norm")
        return self._outcome(kernels.fly_state(y, *self._wind(wind), *self._call))

    def fly_state_unchecked(self, state: np.ndarray) -> ReleaseOutcome:
        """:meth:`fly_state` in the default wind without the checks on ``state``: for callers that build
        the state in their own compiled code (the arm env's release, once per control step when shaping),
        where re-validating it each call costs a fifth of the flight. The same kernel call, so the same
        landing to the last bit.

        ``state`` must be a C-contiguous float64 (13,) array, finite, not below the ground and with a
        non-zero quaternion; nothing here checks that (a bad state gives the kernel's ``failed`` or a
        non-finite landing, never a ValueError). Use :meth:`fly_state` for anything else.
        """
        return self._outcome(kernels.fly_state_flat(state, *self._flat))

    def _wind(self, wind: Sequence[float] | None) -> tuple[float, float, float]:
        if wind is None:
            P = self._call[0]
            return P[_WIND], P[_WIND + 1], P[_WIND + 2]
        w = tuple(float(x) for x in wind)
        if len(w) != 3 or not all(map(math.isfinite, w)):
            raise ValueError(f"wind must be 3 finite numbers (m/s), got {wind!r}")
        return w

    @staticmethod
    def _outcome(r: tuple) -> ReleaseOutcome:
        speed_land = math.sqrt(r[6] * r[6] + r[7] * r[7] + r[8] * r[8])
        return ReleaseOutcome(bool(r[0]), r[1], r[2], r[3], r[4], speed_land, int(r[9]), bool(r[10]))
