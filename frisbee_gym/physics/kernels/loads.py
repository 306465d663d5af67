"""Forces, moments and coefficients along given states or angles (no integration): what
``aero_loads``, ``FlightResult.alpha`` and ``aero_coefficients`` read."""

from __future__ import annotations

import numpy as np

from ..jit import njit_cached
from .aerodynamics import coefficients
from .rhs import _aero_public, _body_z, _unit_quaternion


@njit_cached()
def loads_quat(states, P, km, out):
    """Forces and moments along public-frame states (n, 13).

    ``out[:, :8]`` = alpha, S, lift, drag, roll, pitch, spin moments, q; ``out[:, 8:11]`` aero force
    (world), ``out[:, 11:14]`` aero moment (world).
    """
    kind, t1x, t1c, n1, t2x, t2y, t2c = km  # the arrays travel unpacked inside (no per-call refcounting)
    diag = np.empty(8)
    for i in range(states.shape[0]):
        p = P[i if P.shape[0] > 1 else 0]
        y = states[i]
        qw, qx, qy, qz = _unit_quaternion(y)
        r02, r12, r22 = _body_z(qw, qx, qy, qz)
        F = _aero_public(y, -r02, -r12, -r22, y[10], y[11], y[12], p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag)
        for k in range(8):
            out[i, k] = diag[k]
        for k in range(6):
            out[i, 8 + k] = F[k]


@njit_cached()
def coefficient_curves(alpha, S, wspin, p, km, out):
    """:func:`coefficients` along body angles of attack ``alpha`` (n,) in [-pi/2, pi/2]:
    ``out[:, :5]`` = CL, CD, CM, Croll, blend weight."""
    kind, t1x, t1c, n1, t2x, t2y, t2c = km  # the arrays travel unpacked inside (no per-call refcounting)
    for i in range(alpha.shape[0]):
        r = coefficients(alpha[i], S, wspin, p, kind, t1x, t1c, n1, t2x, t2y, t2c)
        for k in range(5):
            out[i, k] = r[k]
