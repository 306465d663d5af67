"""Frames and sign conventions: the only place where the thesis's frame meets the public frame.

Public frame (everything frisbee-gym exposes): x downrange, y left, z up, origin on the ground below
the release point. SI units, angles in radians inside states.

Thesis frame (Hummel 2003, App. A/B): x forward, y right, z down, ground at z = 0. A thesis vector
maps to the public frame by ``P = diag(1, -1, -1)``, a proper rotation (180 deg about x), so cross
products and pseudovectors (angular velocity, moments) transform the same way as positions.

Disc attitude. The thesis uses roll phi about x, then pitch theta about the new y, then spin gamma
about the symmetry axis c3 (pointing down when level): ``R_thesis = Rx(phi) Ry(theta) Rz(gamma)``.
The public state holds a unit quaternion body->world whose body z axis is the disc normal pointing
*up* (= -c3), body x = thesis d1 and body y = -thesis d2, so ``R_public = P R_thesis P =
Rx(phi) Ry(-theta) Rz(-gamma)``. The numbers keep the thesis's meaning:

* roll phi > 0: right edge down;
* pitch theta > 0: leading edge up;
* spin gammadot > 0: clockwise seen from above (right-hand backhand), i.e. ``omega . normal_up < 0``;
* angle of attack alpha > 0: the air comes from below the disc plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .jit import njit_cached

_P = np.array([1.0, -1.0, -1.0])


# ---------------------------------------------------------------------------------------------
# rotations and quaternions (w, x, y, z), body -> world


def rot_x(a: np.ndarray | float) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def rot_y(a: np.ndarray | float) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rot_z(a: np.ndarray | float) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


@njit_cached(nogil=True, inline="always")
def turn_about_z(c, s, x, y):
    """``(x, y)`` turned about the vertical by the angle whose cosine and sine are ``(c, s)``: the first two
    rows of :func:`rot_z` in scalar compiled code (z is unchanged)."""
    return c * x - s * y, s * x + c * y


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) from unit quaternions (..., 4) [w, x, y, z]."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) with w >= 0 from rotation matrices (..., 3, 3) (:func:`quat_from_matrix`)."""
    R = np.asarray(R, dtype=float)
    shape = R.shape[:-2]
    m = np.ascontiguousarray(R.reshape(-1, 3, 3))
    q = np.empty((m.shape[0], 4))
    _quats_from_matrices(m, q)
    return q.reshape(shape + (4,))


@njit_cached()
def _quats_from_matrices(m, q):
    for i in range(m.shape[0]):
        quat_from_matrix(m[i], q[i])


