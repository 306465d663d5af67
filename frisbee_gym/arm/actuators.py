"""Joint actuators of the throwing arm: physiological torque generators (the default) or a torque box.

**Muscle torque generators** (:class:`MuscleSpec`). Each of the six DOFs has two generators, one per
direction (flexor and extensor, in the sense of Yeadon, King & Wilson 2006, J Biomech 39: 476-482). The
generator for direction ``d`` (+1 or -1) of DOF ``i`` gives

    T = a * T0 * f(v),   v = d * omega / omega_max                                 (torque generator)

with ``omega`` the joint's relative angular velocity on the torque axis (:func:`frisbee_gym.arm.model.
joint_rates`: ``B(q) u`` for the shoulder, ``u`` for the others), ``a`` in [0, 1] its activation and ``f``
Yeadon et al.'s four-parameter torque/angular-velocity function, normalised by ``T0``:

* concentric, ``0 <= v < 1``: Hill's hyperbola ``f = (1 - v) / (1 + v / k)``, ``k = omega_c / omega_max``
  (Hill's a / F0); ``f(1) = 0`` and ``f = 0`` beyond;
* eccentric, ``v < 0``: a second hyperbola rising to ``f_ecc`` (about 1.3),
  ``f = f_ecc - (f_ecc - 1) k_e / (k_e - v)``, with ``k_e = (f_ecc - 1) / (r (1 + 1 / k))``, so that its
  slope at ``v = 0`` is ``r`` (the eccentric/concentric slope ratio) times the concentric one.

The joint torque is the positive generator's torque minus the negative one's. The activation follows the
neural excitation ``u`` in [0, 1] with first-order dynamics ``a' = (u - a) / tau``, ``tau = tau_act`` while
``u > a`` and ``tau_deact`` otherwise. Under an excitation held over a control step the solution is exact
in closed form, ``a(s) = u + (a0 - u) exp(-s / tau)``, and the integrator evaluates it at each RK4 stage.
The env's action ``e`` in [-1, 1] per DOF drives the positive generator with ``max(e, 0)`` and the
negative one with ``max(-e, 0)``.

The parameters (``docs/arm.md``, "Actuators", has the table and sources) are the RBDL
``Millard2016TorqueMuscle`` "Gymnast" set (a young elite male gymnast: ``T0``, the dynamometer
``omega_max``, the torque at half the maximum concentric speed, which gives ``k``, and at the largest
eccentric speed, ``f_ecc``), Holzbaur et al. 2007 for the shoulder adductors, Yeadon et al. 2006 for the
slope ratio, and OpenSim's ``Thelen2003Muscle`` time constants (15 ms on, 50 ms off). The dynamometer
``omega_max`` (18-36 rad/s) is known to be too low for throwing (humeral rotation reaches about 130 rad/s
in pitching); the measured throw is the check: a generator's ``omega_max`` is raised by ``omega_scale``,
the smallest multiple of 0.25 with which the hand-crafted throw (Table 4-3's motion) needs at most 80 %
activation, and left at the dynamometer value where it already does (``docs/arm.md``).

**Torque box** (:class:`BoxSpec`): the first actuator, ``torque = a * torque_limits`` held over the step at
any joint speed (``actuator="box"``), kept so that the earlier results can be reproduced.

The compiled pieces (:func:`hill`, :func:`muscle_torque`, :func:`rk4_muscle_into`) read the muscle
parameters from a flat block (:meth:`MuscleSpec.pack`, layout ``M_*``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from frisbee_gym.arm.fast_dynamics import SCRATCH_SHAPE
from frisbee_gym.arm.model import _deriv, shoulder_map
from frisbee_gym.physics.jit import njit_cached

# --- published parameters, per DOF (horizontal adduction, adduction, external rotation, elbow flexion,
# pronation, wrist flexion) and direction (+ then -): see docs/arm.md, "Actuators", for each source.
#: isometric torque T0, N m
ISOMETRIC_NM = (
    (128.496, 94.6839),  # horizontal adduction / abduction (Gymnast 3,2 / 3,3)
    (67.9, 67.9),  # adduction (Holzbaur et al. 2007, the adductors' mean) / abduction (assumed equal)
    (43.5837, 50.522),  # external / internal rotation (Gymnast 3,4 / 3,5)
    (101.384, 69.8728),  # elbow flexion / extension (Gymnast 4,1 / 4,0)
    (12.976, 13.5361),  # pronation / supination (Gymnast 5,7 / 5,6)
    (39.2252, 15.5653),  # wrist flexion / extension (Gymnast 5,1 / 5,0)
)
#: the dynamometer-fitted maximum concentric speed, rad/s (the adduction DOF: the Gymnast shoulder
#: extension / flexion curves, 3,0 / 3,1)
OMEGA_MAX_DYNAMOMETER = (
    (18.05, 18.0), (16.249, 19.0764), (18.0, 19.47), (18.1, 18.45), (27.88, 35.45), (36.3901, 36.5472),
)
#: f at half the maximum concentric speed (gives the Hill curvature k)
F_HALF_SPEED = (
    (0.214179, 0.224227), (0.250134, 0.249656), (0.229104, 0.285399), (0.189909, 0.189676),
    (0.207506, 0.250544), (0.115456, 0.115356),
)
#: the eccentric asymptote f_ecc (the Gymnast set's torque at its largest eccentric speed)
F_ECCENTRIC = (
    (1.25856, 1.23042), (1.1, 1.23011), (1.35664, 1.27634), (1.37223, 1.31709), (1.3877, 1.23945),
    (1.14, 1.16875),
)
#: Yeadon, King & Wilson (2006): the eccentric slope at zero speed over the concentric one
SLOPE_RATIO = 4.3
#: OpenSim Thelen2003Muscle's activation and deactivation time constants, s
TAU_ACTIVATION = 0.015
TAU_DEACTIVATION = 0.050
#: the factors on the dynamometer omega_max: 1 unless the hand-crafted throw would need more than 80 %
#: activation, then the smallest multiple of 0.25 that keeps it at or below (docs/arm.md, "Actuators")
OMEGA_SCALE = ((1.0, 4.75), (1.0, 1.25), (1.5, 1.0), (1.0, 1.25), (1.0, 1.0), (1.0, 1.0))
#: the most activation the hand-crafted throw may need (issue 21)
HANDCRAFTED_MAX_ACTIVATION = 0.8

# layout of the packed block (:meth:`MuscleSpec.pack`): 12 entries each, positive generators first
M_T0 = 0
M_WMAX = 12
M_K = 24
M_FECC = 36
M_KE = 48
M_TAU_ACT = 60
M_TAU_DEACT = 61
N_MUSCLE = 62
N_ACT = 12  # activations: the six positive generators, then the six negative ones


def _pairs(name: str, value, positive: bool = True) -> tuple[tuple[float, float], ...]:
    a = np.asarray(value, dtype=float)
    if a.shape != (6, 2) or not np.all(np.isfinite(a)) or (positive and np.any(a <= 0)):
        raise ValueError(f"{name} must be 6 (positive, negative) pairs of finite"
                         f"{' positive' if positive else ''} numbers, got {value!r}")
    return tuple((float(x), float(y)) for x, y in a)


@dataclass(frozen=True)
class MuscleSpec:
    """Two torque generators per DOF (module docstring); per-DOF values are (positive, negative) pairs.

    ``omega_max`` (rad/s) is ``omega_scale`` times ``omega_max_dynamometer``, generator by generator.
    """

    isometric: tuple[tuple[float, float], ...] = ISOMETRIC_NM
    omega_max_dynamometer: tuple[tuple[float, float], ...] = OMEGA_MAX_DYNAMOMETER
    omega_scale: tuple[tuple[float, float], ...] = OMEGA_SCALE
    f_half_speed: tuple[tuple[float, float], ...] = F_HALF_SPEED
    f_eccentric: tuple[tuple[float, float], ...] = F_ECCENTRIC
    slope_ratio: float = SLOPE_RATIO
    tau_activation: float = TAU_ACTIVATION
    tau_deactivation: float = TAU_DEACTIVATION
    _packed: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("isometric", "omega_max_dynamometer", "omega_scale", "f_half_speed", "f_eccentric"):
            object.__setattr__(self, name, _pairs(name, getattr(self, name)))
        if any(not 0.0 < h < 0.5 for p in self.f_half_speed for h in p):
            raise ValueError(f"f_half_speed must lie in (0, 0.5) (Hill's hyperbola), got {self.f_half_speed!r}")
        if any(f <= 1.0 for p in self.f_eccentric for f in p):
            raise ValueError(f"f_eccentric must be > 1 (the eccentric branch rises), got {self.f_eccentric!r}")
        for name in ("slope_ratio", "tau_activation", "tau_deactivation"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite positive number, got {v!r}")
            object.__setattr__(self, name, float(v))
        object.__setattr__(self, "_packed", self._pack())

    @property
    def omega_max(self) -> np.ndarray:
        """(6, 2) maximum concentric speeds, rad/s."""
        return np.asarray(self.omega_scale) * np.asarray(self.omega_max_dynamometer)

    @property
    def curvature(self) -> np.ndarray:
        """(6, 2) Hill curvature k = omega_c / omega_max from f(1/2) = h: k = h / (1 - 2 h)."""
        h = np.asarray(self.f_half_speed)
        return h / (1.0 - 2.0 * h)

    def _pack(self) -> np.ndarray:
        out = np.empty(N_MUSCLE)
        k = self.curvature
        fe = np.asarray(self.f_eccentric)
        ke = (fe - 1.0) / (self.slope_ratio * (1.0 + 1.0 / k))
        for off, a in ((M_T0, np.asarray(self.isometric)), (M_WMAX, self.omega_max), (M_K, k), (M_FECC, fe),
                       (M_KE, ke)):
            out[off:off + 6] = a[:, 0]
            out[off + 6:off + 12] = a[:, 1]
        out[M_TAU_ACT] = self.tau_activation
        out[M_TAU_DEACT] = self.tau_deactivation
        out.setflags(write=False)
        return out

    def pack(self) -> np.ndarray:
        """The compiled code's parameter block (N_MUSCLE,) (read-only; layout ``M_*``)."""
        return self._packed


