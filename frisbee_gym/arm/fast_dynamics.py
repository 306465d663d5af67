"""A third formulation of the arm's dynamics: the TMT equations of :mod:`frisbee_gym.arm.newton_euler`,
hand-written in scalar numba code as a fast drop-in for the generated Kane code's ``eval_mf``.

:func:`eval_mf_fast` ``(q, u, tor, tau, dp, M, F)`` writes the mass matrix ``M`` (6, 6) and the forcing
``F`` (6,) of ``M u' = F``, with the arguments and the meaning of
:func:`frisbee_gym.arm._generated_arm.eval_mf`. The equations are those of ``newton_euler.py`` (the
principle of virtual power applied to each body's Newton-Euler equations):

    M = sum_b  m_b Jv_b^T Jv_b + Jw_b^T I_b Jw_b
    F = sum_b -m_b Jv_b^T (a_b^0 - g) - Jw_b^T (I_b alpha_b^0 + w_b x I_b w_b) + Q_tau

over the clavicle, scapula, humerus, ulna, radius and hand, with the disc (``dp``) merged into the hand
as one rigid body (composite mass, centre of mass and, by the parallel-axis theorem, inertia about it:
exact, since the two share the hand's frame). ``Jv_b``, ``Jw_b`` are the partial velocities of the body's
centre of mass and its angular velocity with respect to ``u``; ``a_b^0``, ``alpha_b^0`` the accelerations
with ``u' = 0``. Frames, angular velocities, bias accelerations and Jacobians are propagated from the torso
outwards in world axes, as 3-tuples and (3, n) columns, using the structure of the arm:

* the angular Jacobian of the humerus chain is the joint axes ``E[:, :k]`` (the k joints before the
  body), so one (3, 6) array of joint axes serves the four of them, and a body's ``Jv`` has only
  those k columns (and the clavicle and scapula only the columns of ``u0, u1``, through the App. C rate
  regressions of :func:`frisbee_gym.arm.params.shoulder_complex_angles`);
* the rotational term is formed in body axes (``B = R^T Jw``, the inertia constant there);
* ``M`` is accumulated in its upper triangle and mirrored;
* the joint torques' generalized forces are written directly: ``F[0:3] += B(q)^T tau[0:3]``
  (:func:`frisbee_gym.arm.model.shoulder_map`), ``F[3:6] += tau[3:6]`` (unit joint axes).

Checked against the generated Kane code (``tests/test_arm_fast_dynamics.py``); ``newton_euler.py`` is
the readable numpy version of the same equations. All scratch lives in one (7, 3, 6) array per call
(:func:`eval_mf_fast`) or one owned by the caller (:func:`eval_mf_fast_into`).
"""

from __future__ import annotations

import math

import numpy as np

from frisbee_gym.arm import params as P
from frisbee_gym.physics.jit import njit_cached

SCRATCH_SHAPE = (7, 3, 6)  # eval_mf_fast_into's scratch: E, Jv chain, Jv com, Jw clavicle, Jw scapula, B, I B

_G = P.G
# App. C rate regressions: theta1' = G1 . (u0, u1), theta2' = G2 . (u0, u1), theta5' = G5 . (u0, u1)
_G1 = (P.CP_HY, P.CP_HZ)
_G2 = (P.CE_HY, P.CE_HZ)
_G5 = (P.SL_HY + P.SL_CY * P.CP_HY - P.SL_CZ * P.CE_HY, P.SL_HZ + P.SL_CY * P.CP_HZ - P.SL_CZ * P.CE_HZ)
# the constant shoulder-complex rotations (cos, sin): clavicle about x, scapula about z and x
_C3, _S3 = math.cos(P.THETA3_0), math.sin(P.THETA3_0)
_C4, _S4 = math.cos(P.THETA4_0), math.sin(P.THETA4_0)
_C6, _S6 = math.cos(P.THETA6_0), math.sin(P.THETA6_0)
# pronation axis (in ulna axes; no y component)
_PSN = math.hypot(P.LULNA, P.LEAXIS)
_PX, _PZ = -P.LULNA / _PSN, P.LEAXIS / _PSN
# inertias (I11, I22, I33, I12, I23, I31) in body axes about the centre of mass
_I_CLAV = (P.ICLAV[0], P.ICLAV[1], P.ICLAV[2], 0.0, 0.0, 0.0)
_I_SCAP = (P.ISCAP[0], P.ISCAP[1], P.ISCAP[2], 0.0, 0.0, P.ISCAP31)
_I_HUM = (P.IHUM[0], P.IHUM[1], P.IHUM[2], 0.0, 0.0, 0.0)
_I_ULNA = (P.IULNA[0], P.IULNA[1], P.IULNA[2], 0.0, 0.0, 0.0)
_I_RAD = (P.IRAD[0], P.IRAD[1], P.IRAD[2], 0.0, 0.0, 0.0)
_R_HAND = P.LHAND * P.HANDCENTER  # hand centre of mass on x_D
#: the clavicle's and scapula's angles from the humerus's (one home: params.shoulder_complex_angles), compiled
_shoulder_complex_angles = njit_cached(nogil=True, inline="always")(P.shoulder_complex_angles)


