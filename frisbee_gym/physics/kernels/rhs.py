"""The right-hand sides: the quaternion form (public frame, the default), the thesis's Euler-angle form
(App. B, thesis frame) and the gyroscopic split of the quaternion form that METHOD_ARK3 integrates, with
the split's state conversions."""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit_cached
from .aerodynamics import aero, wind_scale
from .records import _G, _IA, _ID, _M, _WX, _WY, _WZ, FORM_QUAT, N_SPLIT


@njit_cached(inline="always")
def _unit_quaternion(y):
    """The attitude quaternion ``y[6:10]`` (w, x, y, z), normalised."""
    qw, qx, qy, qz = y[6], y[7], y[8], y[9]
    qn = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    return qw / qn, qx / qn, qy / qn, qz / qn


@njit_cached(inline="always")
def _body_z(qw, qx, qy, qz):
    """The body z axis in the world: the third column of R(q), q a unit quaternion."""
    return 2 * (qx * qz + qy * qw), 2 * (qy * qz - qx * qw), 1 - 2 * (qx * qx + qy * qy)


@njit_cached(inline="always")
def _aero_public(y, nx, ny, nz, wx, wy, wz, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag):
    """:func:`aero` at public-frame state ``y`` (position, velocity in ``y[0:6]``) in the wind of ``p``,
    scaled with the height (normal ``n`` and angular velocity ``w`` as :func:`aero` takes them)."""
    ws = wind_scale(y[2], p)
    return aero(y[3] - ws * p[_WX], y[4] - ws * p[_WY], y[5] - p[_WZ], nx, ny, nz, wx, wy, wz,
                p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag)


@njit_cached(inline="always")
def _translation(y, Fx, Fy, Fz, m, g_z, out):
    """``out[0:6]``: velocity and acceleration, force ``F`` on mass ``m`` and gravity ``g_z`` along z."""
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = Fx / m
    out[4] = Fy / m
    out[5] = Fz / m + g_z


@njit_cached(inline="always")
def rhs_quat(y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out):
    """Singularity-free Newton-Euler equations in the public frame (the default formulation)."""
    qw, qx, qy, qz = _unit_quaternion(y)
    # rotation matrix body -> world
    r00 = 1 - 2 * (qy * qy + qz * qz)
    r01 = 2 * (qx * qy - qz * qw)
    r02 = 2 * (qx * qz + qy * qw)
    r10 = 2 * (qx * qy + qz * qw)
    r11 = 1 - 2 * (qx * qx + qz * qz)
    r12 = 2 * (qy * qz - qx * qw)
    r20 = 2 * (qx * qz - qy * qw)
    r21 = 2 * (qy * qz + qx * qw)
    r22 = 1 - 2 * (qx * qx + qy * qy)
    wx, wy, wz = y[10], y[11], y[12]
    Fx, Fy, Fz, Mx, My, Mz = _aero_public(y, -r02, -r12, -r22, wx, wy, wz, p, kind, t1x, t1c, n1, t2x, t2y, t2c,
                                          diag)
    _translation(y, Fx, Fy, Fz, p[_M], -p[_G], out)  # gravity, public z up
    # Euler's equations in body axes, Id = Ixx = Iyy, Ia = Izz (Sec. 2.3.2, eq. 2.12)
    Ia = p[_IA]
    Id = p[_ID]
    bx = r00 * wx + r10 * wy + r20 * wz
    by = r01 * wx + r11 * wy + r21 * wz
    bz = r02 * wx + r12 * wy + r22 * wz
    mbx = r00 * Mx + r10 * My + r20 * Mz
    mby = r01 * Mx + r11 * My + r21 * Mz
    mbz = r02 * Mx + r12 * My + r22 * Mz
    dbx = (mbx - (Ia - Id) * by * bz) / Id
    dby = (mby + (Ia - Id) * bz * bx) / Id
    dbz = mbz / Ia
    out[10] = r00 * dbx + r01 * dby + r02 * dbz
    out[11] = r10 * dbx + r11 * dby + r12 * dbz
    out[12] = r20 * dbx + r21 * dby + r22 * dbz
    # quaternion kinematics, world angular velocity: qdot = 1/2 (0, w) (x) q
    out[6] = -0.5 * (wx * qx + wy * qy + wz * qz)
    out[7] = 0.5 * (qw * wx + wy * qz - wz * qy)
    out[8] = 0.5 * (qw * wy + wz * qx - wx * qz)
    out[9] = 0.5 * (qw * wz + wx * qy - wy * qx)