@dataclass(frozen=True)
class BoxSpec:
    """The torque box: ``torque = a * torque_limits`` (N m), at any joint speed, switched within a step."""

    torque_limits: tuple[float, ...] = (80.0, 80.0, 30.0, 40.0, 10.0, 10.0)

    def __post_init__(self) -> None:
        lim = np.asarray(self.torque_limits, dtype=float)
        if lim.shape != (6,) or not np.all(np.isfinite(lim)) or np.any(lim <= 0):
            raise ValueError(f"torque_limits must be 6 finite positive numbers, got {self.torque_limits!r}")
        object.__setattr__(self, "torque_limits", tuple(float(x) for x in lim))


ACTUATORS = ("muscle", "box")


def actuator_spec(actuator: str | MuscleSpec | BoxSpec) -> MuscleSpec | BoxSpec:
    """The spec of ``"muscle"`` (the default generators), ``"box"`` (the default box) or a spec itself."""
    if isinstance(actuator, (MuscleSpec, BoxSpec)):
        return actuator
    if actuator == "muscle":
        return MuscleSpec()
    if actuator == "box":
        return BoxSpec()
    raise ValueError(f"actuator must be one of {ACTUATORS}, a MuscleSpec or a BoxSpec, got {actuator!r}")


# --- compiled ---------------------------------------------------------------------------------------
@njit_cached(nogil=True, inline="always")
def hill(v, k, f_ecc, k_e):
    """Yeadon et al.'s normalised torque at normalised shortening speed ``v`` (module docstring)."""
    if v >= 1.0:
        return 0.0
    if v >= 0.0:
        return (1.0 - v) / (1.0 + v / k)
    return f_ecc - (f_ecc - 1.0) * k_e / (k_e - v)


