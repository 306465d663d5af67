"""Release: the hand's state becomes the disc's initial state for the flight core.

One conversion, :func:`hand_to_flight`, documented here and in ``docs/arm.md``:

1. The disc is fixed in the hand until release (:mod:`frisbee_gym.arm.params` ``DISC_OFFSET``). Its
   centre's position and velocity are the hand point's; its angular velocity is the hand's.
2. Its top normal ``n`` is the grip's third axis (:func:`frisbee_gym.arm.params.grip_axes`: the hand's
   z axis ``z_D``, the wrist flexion axis on the thumb side, tilted by ``GRIP_TILT``). The thesis's disc
   axis ``c3`` points *down* through the underside: ``c3 = -n``; the thesis's ``d1`` is the grip's first
   axis (along the hand, in the disc plane).
   The thrower stands at ``stance_deg`` about the vertical (positive anticlockwise from above) from the
   thesis's N frame: everything is turned by it first, so that downrange +x is the target direction.
3. These give the thesis's 12-state (App. A: N frame x forward, y right, z down; roll phi, pitch theta,
   spin angle gamma with ``[d1 d2 c3] = Rx(phi) Ry(theta) Rz(gamma)``; rates from the angular velocity
   on the C axes ``[phid cos(theta), thetad, phid sin(theta) + gammad]``), and
   ``frisbee_gym.physics.thesis_to_public`` turns that into the flight core's 13-state. Going through
   the thesis's own definitions keeps this function independent of how the public quaternion is laid
   out.
4. The ground is ``z = 0``; the state's horizontal origin is moved below the disc (the flight core's
   convention), so ``range_m`` is measured from the release point along +x (the throw direction x_N).

The release is also summarised in the thesis's terms, relative to the horizontal direction of the
velocity: speed, spin (rate about the disc axis, positive clockwise from above), pitch and roll (thesis
theta and phi in the frame turned by that direction), ``aoa`` = pitch minus the flight-path angle (the
flight core's ``Release`` convention, so ``Release(speed, spin, pitch, roll, aoa, height)`` gives the
same launch when the wobble is zero), the thesis's angle of attack ``alpha = atan(v.c3 / |v_p|)`` (equal to
``aoa`` at zero roll), height and direction (deg, positive to the left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from frisbee_gym.arm.model import HandState

_P = np.array([1.0, -1.0, -1.0])  # public <-> thesis (180 deg about x)


@dataclass(frozen=True)
class ReleaseSummary:
    """The release in the thesis's terms (angles in degrees, rates in rad/s, SI otherwise)."""

    speed: float
    spin: float
    pitch: float
    roll: float
    aoa: float  # pitch minus the flight-path angle: ``Release``'s aoa (equals alpha when roll = 0)
    alpha: float  # the thesis's angle of attack atan(v.c3 / |v_p|), deg
    height: float
    direction: float
    wobble: float  # |angular velocity perpendicular to the disc axis|, rad/s
    kinetic_energy: float  # J, translational + rotational, with the Ultrastar's mass and inertias
    kinetic_energy_translational: float
    kinetic_energy_rotational: float

    def as_dict(self) -> dict[str, float]:
        return dict(self.__dict__)


def _thesis_angles(c3: np.ndarray, d1: np.ndarray) -> tuple[float, float, float]:
    """(phi, theta, gamma) of ``[d1, c3 x d1, c3] = Rx(phi) Ry(theta) Rz(gamma)`` (thesis axes)."""
    th = math.asin(max(-1.0, min(1.0, float(c3[0]))))
    phi = math.atan2(-float(c3[1]), float(c3[2]))
    cp, sp, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    Rx = np.array([[1, 0, 0], [0, cp, -sp], [0, sp, cp]])
    Ry = np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
    d1_c = (Rx @ Ry).T @ d1  # d1 on the intermediate C axes: (cos gamma, sin gamma, 0)
    return phi, th, math.atan2(float(d1_c[1]), float(d1_c[0]))


def _thesis_state(position, velocity, c3_pub, d1_pub, omega_pub) -> np.ndarray:
    c3 = _P * c3_pub
    d1 = _P * d1_pub
    phi, th, gam = _thesis_angles(c3, d1)
    cp, sp, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    R_c = np.array([[1, 0, 0], [0, cp, -sp], [0, sp, cp]]) @ np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
    w_c = R_c.T @ (_P * omega_pub)
    if abs(ct) < 1e-9:
        raise ValueError("disc axis horizontal at release (thesis pitch = +-90 deg): angles undefined")
    phid = w_c[0] / ct
    s = np.empty(12)
    s[0:3] = _P * position
    s[3:6] = _P * velocity
    s[6:12] = (phi, th, phid, w_c[1], w_c[2] - phid * st, gam)
    return s


