"""A second, independent formulation of the arm's dynamics, in plain numpy (no sympy).

Each body's Newton-Euler equations ``m a = f``, ``I alpha + w x I w = n`` are projected on the joint
rates by the body Jacobians (the "TMT" form of the principle of virtual power):

    M = sum_i  m_i Jv_i^T Jv_i + Jw_i^T I_i Jw_i
    F = sum_i -Jv_i^T m_i (a_i^0 - g) - Jw_i^T (I_i alpha_i^0 + w_i x I_i w_i) + Q_tau

The velocities, Jacobians and the velocity-product ("bias") accelerations ``a^0, alpha^0`` are
propagated body by body from the torso outwards with rotation matrices, which shares no code with the
sympy derivation: the two agreeing is the cross-check of Sec. "Verification" in ``docs/arm.md``.
Slow (tens of microseconds); for tests and for reading, never for the environment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frisbee_gym.arm import params as P

_EX, _EY, _EZ = np.eye(3)


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix (Rodrigues) of ``angle`` about the unit ``axis``: child axes in parent axes."""
    a = axis / np.linalg.norm(axis)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass
class _Frame:
    R: np.ndarray  # body axes in world (columns)
    w: np.ndarray  # world angular velocity
    Jw: np.ndarray  # d w / d u  (3, 6)
    ab: np.ndarray  # angular acceleration with u' = 0


@dataclass
class _Point:
    p: np.ndarray
    v: np.ndarray
    Jv: np.ndarray
    ab: np.ndarray


def _rotate(parent: _Frame, axes_local, angles, rate_rows, rate_const) -> _Frame:
    """Successive simple rotations of a child frame about axes fixed in the preceding frame.

    ``axes_local[k]`` is the k-th rotation axis in the coordinates of the frame before it; the k-th
    rate is ``rate_rows[k] @ u + rate_const[k]`` (constant coefficients, so no rate-derivative terms).
    """
    R = parent.R.copy()
    w = parent.w.copy()
    Jw = parent.Jw.copy()
    ab = parent.ab.copy()
    for ax, ang, g, c in zip(axes_local, angles, rate_rows, rate_const, strict=True):
        e = R @ ax  # world axis, fixed in the current frame R (whose angular velocity is w)
        rate = c[0]
        ab = ab + c[1] * e + rate * np.cross(w, e)  # c[1]: a specified angular acceleration
        w = w + rate * e
        Jw = Jw + np.outer(e, g)
        R = R @ rotation(ax, ang)
    return _Frame(R, w, Jw, ab)


def _add_rate(c, g, u):
    return (c[0] + float(g @ u), c[1])


def _child(pt: _Point, fr: _Frame, r_local) -> _Point:
    d = fr.R @ np.asarray(r_local, dtype=float)
    return _Point(
        pt.p + d,
        pt.v + np.cross(fr.w, d),
        pt.Jv - _skew(d) @ fr.Jw,
        pt.ab + np.cross(fr.ab, d) + np.cross(fr.w, np.cross(fr.w, d)),
    )