@njit_cached(nogil=True, inline="always")
def muscle_torque(act, rate, mp, tau):
    """Joint torques (6,) into ``tau`` from activations ``act`` (12,) and joint rates ``rate`` (6,)."""
    for i in range(6):
        w = rate[i]
        tp = act[i] * mp[M_T0 + i] * hill(w / mp[M_WMAX + i], mp[M_K + i], mp[M_FECC + i], mp[M_KE + i])
        j = i + 6
        tn = act[j] * mp[M_T0 + j] * hill(-w / mp[M_WMAX + j], mp[M_K + j], mp[M_FECC + j], mp[M_KE + j])
        tau[i] = tp - tn


@njit_cached(nogil=True, inline="always")
def activation_at(a0, u, s, mp, out):
    """Activations (12,) ``s`` seconds after ``a0`` under the held excitations ``u`` (closed form)."""
    ea = math.exp(-s / mp[M_TAU_ACT])
    ed = math.exp(-s / mp[M_TAU_DEACT])
    for j in range(N_ACT):
        e = ea if u[j] > a0[j] else ed
        out[j] = u[j] + (a0[j] - u[j]) * e


@njit_cached(nogil=True, inline="always")
def joint_rates_into(q, u, B, rate):
    """The relative angular velocities on the torque axes (6,): ``B(q) u[:3]`` then ``u[3:]``."""
    shoulder_map(q, B)
    for i in range(3):
        rate[i] = B[i, 0] * u[0] + B[i, 1] * u[1] + B[i, 2] * u[2]
    for i in range(3, 6):
        rate[i] = u[i]