def hand_to_flight(hand: HandState, *, stance_deg: float = 0.0, grip: np.ndarray | None = None,
                   disc_mass: float = 0.175, Ia: float = 0.002352,
                   Id: float = 0.001219) -> tuple[np.ndarray, ReleaseSummary]:
    """The flight core's 13-state (public frame) of the disc released from ``hand``, and a summary.

    Raises ValueError for a release below the ground, a non-finite hand state, or a disc axis exactly
    horizontal (where the thesis's angles are undefined).
    """
    from frisbee_gym.arm.params import grip_axes
    from frisbee_gym.physics import thesis_to_public

    A = np.asarray(grip_axes() if grip is None else grip, dtype=float)
    if not math.isfinite(stance_deg):
        raise ValueError(f"stance_deg must be finite, got {stance_deg!r}")
    cs, ss = math.cos(math.radians(stance_deg)), math.sin(math.radians(stance_deg))
    Rs = np.array([[cs, -ss, 0.0], [ss, cs, 0.0], [0.0, 0.0, 1.0]])
    pos = Rs @ np.asarray(hand.position, dtype=float)
    vel = Rs @ np.asarray(hand.velocity, dtype=float)
    R = Rs @ np.asarray(hand.R, dtype=float) @ A  # disc axes (d1, d2, n) in world
    w = Rs @ np.asarray(hand.omega, dtype=float)
    for name, a in (("position", pos), ("velocity", vel), ("R", R), ("omega", w)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"hand {name} is not finite: {a}")
    if pos[2] < 0:
        raise ValueError(f"release below the ground (z = {pos[2]:.3f} m)")
    c3 = -R[:, 2]  # down through the underside
    d1 = R[:, 0]
    start = np.array([0.0, 0.0, pos[2]])
    y13 = thesis_to_public(_thesis_state(start, vel, c3, d1, w))

    # summary, in the frame turned to the horizontal direction of the velocity
    psi = math.atan2(vel[1], vel[0]) if math.hypot(vel[0], vel[1]) > 1e-12 else 0.0
    cz, sz = math.cos(-psi), math.sin(-psi)
    Rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    s = _thesis_state(start, Rz @ vel, Rz @ c3, Rz @ d1, Rz @ w)
    speed = float(np.linalg.norm(vel))
    spin = float(w @ c3)
    v_n = float(vel @ c3)
    v_p = float(np.linalg.norm(vel - v_n * c3))
    alpha = math.degrees(math.atan2(v_n, v_p))
    path = math.degrees(math.atan2(vel[2], math.hypot(vel[0], vel[1])))
    wobble = float(np.linalg.norm(w - spin * c3))
    ke_t = 0.5 * disc_mass * speed * speed
    ke_r = 0.5 * (Ia * spin * spin + Id * wobble * wobble)
    summary = ReleaseSummary(
        speed=speed, spin=spin, pitch=math.degrees(s[7]), roll=math.degrees(s[6]),
        aoa=math.degrees(s[7]) - path, alpha=alpha,
        height=float(pos[2]), direction=math.degrees(psi), wobble=wobble,
        kinetic_energy=ke_t + ke_r, kinetic_energy_translational=ke_t, kinetic_energy_rotational=ke_r,
    )
    return y13, summary


def calibrate_grip(aoa_deg: float = 7.5) -> tuple[tuple[float, float], float]:
    """GRIP_TILT and the stance that make the measured release (Table 4-3) level, at ``aoa_deg``, downrange.

    Uses the reference joint state at t = 0 (:func:`frisbee_gym.arm.kinematics.joint_profile`), the
    torso profile, and the independent numpy kinematics (:mod:`frisbee_gym.arm.newton_euler`).
    Returns ``((tilt_x, tilt_y), stance_deg)``; the values are stored in :mod:`frisbee_gym.arm.params`.
    """
    from scipy.optimize import fsolve

    from frisbee_gym.arm import newton_euler as ne
    from frisbee_gym.arm import params as P
    from frisbee_gym.arm.kinematics import joint_profile
    from frisbee_gym.arm.model import torso_vector

    ref = joint_profile()(0.0)
    tor = torso_vector(0.0)

    def summary(tilt):
        dp = P.disc_params(tuple(tilt))
        p, v, R, w = ne.disc_kinematics(ref[:, 0], ref[:, 1], tor, dp)
        hand = HandState(position=p, velocity=v, R=R, omega=w, points=np.zeros((10, 3)))
        return hand_to_flight(hand, grip=np.array(P.grip_axes(tuple(tilt))))[1]

    def resid(tilt):
        s = summary(tilt)
        return [s.roll, s.alpha - aoa_deg]

    tilt = fsolve(resid, [0.0, 0.0], xtol=1e-12)
    s = summary(tilt)
    return (float(tilt[0]), float(tilt[1])), -s.direction