def _bodies(q, u, tor, dp=None):
    """World kinematics of the seven moving bodies; returns (frames, com points, masses, inertias).

    ``dp``: the disc parameters (10,) of :func:`frisbee_gym.arm.params.disc_params` (default grip).
    """
    dp = P.disc_params() if dp is None else np.asarray(dp, dtype=float)
    q = np.asarray(q, dtype=float)
    u = np.asarray(u, dtype=float)
    tor = np.asarray(tor, dtype=float)
    z6 = np.zeros(6)
    Z = np.zeros((3, 6))
    # torso: 3-2-1 angles tor[0:3]; angular velocity and acceleration given on its own axes
    R_t = rotation(_EZ, tor[0]) @ rotation(_EY, tor[1]) @ rotation(_EX, tor[2])
    thor = _Frame(R_t, R_t @ tor[3:6], Z.copy(), R_t @ tor[6:9])
    # shoulder complex (App. C regressions; see params.shoulder_complex_angles)
    th = P.shoulder_complex_angles(q[0], q[1])
    g1 = np.array([P.CP_HY, P.CP_HZ, 0, 0, 0, 0])
    g2 = np.array([P.CE_HY, P.CE_HZ, 0, 0, 0, 0])
    g5 = np.array([P.SL_HY, P.SL_HZ, 0, 0, 0, 0]) + P.SL_CY * g1 - P.SL_CZ * g2
    zero = (0.0, 0.0)
    clav = _rotate(thor, (_EZ, _EY, _EX), th[0:3], (g1, g2, z6),
                   [_add_rate(zero, g1, u), _add_rate(zero, g2, u), zero])
    scap = _rotate(thor, (_EZ, _EY, _EX), th[3:6], (z6, g5, z6), [zero, _add_rate(zero, g5, u), zero])
    e = np.eye(6)
    humer = _rotate(thor, (_EZ, _EY, _EX), q[0:3], (e[0], e[1], e[2]),
                    [(u[0], 0.0), (u[1], 0.0), (u[2], 0.0)])
    ulna = _rotate(humer, (_EZ,), q[3:4], (e[3],), [(u[3], 0.0)])
    ps = np.array([-P.LULNA, 0.0, P.LEAXIS])
    ps = ps / np.linalg.norm(ps)
    radius = _rotate(ulna, (ps,), q[4:5], (e[4],), [(u[4], 0.0)])
    hand = _rotate(radius, (_EZ,), q[5:6], (e[5],), [(u[5], 0.0)])

    ij = _Point(tor[9:12].copy(), tor[12:15].copy(), Z.copy(), tor[15:18].copy())
    sternum = _child(ij, thor, P.IJST)
    acclav = _child(sternum, clav, (P.LCLAV, 0, 0))
    clavo = _child(sternum, clav, (P.LCLAV * P.CLAVCENTER, 0, 0))
    scapo = _child(acclav, scap, P.SCAP_COM)
    hh = _child(acclav, scap, P.ACHH)
    humo = _child(hh, humer, (P.LHUM * P.HUMCENTER, 0, 0))
    elbow = _child(hh, humer, (P.LHUM, 0, 0))
    ulnao = _child(elbow, ulna, (P.LULNA * P.ULNACENTER, 0, 0))
    proxrad = _child(elbow, ulna, (0, 0, P.LEAXIS))
    rado = _child(proxrad, radius, (P.LRAD * P.RADCENTER, 0, 0))
    wrist = _child(proxrad, radius, (P.LRAD, 0, 0))
    hando = _child(wrist, hand, (P.LHAND * P.HANDCENTER, 0, 0))
    disco = _child(wrist, hand, dp[1:4])

    iscap = np.diag(P.ISCAP)
    iscap[0, 2] = iscap[2, 0] = P.ISCAP31
    items = [
        (clav, clavo, P.MASS_CLAV, np.diag(P.ICLAV)),
        (scap, scapo, P.MASS_SCAP, iscap),
        (humer, humo, P.MASS_HUMER, np.diag(P.IHUM)),
        (ulna, ulnao, P.MASS_ULNA, np.diag(P.IULNA)),
        (radius, rado, P.MASS_RADIUS, np.diag(P.IRAD)),
        (hand, hando, P.MASS_HAND, np.diag(P.IHAND)),
        (hand, disco, dp[0], _inertia(dp[4:10])),
    ]
    frames = dict(thor=thor, humer=humer, ulna=ulna, radius=radius, hand=hand, ps=ps, disc=disco)
    return items, frames


def _inertia(i6) -> np.ndarray:
    i11, i22, i33, i12, i23, i31 = (float(v) for v in i6)
    return np.array([[i11, i12, i31], [i12, i22, i23], [i31, i23, i33]])


def mass_forcing(q, u, tor, tau, dp=None) -> tuple[np.ndarray, np.ndarray]:
    """``M, F`` with ``M u' = F`` for joint rates u (same meaning as the generated ``eval_mf``)."""
    items, fr = _bodies(q, u, tor, dp)
    gvec = np.array([0.0, 0.0, -P.G])
    M = np.zeros((6, 6))
    F = np.zeros(6)
    for frame, com, m, I_b in items:
        Iw = frame.R @ I_b @ frame.R.T
        M += m * com.Jv.T @ com.Jv + frame.Jw.T @ Iw @ frame.Jw
        F -= com.Jv.T @ (m * (com.ab - gvec))
        F -= frame.Jw.T @ (Iw @ frame.ab + np.cross(frame.w, Iw @ frame.w))
    tau = np.asarray(tau, dtype=float)
    H, U, R, D, T = fr["humer"], fr["ulna"], fr["radius"], fr["hand"], fr["thor"]
    pairs = [
        (H, T, tau[0] * H.R[:, 2] + tau[1] * H.R[:, 1] + tau[2] * H.R[:, 0]),
        (U, H, tau[3] * U.R[:, 2]),
        (R, U, tau[4] * (U.R @ fr["ps"])),
        (D, R, tau[5] * R.R[:, 2]),
    ]
    for child, parent, torque in pairs:
        F += child.Jw.T @ torque - parent.Jw.T @ torque
    return M, F


def energy(q, u, tor, dp=None) -> tuple[float, float]:
    """(kinetic, potential) energy of the seven moving bodies, J (potential zero at z = 0)."""
    items, _ = _bodies(q, u, tor, dp)
    ke = 0.0
    pe = 0.0
    for frame, com, m, I_b in items:
        Iw = frame.R @ I_b @ frame.R.T
        ke += 0.5 * m * com.v @ com.v + 0.5 * frame.w @ Iw @ frame.w
        pe += m * P.G * com.p[2]
    return float(ke), float(pe)