@njit_cached(nogil=True)
def _muscle_deriv(t, s, y, a0, ex, mp, dp, px, pc, pn, buf, tor, M, F, B, act, rate, tau, dy, S):
    activation_at(a0, ex, s, mp, act)
    joint_rates_into(y[0:6], y[6:12], B, rate)
    muscle_torque(act, rate, mp, tau)
    return _deriv(t, y, tau, dp, px, pc, pn, buf, tor, M, F, B, dy, S)


@njit_cached(nogil=True)
def rk4_muscle_into(y, t, dt, n_sub, a0, ex, mp, dp, px, pc, pn, buf, tor, M, F, B, k1, k2, k3, k4, yt, yc,
                    act, rate, tau):
    """:func:`frisbee_gym.arm.model.rk4_into` with the muscle torques of each stage's state and time.

    ``a0`` (12,) the activations at ``t``, ``ex`` (12,) the excitations held over ``dt``; the torques are
    re-evaluated at every RK4 stage from the stage's joint rates and the closed-form activation at the
    stage's time, so the work integral ``y[12]`` is that of the torques actually applied. The result goes
    into ``yc``; ``act``, ``rate``, ``tau`` (12,), (6,), (6,) are scratch.
    """
    h = dt / n_sub
    S = np.empty(SCRATCH_SHAPE)  # the dynamics' scratch, one per step
    for i in range(13):
        yc[i] = y[i]
    tc = t
    s = 0.0
    for _ in range(n_sub):
        _muscle_deriv(tc, s, yc, a0, ex, mp, dp, px, pc, pn, buf, tor, M, F, B, act, rate, tau, k1, S)
        for i in range(13):
            yt[i] = yc[i] + 0.5 * h * k1[i]
        _muscle_deriv(tc + 0.5 * h, s + 0.5 * h, yt, a0, ex, mp, dp, px, pc, pn, buf, tor, M, F, B, act, rate,
                      tau, k2, S)
        for i in range(13):
            yt[i] = yc[i] + 0.5 * h * k2[i]
        _muscle_deriv(tc + 0.5 * h, s + 0.5 * h, yt, a0, ex, mp, dp, px, pc, pn, buf, tor, M, F, B, act, rate,
                      tau, k3, S)
        for i in range(13):
            yt[i] = yc[i] + h * k3[i]
        _muscle_deriv(tc + h, s + h, yt, a0, ex, mp, dp, px, pc, pn, buf, tor, M, F, B, act, rate, tau, k4, S)
        for i in range(13):
            yc[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        tc += h
        s += h
    return None


@njit_cached(nogil=True)
def excitations_from_action(a, ex):
    """The generators' excitations (12,) from the action's six entries in [-1, 1] (clipped, NaN -> 0)."""
    for i in range(6):
        x = a[i]
        if x != x:
            x = 0.0
        elif x > 1.0:
            x = 1.0
        elif x < -1.0:
            x = -1.0
        ex[i] = x if x > 0.0 else 0.0
        ex[i + 6] = -x if x < 0.0 else 0.0


# --- Python faces -----------------------------------------------------------------------------------
def torques(spec: MuscleSpec, act: np.ndarray, q: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The joint torques (6,) N m of activations ``act`` (12,) at the joint state (q, u)."""
    tau = np.empty(6)
    rate = np.empty(6)
    joint_rates_into(np.asarray(q, float), np.asarray(u, float), np.empty((3, 3)), rate)
    muscle_torque(np.asarray(act, float), rate, spec.pack(), tau)
    return tau


def activation_for_torque(spec: MuscleSpec, tau: np.ndarray, q: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The activations (12,) that give the torques ``tau`` (6,) at the joint state (q, u), each DOF's
    opposing generator off (values above 1: the torque is out of reach)."""
    mp = spec.pack()
    rate = np.empty(6)
    joint_rates_into(np.asarray(q, float), np.asarray(u, float), np.empty((3, 3)), rate)
    act = np.zeros(N_ACT)
    for i in range(6):
        sign = 1.0 if tau[i] >= 0.0 else -1.0
        on = i if sign > 0 else i + 6
        f_on = hill(sign * rate[i] / mp[M_WMAX + on], mp[M_K + on], mp[M_FECC + on], mp[M_KE + on])
        act[on] = abs(tau[i]) / (mp[M_T0 + on] * f_on) if f_on > 0.0 else math.inf
    return act


def excitation_for_torque(spec: MuscleSpec, tau: np.ndarray, act: np.ndarray, q: np.ndarray, u: np.ndarray,
                          dt: float) -> np.ndarray:
    """The action (6,) in [-1, 1] after which the generators give ``tau`` (6,) at the joint rates of (q, u).

    Feed-forward inverse of the generators over one control step of ``dt``, the joint rates held at their
    values now: the generator opposing the torque's sign is switched off (its activation decays), and the
    other's excitation is the one that brings its activation, by the end of the step, to what gives
    ``tau`` against the decayed opponent, from ``act`` (12,) under the closed-form dynamics; clipped to
    [0, 1] (an unreachable torque gets the nearest reachable excitation). Aiming at the step's end rather
    than its mean keeps the law free of overshoot: the activation follows its demand one step late.
    """
    mp = spec.pack()
    rate = np.empty(6)
    joint_rates_into(np.asarray(q, float), np.asarray(u, float), np.empty((3, 3)), rate)
    e_on = math.exp(-dt / spec.tau_activation)
    e_off = math.exp(-dt / spec.tau_deactivation)
    out = np.zeros(6)
    for i in range(6):
        sign = 1.0 if tau[i] >= 0.0 else -1.0
        on, off = (i, i + 6) if sign > 0 else (i + 6, i)
        f_on = hill(sign * rate[i] / mp[M_WMAX + on], mp[M_K + on], mp[M_FECC + on], mp[M_KE + on])
        f_off = hill(-sign * rate[i] / mp[M_WMAX + off], mp[M_K + off], mp[M_FECC + off], mp[M_KE + off])
        opposing = act[off] * e_off * mp[M_T0 + off] * f_off  # the switched-off generator's torque then
        need = (abs(tau[i]) + opposing) / (mp[M_T0 + on] * f_on) if f_on > 0.0 else 1.0
        a0 = act[on]
        e = e_on if need > a0 else e_off
        x = (need - a0 * e) / (1.0 - e)
        out[i] = sign * min(max(x, 0.0), 1.0)
    return out