@njit_cached(nogil=True, inline="always")
def quat_from_matrix(R, q):
    """Unit quaternion ``q`` (4,) = (w, x, y, z), w >= 0, of the proper rotation matrix ``R`` (3, 3) (compiled).

    Shepperd's method: the largest of ``1 + tr``, ``1 + 2 R_ii - tr`` goes under the root (the first
    of equal ones), so the division is never by a small number.
    """
    m00 = R[0, 0]
    m11 = R[1, 1]
    m22 = R[2, 2]
    tr = m00 + m11 + m22
    k = 0
    best = tr
    if m00 > best:
        k = 1
        best = m00
    if m11 > best:
        k = 2
        best = m11
    if m22 > best:
        k = 3
    if k == 0:
        s = 2.0 * math.sqrt(max(1.0 + tr, 1e-300))
        w, x, y, z = 0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    elif k == 1:
        s = 2.0 * math.sqrt(max(1.0 + m00 - m11 - m22, 1e-300))
        w, x, y, z = (R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s
    elif k == 2:
        s = 2.0 * math.sqrt(max(1.0 + m11 - m00 - m22, 1e-300))
        w, x, y, z = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(max(1.0 + m22 - m00 - m11, 1e-300))
        w, x, y, z = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    nq = math.sqrt(w * w + x * x + y * y + z * z)
    q[0] = w / nq
    q[1] = x / nq
    q[2] = y / nq
    q[3] = z / nq


# ---------------------------------------------------------------------------------------------
# the thesis frame <-> the public frame


def thesis_to_public(s12: np.ndarray) -> np.ndarray:
    """Thesis state(s) ``[x y z vx vy vz phi theta phid thetad gammad gamma]`` (..., 12) to public (..., 13)."""
    s = np.asarray(s12, dtype=float)
    if s.shape[-1] != 12:
        raise ValueError(f"a thesis state has 12 numbers, got shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ValueError("thesis state contains NaN or inf")
    phi, th, phid, thd, gd, gam = (s[..., k] for k in (6, 7, 8, 9, 10, 11))
    out = np.empty(s.shape[:-1] + (13,))
    out[..., 0:3] = s[..., 0:3] * _P
    out[..., 3:6] = s[..., 3:6] * _P
    R_pub = rot_x(phi) @ rot_y(-th) @ rot_z(-gam)
    out[..., 6:10] = matrix_to_quat(R_pub)
    # omega in C components [phid ct, thd, phid st + gd]; world (thesis) = R_C @ omega_C
    R_c = rot_x(phi) @ rot_y(th)
    w_c = np.stack([phid * np.cos(th), thd, phid * np.sin(th) + gd], -1)
    w_thesis = np.einsum("...ij,...j->...i", R_c, w_c)
    out[..., 10:13] = w_thesis * _P
    return out


def public_to_thesis(y13: np.ndarray, gamma_unwrap: bool = False) -> np.ndarray:
    """Public state(s) (..., 13) to thesis states (..., 12). gamma is wrapped to (-pi, pi] unless
    ``gamma_unwrap`` (then unwrapped along axis 0, for trajectories). Singular at theta = +-90 deg,
    where the thesis's angles are undefined (phid is then reported as 0)."""
    y = np.asarray(y13, dtype=float)
    if y.shape[-1] != 13:
        raise ValueError(f"a public state has 13 numbers, got shape {y.shape}")
    out = np.empty(y.shape[:-1] + (12,))
    out[..., 0:3] = y[..., 0:3] * _P
    out[..., 3:6] = y[..., 3:6] * _P
    R_t = _P[:, None] * quat_to_matrix(y[..., 6:10]) * _P  # P R_pub P
    c3 = R_t[..., :, 2]
    th = np.arcsin(np.clip(c3[..., 0], -1.0, 1.0))
    phi = np.arctan2(-c3[..., 1], c3[..., 2])
    R_c = rot_x(phi) @ rot_y(th)
    Rz = np.swapaxes(R_c, -1, -2) @ R_t
    gam = np.arctan2(Rz[..., 1, 0], Rz[..., 0, 0])
    if gamma_unwrap and gam.ndim >= 1:
        gam = np.unwrap(gam, axis=0)
    w_t = y[..., 10:13] * _P
    w_c = np.einsum("...ji,...j->...i", R_c, w_t)
    ct = np.cos(th)
    safe = np.abs(ct) > 1e-12
    phid = np.where(safe, w_c[..., 0] / np.where(safe, ct, 1.0), 0.0)
    out[..., 6] = phi
    out[..., 7] = th
    out[..., 8] = phid
    out[..., 9] = w_c[..., 1]
    out[..., 10] = w_c[..., 2] - phid * np.sin(th)
    out[..., 11] = gam
    return out


def pose_to_state(position: np.ndarray, velocity: np.ndarray, R: np.ndarray, omega_world: np.ndarray) -> np.ndarray:
    """Public 13-state from a pose: R's columns are the disc body axes in world (column 3 = normal up)."""
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-8) or np.linalg.det(R) < 0:
        raise ValueError("R must be a 3x3 proper rotation matrix")
    out = np.empty(13)
    out[0:3] = position
    out[3:6] = velocity
    out[6:10] = matrix_to_quat(R)
    out[10:13] = omega_world
    if not np.all(np.isfinite(out)):
        raise ValueError("pose contains NaN or inf")
    return out


def normal_up(y13: np.ndarray) -> np.ndarray:
    """The disc normal (top face, up when level) in world axes, from public states (..., 13)."""
    return quat_to_matrix(np.asarray(y13)[..., 6:10])[..., :, 2]


# ---------------------------------------------------------------------------------------------
# release conditions


@dataclass(frozen=True)
class Release:
    """A throw's release, following the thesis's first x0 set (App. A).

    Attributes:
        speed: m/s, >= 0.
        spin: rad/s about the disc axis, positive clockwise seen from above (right-hand backhand).
        pitch: deg, positive leading edge up (thesis theta).
        roll: deg, positive right edge down (thesis phi).
        aoa: deg, angle of attack; the velocity points (pitch - aoa) above the horizontal.
        height: m, release height of the centre of mass above the ground.
        direction: deg, azimuth of the throw, positive turns it to the left (towards +y).
    """

    speed: float
    spin: float
    pitch: float
    roll: float
    aoa: float
    height: float = 1.0
    direction: float = 0.0

    def __post_init__(self) -> None:
        for name in ("speed", "spin", "pitch", "roll", "aoa", "height", "direction"):
            v = float(getattr(self, name))
            if not math.isfinite(v):
                raise ValueError(f"release {name} must be finite, got {v!r}")
            object.__setattr__(self, name, v)
        if self.speed < 0:
            raise ValueError(f"release speed must be >= 0 m/s, got {self.speed}")
        if self.height < 0:
            raise ValueError(f"release height must be >= 0 m, got {self.height}")
        if abs(self.pitch) > 90 or abs(self.roll) > 180:
            raise ValueError("release pitch must lie in [-90, 90] deg and roll in [-180, 180] deg")

    def state(self) -> np.ndarray:
        return release_state(self)


def release_states(speed, spin, pitch, roll, aoa, height=1.0, direction=0.0) -> np.ndarray:
    """Public initial states (N, 13) for arrays of release conditions (broadcast; angles in degrees)."""
    arrs = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=float))
                                 for a in (speed, spin, pitch, roll, aoa, height, direction)))
    v, h = arrs[0], arrs[5]
    names = ("speed", "spin", "pitch", "roll", "aoa", "height", "direction")
    for name, a in zip(names, arrs, strict=True):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"release {name} contains NaN or inf")
    if np.any(v < 0):
        raise ValueError("release speed must be >= 0 m/s")
    if np.any(h < 0):
        raise ValueError("release height must be >= 0 m")
    y = np.empty(v.shape + (13,))
    flat = [np.array(a, dtype=float).ravel() for a in arrs]  # copies: broadcast views are read-only
    _release_states_into(*flat, y.reshape(-1, 13))
    return y


