"""Release: the hand's state becomes the disc's initial state for the flight core.

One conversion, :func:`hand_to_flight`, documented here and in ``docs/arm.md``:

1. The disc is fixed in the hand until release (:func:`frisbee_gym.arm.params.disc_offset`). Its
   centre's position and velocity are the hand point's; its angular velocity is the hand's.
2. Its top normal ``n`` is the grip's third axis (:func:`frisbee_gym.arm.params.grip_axes`: the hand's
   z axis ``z_D``, the wrist flexion axis on the thumb side, tilted by ``GRIP_TILT``). The thesis's disc
   axis ``c3`` points *down* through the underside: ``c3 = -n``; the thesis's ``d1`` is the grip's first
   axis (along the hand, in the disc plane).
   The thrower stands at ``stance_deg`` about the vertical (positive anticlockwise from above) from the
   thesis's N frame: everything is turned by it first, so that downrange +x is the target direction.
3. The disc's axes in world, ``D = Rs R_hand grip`` (``Rs`` the stance turn), are exactly the public
   state's body axes (:mod:`frisbee_gym.physics.frames`: body x = the thesis's d1, body y = n x d1 =
   -d2, body z = n = -c3), so the public quaternion is D's (Shepperd's method) and the angular velocity
   is the hand's: closed form, compiled (:func:`disc_release`), no angles in between. The tests check it
   against the thesis's own definitions (App. A angles -> ``frisbee_gym.physics.thesis_to_public``).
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
from frisbee_gym.arm.params import IA_DISC, ID_DISC, MASS_DISC, grip_axes
from frisbee_gym.physics.frames import quat_from_matrix, turn_about_z
from frisbee_gym.physics.jit import njit_cached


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


# layout of the summary vector written by :func:`disc_release` (the fields of ReleaseSummary, in order)
SUMMARY_FIELDS = ("speed", "spin", "pitch", "roll", "aoa", "alpha", "height", "direction", "wobble",
                  "kinetic_energy", "kinetic_energy_translational", "kinetic_energy_rotational")
N_SUMMARY = len(SUMMARY_FIELDS)
_RAD2DEG = 180.0 / math.pi


@njit_cached(nogil=True, inline="always")
def pivot_release(v, w, n, r, brake, disc_mass, Ia):
    """The disc pivoting out of the fingers at release: ``v``, ``w`` (3,) are updated in place.

    The fingers hold the rim at the grip point G, ``r`` = G -> disc centre (3,) in world axes, in the
    disc plane (normal ``n``). Rigidly gripped, the disc moves with the hand. At release the grip stops
    transmitting a moment and, for the last instant, holds the rim as a pin while the hand is braked
    (Sec. 4.5: the elbow's negative power decelerates the forearm): the rim point G loses ``dv`` of its
    velocity along ``e``, the direction in which the spin carries the disc centre relative to G
    (``e = sign(w_n) t``, ``t = n x r / R``: in the disc plane, across r). The pin's impulse acts at G
    along e, so it changes only the spin w_n and the centre's velocity along e; the disc's angular
    momentum about G is conserved (Goldstein Ch. 5; the standard sudden-pin problem):

        Ia w_n' + m (r x v_C') . n = Ia w_n + m (r x v_C) . n,   v_C' = v_G' + w' x r,   v_G' = v_G - dv e

    which gives, with ``I_G = Ia + m R^2`` (R = |r|):

        w_n' = w_n + m R dv (e . t) / I_G,        v_C' = v_C - dv e + (w_n' - w_n) R t.

    The spin grows in whichever sense the hand gave it (e . t = sign(w_n)); the wobble components of w
    are unchanged. No spin (w_n = 0): no pivot. ``dv = brake * max(0, v_G . e)``: ``brake`` is the
    fraction of G's velocity along e that the fingers lose (0: rigid grip, nothing changes; 1: G stops
    along e). The energy the pin takes is ``J (v_G . e + v_G' . e) / 2`` with the impulse
    ``J = m_G dv``, ``m_G = m Ia / I_G`` (tests/test_arm_variants.py checks both).
    """
    if brake == 0.0:
        return
    R2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    wn = w[0] * n[0] + w[1] * n[1] + w[2] * n[2]
    if wn == 0.0 or R2 == 0.0:
        return
    R = math.sqrt(R2)
    tx = (n[1] * r[2] - n[2] * r[1]) / R
    ty = (n[2] * r[0] - n[0] * r[2]) / R
    tz = (n[0] * r[1] - n[1] * r[0]) / R
    sg = 1.0 if wn > 0.0 else -1.0
    ex = sg * tx  # e = sign(w_n) t: where the spin carries the centre relative to G
    ey = sg * ty
    ez = sg * tz
    # G's velocity: v_G = v_C - w x r
    vgx = v[0] - (w[1] * r[2] - w[2] * r[1])
    vgy = v[1] - (w[2] * r[0] - w[0] * r[2])
    vgz = v[2] - (w[0] * r[1] - w[1] * r[0])
    dv = brake * max(0.0, vgx * ex + vgy * ey + vgz * ez)
    dw = disc_mass * R * dv * (ex * tx + ey * ty + ez * tz) / (Ia + disc_mass * R2)
    v[0] += -dv * ex + dw * R * tx
    v[1] += -dv * ey + dw * R * ty
    v[2] += -dv * ez + dw * R * tz
    w[0] += dw * n[0]
    w[1] += dw * n[1]
    w[2] += dw * n[2]


@njit_cached(nogil=True)
def disc_release(pos, vel, R_hand, omega, grip, cs, ss, disc_mass, Ia, Id, r_gc, brake, y13, summ):
    """The disc's public 13-state ``y13`` and its summary ``summ`` (N_SUMMARY,) from the hand's state.

    ``pos``, ``vel``, ``omega`` (3,) and ``R_hand`` (3, 3) in the thesis N frame (x_N, y left, z up);
    ``grip`` (3, 3) the disc axes (d1, d2, n) in hand axes; ``(cs, ss)`` = cos, sin of the stance angle;
    ``r_gc`` (3,) grip point -> disc centre in hand axes and ``brake`` the pivot's (:func:`pivot_release`;
    ``brake = 0`` is the rigid grip).
    Closed form: with ``Rs`` the stance turn, the disc's axes in world are ``D = Rs R_hand grip``, and
    D's columns are exactly the public state's body axes (x = the thesis's d1, y = n x d1 = -d2, z = the
    top normal n = -c3; :mod:`frisbee_gym.physics.frames`), so the quaternion is D's. Returns 0, or
    1 for a non-finite hand state, 2 for a release below the ground (nothing is written then).
    """
    p = np.empty(3)
    v = np.empty(3)
    w = np.empty(3)
    D = np.empty((3, 3))
    for i in range(3):
        if not (math.isfinite(pos[i]) and math.isfinite(vel[i]) and math.isfinite(omega[i])):
            return 1
        for j in range(3):
            if not math.isfinite(R_hand[i, j]):
                return 1
    # the stance turn about the vertical: p = Rs pos, v = Rs vel, w = Rs omega
    p[0], p[1] = turn_about_z(cs, ss, pos[0], pos[1])
    p[2] = pos[2]
    v[0], v[1] = turn_about_z(cs, ss, vel[0], vel[1])
    v[2] = vel[2]
    w[0], w[1] = turn_about_z(cs, ss, omega[0], omega[1])
    w[2] = omega[2]
    if p[2] < 0.0:
        return 2
    for j in range(3):
        a0 = R_hand[0, 0] * grip[0, j] + R_hand[0, 1] * grip[1, j] + R_hand[0, 2] * grip[2, j]
        a1 = R_hand[1, 0] * grip[0, j] + R_hand[1, 1] * grip[1, j] + R_hand[1, 2] * grip[2, j]
        a2 = R_hand[2, 0] * grip[0, j] + R_hand[2, 1] * grip[1, j] + R_hand[2, 2] * grip[2, j]
        D[0, j], D[1, j] = turn_about_z(cs, ss, a0, a1)
        D[2, j] = a2
    if brake != 0.0:
        rw = np.empty(3)
        for i in range(3):
            rw[i] = R_hand[i, 0] * r_gc[0] + R_hand[i, 1] * r_gc[1] + R_hand[i, 2] * r_gc[2]
        rw[0], rw[1] = turn_about_z(cs, ss, rw[0], rw[1])
        pivot_release(v, w, D[:, 2], rw, brake, disc_mass, Ia)
    y13[0] = 0.0
    y13[1] = 0.0
    y13[2] = p[2]
    for i in range(3):
        y13[3 + i] = v[i]
        y13[10 + i] = w[i]
    q = np.empty(4)
    quat_from_matrix(D, q)
    for i in range(4):
        y13[6 + i] = q[i]
    # summary: c3 = -n (down through the underside), in the frame turned to the velocity's heading
    nx = D[0, 2]
    ny = D[1, 2]
    nz = D[2, 2]
    speed = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    vh = math.hypot(v[0], v[1])
    psi = math.atan2(v[1], v[0]) if vh > 1e-12 else 0.0
    cz = math.cos(psi)
    sz = math.sin(psi)
    nhx = cz * nx + sz * ny  # Rz(-psi) n
    nhy = -sz * nx + cz * ny
    # thesis c3 = P (-n_h), P = diag(1, -1, -1): theta = asin(c3_x), phi = atan2(-c3_y, c3_z)
    theta = math.asin(max(-1.0, min(1.0, -nhx)))
    phi = math.atan2(-nhy, nz)
    spin = -(w[0] * nx + w[1] * ny + w[2] * nz)  # about c3, positive clockwise from above
    v_n = -(v[0] * nx + v[1] * ny + v[2] * nz)
    px_ = v[0] + v_n * nx  # the velocity in the disc plane: v - v_n c3
    py_ = v[1] + v_n * ny
    pz_ = v[2] + v_n * nz
    v_p = math.sqrt(px_ * px_ + py_ * py_ + pz_ * pz_)
    path = math.atan2(v[2], vh)
    ox = w[0] + spin * nx  # the angular velocity off the disc axis: w - spin c3, c3 = -n
    oy = w[1] + spin * ny
    oz = w[2] + spin * nz
    wobble = math.sqrt(ox * ox + oy * oy + oz * oz)
    ke_t = 0.5 * disc_mass * speed * speed
    ke_r = 0.5 * (Ia * spin * spin + Id * wobble * wobble)
    summ[0] = speed
    summ[1] = spin
    summ[2] = theta * _RAD2DEG
    summ[3] = phi * _RAD2DEG
    summ[4] = (theta - path) * _RAD2DEG
    summ[5] = math.atan2(v_n, v_p) * _RAD2DEG
    summ[6] = p[2]
    summ[7] = psi * _RAD2DEG
    summ[8] = wobble
    summ[9] = ke_t + ke_r
    summ[10] = ke_t
    summ[11] = ke_r
    return 0


def summary_from_vector(summ: np.ndarray) -> ReleaseSummary:
    """The :class:`ReleaseSummary` of a vector written by :func:`disc_release`."""
    return ReleaseSummary(**{k: float(x) for k, x in zip(SUMMARY_FIELDS, summ, strict=True)})


def hand_to_flight(hand: HandState, *, stance_deg: float = 0.0, grip: np.ndarray | None = None,
                   disc_mass: float = MASS_DISC, Ia: float = IA_DISC, Id: float = ID_DISC,
                   grip_to_centre: np.ndarray | None = None,
                   pivot_brake: float = 0.0) -> tuple[np.ndarray, ReleaseSummary]:
    """The flight core's 13-state (public frame) of the disc released from ``hand``, and a summary.

    The numbers are :func:`disc_release`'s (compiled, closed form). ``pivot_brake`` > 0 lets the disc pivot
    out of the fingers (:func:`pivot_release`) about the grip point, ``grip_to_centre`` (3,) hand axes
    from the grip point to the disc centre (needed then). ``disc_mass``, ``Ia``, ``Id``: the released disc's
    mass and inertias (default: the Ultrastar, :class:`frisbee_gym.physics.Disc`'s defaults). Raises
    ValueError for a release below the ground, a non-finite hand state or stance, or a pivot brake
    outside [0, 1].
    """
    A = np.ascontiguousarray(grip_axes() if grip is None else grip, dtype=float)
    if not math.isfinite(stance_deg):
        raise ValueError(f"stance_deg must be finite, got {stance_deg!r}")
    arrays = {}
    for name in ("position", "velocity", "R", "omega"):
        a = np.ascontiguousarray(getattr(hand, name), dtype=float)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"hand {name} is not finite: {a}")
        arrays[name] = a
    if not 0.0 <= pivot_brake <= 1.0:
        raise ValueError(f"pivot_brake must lie in [0, 1], got {pivot_brake!r}")
    if pivot_brake > 0.0 and grip_to_centre is None:
        raise ValueError("pivot_brake > 0 needs grip_to_centre (grip point -> disc centre, hand axes)")
    r_gc = np.zeros(3) if grip_to_centre is None else np.ascontiguousarray(grip_to_centre, dtype=float)
    y13 = np.empty(13)
    summ = np.empty(N_SUMMARY)
    rad = math.radians(stance_deg)
    code = disc_release(arrays["position"], arrays["velocity"], arrays["R"], arrays["omega"], A, math.cos(rad),
                        math.sin(rad), float(disc_mass), float(Ia), float(Id), r_gc, float(pivot_brake), y13,
                        summ)
    if code == 2:
        raise ValueError(f"release below the ground (z = {arrays['position'][2]:.3f} m)")
    return y13, summary_from_vector(summ)