@njit_cached(nogil=True)
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit_cached(nogil=True)
def _axpy(s, a, b):
    """b + s a."""
    return (b[0] + s * a[0], b[1] + s * a[1], b[2] + s * a[2])


@njit_cached(nogil=True)
def _scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@njit_cached(nogil=True)
def _lin2(s, a, t, b):
    """s a + t b."""
    return (s * a[0] + t * b[0], s * a[1] + t * b[1], s * a[2] + t * b[2])


@njit_cached(nogil=True)
def _mat_vec(R, v):
    """R v for R given as its three columns."""
    a, b, c = R
    return (v[0] * a[0] + v[1] * b[0] + v[2] * c[0], v[0] * a[1] + v[1] * b[1] + v[2] * c[1],
            v[0] * a[2] + v[1] * b[2] + v[2] * c[2])


@njit_cached(nogil=True)
def _tmat_vec(R, v):
    """R^T v for R given as its three columns."""
    a, b, c = R
    return (a[0] * v[0] + a[1] * v[1] + a[2] * v[2], b[0] * v[0] + b[1] * v[1] + b[2] * v[2],
            c[0] * v[0] + c[1] * v[1] + c[2] * v[2])


@njit_cached(nogil=True)
def _rot_z(R, c, s):
    """R Rz (columns), Rz the rotation by (cos, sin) = (c, s) about the frame's z axis."""
    a, b, e = R
    return (_lin2(c, a, s, b), _lin2(-s, a, c, b), e)


@njit_cached(nogil=True)
def _rot_y(R, c, s):
    a, b, e = R
    return (_lin2(c, a, -s, e), b, _lin2(s, a, c, e))


@njit_cached(nogil=True)
def _rot_x(R, c, s):
    a, b, e = R
    return (a, _lin2(c, b, s, e), _lin2(-s, b, c, e))


@njit_cached(nogil=True)
def _point_acc(a, al, w, d):
    """Bias acceleration of a point d from one of its frame's points: a + al x d + w x (w x d)."""
    x = _cross(al, d)
    y = _cross(w, _cross(w, d))
    return (a[0] + x[0] + y[0], a[1] + x[1] + y[1], a[2] + x[2] + y[2])


@njit_cached(nogil=True, inline="always")
def _jv(dst, src, Jw, n, d):
    """dst[:, j] = src[:, j] + Jw[:, j] x d for j < n (dst may be src): partial velocities one lever on."""
    d0, d1, d2 = d
    for j in range(n):
        x = Jw[0, j]
        y = Jw[1, j]
        z = Jw[2, j]
        dst[0, j] = src[0, j] + y * d2 - z * d1
        dst[1, j] = src[1, j] + z * d0 - x * d2
        dst[2, j] = src[2, j] + x * d1 - y * d0