@njit_cached(inline="always")
def normalize_quaternion(y):
    """Scale ``y[6:10]`` (a 13-state's quaternion) to unit norm in place; returns the norm it had. The
    sum is taken as (w^2 + y^2) + (x^2 + z^2), the order numpy's einsum used here before this was
    compiled, so that states normalized by either agree to the bit."""
    qn = math.sqrt((y[6] * y[6] + y[8] * y[8]) + (y[7] * y[7] + y[9] * y[9]))
    if qn > 0.0:
        for k in range(6, 10):
            y[k] /= qn
    return qn


@njit_cached()
def normalize_quaternions(Y):
    """:func:`normalize_quaternion` on every row of (N, 13) ``Y``; returns the smallest norm found."""
    smallest = math.inf
    for i in range(Y.shape[0]):
        smallest = min(smallest, normalize_quaternion(Y[i]))
    return smallest


@njit_cached()
def _release_states_into(v, w, pit, rol, aoa, h, dirn, out):
    for i in range(v.shape[0]):
        release_state_into(v[i], w[i], pit[i], rol[i], aoa[i], h[i], dirn[i], out[i])


@njit_cached(inline="always")
def release_state_into(speed, spin, pitch, roll, aoa, height, direction, y):
    """The public initial state (13,) of one release, written into ``y`` (compiled; angles in degrees).

    The thesis's first x0 set (App. A) mapped to the public frame in closed form: the same as
    thesis_to_public of ``[0 0 -h, v cos g, 0, -v sin g, phi, theta, 0, 0, spin, 0]`` (tests check it),
    ``R_pub = rot_x(phi) rot_y(-theta)``, ``q = (cos phi/2, sin phi/2, 0, 0) (x) (cos theta/2, 0, -sin theta/2, 0)``,
    then turned by ``direction`` about z.
    """
    th = math.radians(pitch)
    ph = math.radians(roll)
    gam_flight = th - math.radians(aoa)  # flight-path angle above the horizontal
    cp, sp = math.cos(0.5 * ph), math.sin(0.5 * ph)
    ct, st = math.cos(0.5 * th), math.sin(0.5 * th)
    px, py = 0.0, 0.0
    vx = speed * math.cos(gam_flight)
    vy = 0.0
    # spin about the thesis's c3 (down), omega = spin * R_C[:, 2], then P = diag(1, -1, -1)
    wx = spin * math.sin(th)
    wy = spin * math.sin(ph) * math.cos(th)
    qw, qx, qy, qz = cp * ct, sp * ct, -cp * st, -sp * st
    if direction != 0.0:  # rotate positions, velocities, angular velocities and attitude about z
        psi = math.radians(direction)
        c, s_ = math.cos(psi), math.sin(psi)
        vx, vy = c * vx, s_ * vx
        wx, wy = c * wx - s_ * wy, s_ * wx + c * wy
        cz, sz = math.cos(0.5 * psi), math.sin(0.5 * psi)  # (cz, 0, 0, sz) (x) q
        qw, qx, qy, qz = cz * qw - sz * qz, cz * qx - sz * qy, cz * qy + sz * qx, cz * qz + sz * qw
        if qw < 0.0:
            qw, qx, qy, qz = -qw, -qx, -qy, -qz
    y[0] = px
    y[1] = py
    y[2] = height
    y[3] = vx
    y[4] = vy
    y[5] = speed * math.sin(gam_flight)
    y[6] = qw
    y[7] = qx
    y[8] = qy
    y[9] = qz
    y[10] = wx
    y[11] = wy
    y[12] = -spin * math.cos(ph) * math.cos(th)


def release_state(release: Release) -> np.ndarray:
    """Public initial state (13,) of one release."""
    r = release  # validated on construction
    y = np.empty(13)
    _release_state(r.speed, r.spin, r.pitch, r.roll, r.aoa, r.height, r.direction, y)
    return y


@njit_cached()
def _release_state(speed, spin, pitch, roll, aoa, height, direction, y):
    release_state_into(speed, spin, pitch, roll, aoa, height, direction, y)