@njit_cached(inline="always")
def rhs_euler(y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out):
    """The thesis's 12-state equations exactly as App. B ``discfltEOM.m`` (thesis frame, z down)."""
    f = y[6]
    th = y[7]
    st = math.sin(th)
    ct = math.cos(th)
    sf = math.sin(f)
    cf = math.cos(f)
    fd = y[8]
    thd = y[9]
    gd = y[10]
    # T_c_N = [[ct, st*sf, -st*cf], [0, cf, sf], [st, -ct*sf, ct*cf]]; rows c1, c2, c3 in N
    c1x, c1y, c1z = ct, st * sf, -st * cf
    c2x, c2y, c2z = 0.0, cf, sf
    c3x, c3y, c3z = st, -ct * sf, ct * cf
    # omegaD_N_inC = [fd*ct, thd, fd*st + gd]; in N: T_c_N' * omegaC
    oc1 = fd * ct
    oc2 = thd
    oc3 = fd * st + gd
    wx = c1x * oc1 + c2x * oc2 + c3x * oc3
    wy = c1y * oc1 + c2y * oc2 + c3y * oc3
    wz = c1z * oc1 + c2z * oc2 + c3z * oc3
    # thesis frame wind = (wx, -wy, -wz) of the public wind; the height is -z (thesis z down)
    ws = wind_scale(-y[2], p)
    Fx, Fy, Fz, Mx, My, Mz = aero(
        y[3] - ws * p[_WX], y[4] + ws * p[_WY], y[5] + p[_WZ], c3x, c3y, c3z, wx, wy, wz,
        p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag,
    )
    Ia = p[_IA]
    Id = p[_ID]
    M1 = c1x * Mx + c1y * My + c1z * Mz  # M = T_c_N * M_N, expressed in C
    M2 = c2x * Mx + c2y * My + c2z * Mz
    M3 = c3x * Mx + c3y * My + c3z * Mz
    _translation(y, Fx, Fy, Fz, p[_M], p[_G], out)  # FgN = [0 0 m*g], z down
    out[6] = fd
    out[7] = thd
    fdd = (M1 + Id * thd * fd * st - Ia * thd * (fd * st + gd) + Id * thd * fd * st) / Id / ct
    out[8] = fdd
    out[9] = (M2 + Ia * fd * ct * (fd * st + gd) - Id * fd * fd * ct * st) / Id
    out[10] = (M3 - Ia * (fdd * st + thd * fd * ct)) / Ia
    out[11] = gd
    out[12] = 0.0


@njit_cached(inline="always")
def _rhs(form, y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out):
    if form == FORM_QUAT:
        rhs_quat(y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out)
    else:
        rhs_euler(y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out)