@njit_cached(nogil=True, inline="always")
def _body(M, F, n, m, C, Jw, R, I6, w, al, acom, B, IB):
    """Add one body's terms to the upper triangle of M[:n, :n] and to F[:n].

    ``C`` / ``Jw``: partial velocities of its centre of mass / angular velocity (columns j < n, world);
    ``R`` its axes (columns); ``I6`` its inertia (I11 I22 I33 I12 I23 I31, body axes); ``w``, ``al`` its
    angular velocity and bias angular acceleration, ``acom`` its centre's bias acceleration (world).
    ``B``, ``IB``: (3, 6) scratch.
    """
    I11, I22, I33, I12, I23, I31 = I6
    r0, r1, r2 = R
    for j in range(n):
        x = Jw[0, j]
        y = Jw[1, j]
        z = Jw[2, j]
        b0 = r0[0] * x + r0[1] * y + r0[2] * z
        b1 = r1[0] * x + r1[1] * y + r1[2] * z
        b2 = r2[0] * x + r2[1] * y + r2[2] * z
        B[0, j] = b0
        B[1, j] = b1
        B[2, j] = b2
        IB[0, j] = I11 * b0 + I12 * b1 + I31 * b2
        IB[1, j] = I12 * b0 + I22 * b1 + I23 * b2
        IB[2, j] = I31 * b0 + I23 * b1 + I33 * b2
    wb = _tmat_vec(R, w)
    ab = _tmat_vec(R, al)
    iw = (I11 * wb[0] + I12 * wb[1] + I31 * wb[2], I12 * wb[0] + I22 * wb[1] + I23 * wb[2],
          I31 * wb[0] + I23 * wb[1] + I33 * wb[2])
    g = _cross(wb, iw)
    h0 = I11 * ab[0] + I12 * ab[1] + I31 * ab[2] + g[0]
    h1 = I12 * ab[0] + I22 * ab[1] + I23 * ab[2] + g[1]
    h2 = I31 * ab[0] + I23 * ab[1] + I33 * ab[2] + g[2]
    f0 = m * acom[0]
    f1 = m * acom[1]
    f2 = m * (acom[2] + _G)
    for j in range(n):
        cx = C[0, j]
        cy = C[1, j]
        cz = C[2, j]
        F[j] -= cx * f0 + cy * f1 + cz * f2 + B[0, j] * h0 + B[1, j] * h1 + B[2, j] * h2
        mx = m * cx
        my = m * cy
        mz = m * cz
        ix = IB[0, j]
        iy = IB[1, j]
        iz = IB[2, j]
        for i in range(j + 1):
            M[i, j] += (mx * C[0, i] + my * C[1, i] + mz * C[2, i]
                        + ix * B[0, i] + iy * B[1, i] + iz * B[2, i])


@njit_cached(nogil=True, inline="always")
def _turn(rate, ax, w, al):
    """A rotation at ``rate`` about the axis ``ax`` fixed in the frame turning at ``w``: the child's angular
    velocity ``w + rate ax`` and bias angular acceleration ``al + rate (w x ax)``."""
    return _axpy(rate, ax, w), _axpy(rate, _cross(w, ax), al)


@njit_cached(nogil=True, inline="always")
def _segment(M, F, n, m, I6, R, w, al, a_in, d_com, d_next, C, Pj, Jw, B, IB):
    """One body of the chain: its terms added to ``M``, ``F`` (:func:`_body`; its centre of mass at ``d_com``
    from its proximal point, whose partial velocities are ``Pj`` and bias acceleration ``a_in``), then the
    proximal point carried to the next one at ``d_next`` (``Pj`` in place). Returns that point's bias
    acceleration."""
    _jv(C, Pj, Jw, n, d_com)
    _body(M, F, n, m, C, Jw, R, I6, w, al, _point_acc(a_in, al, w, d_com), B, IB)
    _jv(Pj, Pj, Jw, n, d_next)
    return _point_acc(a_in, al, w, d_next)


@njit_cached(nogil=True)
def _hand_with_disc(dp):
    """Mass, centre of mass (hand axes) and inertia about it (I6) of the hand and the disc together."""
    mh = P.MASS_HAND
    md = dp[0]
    m = mh + md
    c0 = (mh * _R_HAND + md * dp[1]) / m
    c1 = md * dp[2] / m
    c2 = md * dp[3] / m
    # parallel-axis terms sum_i m_i (|s|^2 E - s s^T), s = r_i - c
    hx = _R_HAND - c0
    hy = -c1
    hz = -c2
    dx = dp[1] - c0
    dy = dp[2] - c1
    dz = dp[3] - c2
    I11 = P.IHAND[0] + dp[4] + mh * (hy * hy + hz * hz) + md * (dy * dy + dz * dz)
    I22 = P.IHAND[1] + dp[5] + mh * (hx * hx + hz * hz) + md * (dx * dx + dz * dz)
    I33 = P.IHAND[2] + dp[6] + mh * (hx * hx + hy * hy) + md * (dx * dx + dy * dy)
    I12 = dp[7] - mh * hx * hy - md * dx * dy
    I23 = dp[8] - mh * hy * hz - md * dy * dz
    I31 = dp[9] - mh * hz * hx - md * dz * dx
    return m, (c0, c1, c2), (I11, I22, I33, I12, I23, I31)


@njit_cached(nogil=True)
def eval_mf_fast_into(q, u, tor, tau, dp, M, F, S):
    """:func:`eval_mf_fast` on caller-owned scratch ``S`` of shape ``SCRATCH_SHAPE`` (7, 3, 6)."""
    E = S[0]  # joint axes of the humerus chain (world): the angular Jacobian of its bodies
    Pj = S[1]  # partial velocities of the current joint point
    C = S[2]  # partial velocities of the current centre of mass
    Jc = S[3]  # clavicle angular Jacobian (columns 0, 1)
    Js = S[4]  # scapula angular Jacobian (columns 0, 1)
    B = S[5]
    IB = S[6]
    for i in range(6):
        F[i] = 0.0
        for j in range(i, 6):
            M[i, j] = 0.0
    u0 = u[0]
    u1 = u[1]

    # torso: 3-2-1 angles; its angular velocity and acceleration are given in its own axes
    ca = math.cos(tor[0])
    sa = math.sin(tor[0])
    Rt = ((ca, sa, 0.0), (-sa, ca, 0.0), (0.0, 0.0, 1.0))
    Rt = _rot_y(Rt, math.cos(tor[1]), math.sin(tor[1]))
    Rt = _rot_x(Rt, math.cos(tor[2]), math.sin(tor[2]))
    wt = _mat_vec(Rt, (tor[3], tor[4], tor[5]))
    alt = _mat_vec(Rt, (tor[6], tor[7], tor[8]))

    # shoulder complex (App. C regressions) and its rates
    th1, th2, _, _, th5, _ = _shoulder_complex_angles(q[0], q[1])
    r1 = _G1[0] * u0 + _G1[1] * u1
    r2 = _G2[0] * u0 + _G2[1] * u1
    r5 = _G5[0] * u0 + _G5[1] * u1
    # clavicle: z (theta1), y (theta2), x (theta3, constant)
    e1 = Rt[2]
    Rc = _rot_z(Rt, math.cos(th1), math.sin(th1))
    e2 = Rc[1]
    Rc = _rot_y(Rc, math.cos(th2), math.sin(th2))
    Rc = _rot_x(Rc, _C3, _S3)
    wc, alc = _turn(r1, e1, wt, alt)
    wc, alc = _turn(r2, e2, wc, alc)
    for j in range(2):
        for k in range(3):
            Jc[k, j] = _G1[j] * e1[k] + _G2[j] * e2[k]
    # scapula: z (theta4, constant), y (theta5), x (theta6, constant)
    Rs = _rot_z(Rt, _C4, _S4)
    e5 = Rs[1]
    Rs = _rot_y(Rs, math.cos(th5), math.sin(th5))
    Rs = _rot_x(Rs, _C6, _S6)
    ws, als = _turn(r5, e5, wt, alt)
    for j in range(2):
        for k in range(3):
            Js[k, j] = _G5[j] * e5[k]

    # humerus chain: z, y, x (theta7-9) from the torso, z (elbow), pronation axis, z (wrist)
    cb = math.cos(q[1])
    sb = math.sin(q[1])
    cc = math.cos(q[2])
    sc = math.sin(q[2])
    ax0 = Rt[2]
    Rh = _rot_z(Rt, math.cos(q[0]), math.sin(q[0]))
    ax1 = Rh[1]
    Rh = _rot_y(Rh, cb, sb)
    ax2 = Rh[0]
    Rh = _rot_x(Rh, cc, sc)
    wh, alh = _turn(u0, ax0, wt, alt)
    wh, alh = _turn(u1, ax1, wh, alh)
    wh, alh = _turn(u[2], ax2, wh, alh)
    ax3 = Rh[2]
    Ru = _rot_z(Rh, math.cos(q[3]), math.sin(q[3]))
    wu, alu = _turn(u[3], ax3, wh, alh)
    ax4 = _lin2(_PX, Ru[0], _PZ, Ru[2])
    c = math.cos(q[4])
    s = math.sin(q[4])
    k = 1.0 - c
    # R_u Rot(ps, q4), Rot = c I + s [ps]x + (1 - c) ps ps^T with ps = (PX, 0, PZ)
    Rr = (_mat_vec(Ru, (c + k * _PX * _PX, s * _PZ, k * _PX * _PZ)),
          _mat_vec(Ru, (-s * _PZ, c, s * _PX)),
          _mat_vec(Ru, (k * _PX * _PZ, -s * _PX, c + k * _PZ * _PZ)))
    wr, alr = _turn(u[4], ax4, wu, alu)
    ax5 = Rr[2]
    Rd = _rot_z(Rr, math.cos(q[5]), math.sin(q[5]))
    wd, ald = _turn(u[5], ax5, wr, alr)
    for kk in range(3):
        E[kk, 0] = ax0[kk]
        E[kk, 1] = ax1[kk]
        E[kk, 2] = ax2[kk]
        E[kk, 3] = ax3[kk]
        E[kk, 4] = ax4[kk]
        E[kk, 5] = ax5[kk]

    # points and bodies, outwards from the IJ (whose partial velocities are zero, as the sternum's)
    a_st = _point_acc((tor[15], tor[16], tor[17]), alt, wt, _mat_vec(Rt, P.IJST))
    # clavicle, scapula, humerus, ulna, radius: each body's terms, then its proximal point carried on
    for kk in range(3):
        for j in range(6):
            Pj[kk, j] = 0.0
    a_ac = _segment(M, F, 2, P.MASS_CLAV, _I_CLAV, Rc, wc, alc, a_st, _scale(P.LCLAV * P.CLAVCENTER, Rc[0]),
                    _scale(P.LCLAV, Rc[0]), C, Pj, Jc, B, IB)
    a_hh = _segment(M, F, 2, P.MASS_SCAP, _I_SCAP, Rs, ws, als, a_ac, _mat_vec(Rs, P.SCAP_COM),
                    _mat_vec(Rs, P.ACHH), C, Pj, Js, B, IB)
    a_el = _segment(M, F, 3, P.MASS_HUMER, _I_HUM, Rh, wh, alh, a_hh, _scale(P.LHUM * P.HUMCENTER, Rh[0]),
                    _scale(P.LHUM, Rh[0]), C, Pj, E, B, IB)
    a_pr = _segment(M, F, 4, P.MASS_ULNA, _I_ULNA, Ru, wu, alu, a_el, _scale(P.LULNA * P.ULNACENTER, Ru[0]),
                    _scale(P.LEAXIS, Ru[2]), C, Pj, E, B, IB)
    a_wr = _segment(M, F, 5, P.MASS_RADIUS, _I_RAD, Rr, wr, alr, a_pr, _scale(P.LRAD * P.RADCENTER, Rr[0]),
                    _scale(P.LRAD, Rr[0]), C, Pj, E, B, IB)
    # hand with the disc
    mhd, chd, ihd = _hand_with_disc(dp)
    d = _mat_vec(Rd, chd)
    _jv(C, Pj, E, 6, d)
    _body(M, F, 6, mhd, C, E, Rd, ihd, wd, ald, _point_acc(a_wr, ald, wd, d), B, IB)

    # joint torques: shoulder torque on (z_H, y_H, x_H) through B(q)^T; unit axes for the others
    F[0] += tau[0] * cb * cc + tau[1] * cb * sc - tau[2] * sb
    F[1] += -tau[0] * sc + tau[1] * cc
    F[2] += tau[2]
    F[3] += tau[3]
    F[4] += tau[4]
    F[5] += tau[5]
    for i in range(6):
        for j in range(i + 1, 6):
            M[j, i] = M[i, j]
    return None


@njit_cached(nogil=True)
def eval_mf_fast(q, u, tor, tau, dp, M, F):
    """``M`` (6, 6) and ``F`` (6,) of ``M u' = F``, written in place: a drop-in for the generated ``eval_mf``.

    ``q``, ``u`` (6,): joint angles and rates; ``tor`` (18,): torso inputs; ``tau`` (6,): joint torques;
    ``dp`` (10,): disc parameters (:func:`frisbee_gym.arm.params.disc_params`). Allocates its (7, 3, 6)
    scratch; :func:`eval_mf_fast_into` takes it from the caller.
    """
    eval_mf_fast_into(q, u, tor, tau, dp, M, F, np.empty(SCRATCH_SHAPE))
    return None


def scratch() -> np.ndarray:
    """A scratch array for :func:`eval_mf_fast_into`."""
    return np.empty(SCRATCH_SHAPE)


__all__ = ["SCRATCH_SHAPE", "eval_mf_fast", "eval_mf_fast_into", "scratch"]