@njit_cached(inline="always")
def rhs_split(z, p, kind, t1x, t1c, n1, t2x, t2y, t2c, out):
    """The quaternion form's physics in gyroscopic-split variables (public frame), for METHOD_ARK3.

    State ``z`` (N_SPLIT = 15): ``[x y z vx vy vz | qc (4) | wp (3) | s | gamma]``. ``qc`` is the attitude
    of a non-spinning frame whose z axis is the disc normal ``n`` (up); it turns with ``wp``, the in-plane
    angular velocity (``wp . n = 0``). ``s = w . n`` is the spin (negative = clockwise seen from above)
    and ``gamma`` the spin angle, so the body attitude is ``qc (x) rot_z(gamma)`` and ``w = wp + s n``.

    For an axisymmetric body, H = Id w + (Ia - Id) s n and dH/dt = M give exactly (Sec. 2.3.2, eq. 2.12
    rewritten in these variables)::

        ds/dt  = (M . n) / Ia
        dwp/dt = M_perp / Id  +  Omega n x wp,     Omega = Ia s / Id   (gyroscopic term)
        dqc/dt = 1/2 (0, wp) (x) qc,               dgamma/dt = s

    ``out`` receives every term except the gyroscopic one, which is returned as ``(nx, ny, nz, Omega)``
    so that the integrator can treat it implicitly.
    """
    qw, qx, qy, qz = _unit_quaternion(z)
    nx, ny, nz = _body_z(qw, qx, qy, qz)  # the normal, up
    s = z[13]
    px, py, pz = z[10], z[11], z[12]
    Fx, Fy, Fz, Mx, My, Mz = _aero_public(z, -nx, -ny, -nz, px + s * nx, py + s * ny, pz + s * nz,
                                          p, kind, t1x, t1c, n1, t2x, t2y, t2c, np.empty(0))
    Ia = p[_IA]
    Id = p[_ID]
    _translation(z, Fx, Fy, Fz, p[_M], -p[_G], out)  # gravity, public z up
    out[6] = -0.5 * (px * qx + py * qy + pz * qz)
    out[7] = 0.5 * (qw * px + py * qz - pz * qy)
    out[8] = 0.5 * (qw * py + pz * qx - px * qz)
    out[9] = 0.5 * (qw * pz + px * qy - py * qx)
    Mn = Mx * nx + My * ny + Mz * nz
    out[10] = (Mx - Mn * nx) / Id
    out[11] = (My - Mn * ny) / Id
    out[12] = (Mz - Mn * nz) / Id
    out[13] = Mn / Ia
    out[14] = s
    return nx, ny, nz, Ia * s / Id


@njit_cached(inline="always")
def _unit_normal(z):
    qw, qx, qy, qz = z[6], z[7], z[8], z[9]
    qn2 = qw * qw + qx * qx + qy * qy + qz * qz
    return (2 * (qx * qz + qy * qw) / qn2, 2 * (qy * qz - qx * qw) / qn2,
            (qw * qw - qx * qx - qy * qy + qz * qz) / qn2)


@njit_cached(inline="always")
def _gyro_term(z, nx, ny, nz, om, out):
    """``out[10:13] = Omega n x wp`` (the implicit part), other entries zero."""
    for k in range(N_SPLIT):
        out[k] = 0.0
    out[10] = om * (ny * z[12] - nz * z[11])
    out[11] = om * (nz * z[10] - nx * z[12])
    out[12] = om * (nx * z[11] - ny * z[10])


@njit_cached(inline="always")
def to_split(y, z):
    """Public 13-state -> split state (gamma = 0, qc = the body attitude at this instant)."""
    for k in range(10):
        z[k] = y[k]
    nx, ny, nz = _unit_normal(y)
    s = y[10] * nx + y[11] * ny + y[12] * nz
    z[10] = y[10] - s * nx
    z[11] = y[11] - s * ny
    z[12] = y[12] - s * nz
    z[13] = s
    z[14] = 0.0


@njit_cached(inline="always")
def from_split(z, y):
    """Split state -> public 13-state: q = qc (x) (cos g/2, 0, 0, sin g/2), w = wp + s n."""
    qw, qx, qy, qz = _unit_quaternion(z)
    c = math.cos(0.5 * z[14])
    sg = math.sin(0.5 * z[14])
    for k in range(6):
        y[k] = z[k]
    y[6] = qw * c - qz * sg
    y[7] = qx * c + qy * sg
    y[8] = qy * c - qx * sg
    y[9] = qz * c + qw * sg
    nx, ny, nz = _body_z(qw, qx, qy, qz)
    y[10] = z[10] + z[13] * nx
    y[11] = z[11] + z[13] * ny
    y[12] = z[12] + z[13] * nz
