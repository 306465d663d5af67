"""Compiled (numba) equations of motion and the batched adaptive integrator.

Nothing here allocates per right-hand-side call; vectors are kept as scalar triples.

Two formulations of the same physics share :func:`aero` (the thesis's force and moment model, written
once, covariant, so it is evaluated in whichever frame the state is kept in):

* ``FORM_QUAT`` (default): public frame (x downrange, y left, z up); state
  ``[x y z vx vy vz qw qx qy qz wx wy wz]``, unit quaternion body->world (body z = disc normal, up) and
  world angular velocity. Singularity-free: no angle is divided by a cosine.
* ``FORM_EULER``: the thesis's 12-state Euler-angle form, literally App. B ``discfltEOM.m``, in the
  thesis frame (x forward, y right, z down), state ``[x y z vx vy vz phi theta phid thetad gammad gamma]``.
  It divides by cos(theta) and is singular at theta = +-90 deg; it exists as the independent check.

Two integrators:

* ``METHOD_DP5``: adaptive Dormand-Prince 5(4) on either formulation (the default; accurate at tight
  tolerances).
* ``METHOD_ARK3``: an additive (IMEX) Runge-Kutta method, Kennedy & Carpenter's ARK3(2)4L[2]SA, on the
  *gyroscopic split* of the quaternion form (:func:`rhs_split`). A spinning disc has a fast, lightly
  damped nutation mode (Ia/Id x spin, ~95 rad/s for the common throw) that caps any explicit method's
  step at ~0.04 s whatever the tolerance. The split integrates the one term that carries it, the
  rotation of the in-plane angular velocity about the disc normal, implicitly (a closed-form 3x3
  solve), and everything else explicitly, so the step is set by accuracy alone. It is the fast choice at
  the loose tolerances that RL and batch work use (landing point within 1 cm at ``rtol=1e-2``,
  docs/benchmarks.md).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .coefficients import (
    ALPHA_HI,
    ALPHA_LO,
    CD90,
    COEFFICIENT_NAMES,
    CRR_SATURATION,
    EXTRA_START,
    EXTRA_V_REF,
    KIND_LINEAR,
    PARAM_INDEX,
    POST_STALL_BLEND_HI,
    POST_STALL_BLEND_LO,
    XCP_PLATE,
)
from .frames import normalize_quaternion, release_state_into


class KernelModel(NamedTuple):
    """The coefficient model as the kernels read it: the kind code (``coefficients.KIND_*``, plus
    :data:`KIND_EXTRA` when extra-force terms are set) and the P&C tables
    (:class:`~frisbee_gym.physics.coefficients.SplineTables`; placeholders for linear models). The entry
    points take it whole and unpack it once per flight: the right-hand side gets the arrays one by one,
    as a tuple field read per evaluation costs a reference count each time (measured +30-40 % per
    evaluation)."""

    kind: int
    t1x: np.ndarray
    t1c: np.ndarray
    n1: np.ndarray
    t2x: np.ndarray
    t2y: np.ndarray
    t2c: np.ndarray


class Integration(NamedTuple):
    """How the kernels integrate: formulation (:data:`FORM_QUAT`/``FORM_EULER``), method
    (:data:`METHOD_DP5`/``METHOD_ARK3``), stop time (s), stop at the ground, tolerances, largest step (s)
    and the step cap."""

    form: int
    method: int
    t_end: float
    ground: bool
    rtol: float
    atol: float
    h_max: float
    max_steps: int


FORM_QUAT = 0
FORM_EULER = 1
#: Added to the model's kind code when any extra-force coefficient is non-zero (flight.py sets it);
#: without it aero() skips the 24 extra terms, which every preset leaves at zero.
KIND_EXTRA = 8
METHOD_DP5 = 0
METHOD_ARK3 = 1
#: internal state of the gyroscopic split (METHOD_ARK3), see :func:`rhs_split`
N_SPLIT = 15

# Parameter columns, by name from coefficients.PARAM_INDEX (compile-time constants to numba)
_CLO, _CLA, _CDO, _CDA, _CMO, _CMA, _CRR, _CMQ, _CRP, _CNR = (PARAM_INDEX[k] for k in COEFFICIENT_NAMES)
_M, _IA, _ID, _AREA, _DIAM, _RHO, _G, _WX, _WY, _WZ, _WZ0, _WZREF = (PARAM_INDEX[k] for k in (
    "mass", "Ia", "Id", "area", "diameter", "rho", "g", "wind_x", "wind_y", "wind_z", "wind_z0", "wind_zref"))
_X0 = EXTRA_START

_TINY = 1e-12

# Dormand-Prince 5(4) tableau
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
_B1, _B3, _B4, _B5, _B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
_E1 = 71.0 / 57600.0
_E3 = -71.0 / 16695.0
_E4 = 71.0 / 1920.0
_E5 = -17253.0 / 339200.0
_E6 = 22.0 / 525.0
_E7 = -1.0 / 40.0
# rows: stages 2..7 (stage 7 row = the 5th-order weights b, so that ynew is its argument)
_DP_A = np.array([
    [0, 0, 0, 0, 0, 0, 0],
    [_A21, 0, 0, 0, 0, 0, 0],
    [_A31, _A32, 0, 0, 0, 0, 0],
    [_A41, _A42, _A43, 0, 0, 0, 0],
    [_A51, _A52, _A53, _A54, 0, 0, 0],
    [_A61, _A62, _A63, _A64, _A65, 0, 0],
    [_B1, 0.0, _B3, _B4, _B5, _B6, 0],
])

# ARK3(2)4L[2]SA (Kennedy & Carpenter 2003, Appl. Numer. Math. 44, Table 5/6; the digits as SUNDIALS
# ARKODE ships them). Explicit table _ARK_AE, ESDIRK table _ARK_AI (diagonal _ARK_G), shared weights
# _ARK_B (3rd order) and embedded _ARK_D (2nd order). tests/test_flight_numerics.py checks the order
# conditions, coupling conditions included.
_ARK_G = 0.4358665215084589994160194511935568425293
_ARK_AE = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [0.8717330430169179988320389023871136850586, 0.0, 0.0, 0.0],
    [0.52758901197630041156180797140291790433, 0.07241098802369958843819202859708209566999, 0.0, 0.0],
    [0.3990960076760701320627260736092142797856, -0.437557654613519443722846363831022571942,
     1.038461646937449311660120290221808292156, 0.0],
])
_ARK_AI = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [_ARK_G, _ARK_G, 0.0, 0.0],
    [0.2576482460664272457999960162840797092643, -0.09351476757488624521601546747763655179361, _ARK_G, 0.0],
    [0.1876410243467238251612921441668043913795, -0.5952974735769549480478230275858851737782,
     0.9717899277217721234705114322255239398694, _ARK_G],
])
_ARK_B = np.array([0.1876410243467238251612921441668043913795, -0.5952974735769549480478230275858851737782,
                   0.9717899277217721234705114322255239398694, _ARK_G])
_ARK_D = np.array([0.2147402862233891404862383406484193714659, -0.4851622638849390928209050808398155895845,
                   0.86872500252038755116621237682951240796, 0.4016969751411624011684543633618838101586])
_ARK_C = np.array([0.0, 0.8717330430169179988320389023871136850586, 0.6, 1.0])


@njit(cache=True, inline="always")
def _bisect(xs, n, x):
    """The interval i (0..n-2) of the ascending grid xs[:n] with xs[i] <= x < xs[i + 1], clamped."""
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if x >= xs[mid]:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, inline="always")
def _piece(k, i, dx, t1c):
    """Table k's cubic on interval i at offset dx: value and slope."""
    a, b, c, d = t1c[k, i, 0], t1c[k, i, 1], t1c[k, i, 2], t1c[k, i, 3]
    return ((a * dx + b) * dx + c) * dx + d, (3.0 * a * dx + 2.0 * b) * dx + c


@njit(cache=True, inline="always")
def _spline3(x, t1x, t1c, n1):
    """CL, CD, CM and their slopes d/dalpha: the not-a-knot cubic splines of the 1-D tables at x
    (inside the tables' range, -10..30 deg; :class:`~frisbee_gym.physics.coefficients.SplineTables`),
    on their shared breakpoint grid, so that the interval is found once for all three."""
    i = _bisect(t1x[0], n1[0], x)
    dx = x - t1x[0, i]
    cl, dcl = _piece(0, i, dx, t1c)
    cd, dcd = _piece(1, i, dx, t1c)
    cm, dcm = _piece(2, i, dx, t1c)
    return cl, cd, cm, dcl, dcd, dcm


@njit(cache=True, inline="always")
def _spline2(x, y, t2x, t2y, t2c):
    """Tensor-product not-a-knot spline of the CRr table at (x, y), y clamped to the grid. Beyond the
    alpha grid (-5..30 deg) it is continued C1 by ``C_e + C_e' CRR_SATURATION tanh((x - x_e) /
    CRR_SATURATION)``: its tangent at the end, saturating within a few degrees (the not-a-knot spline's
    end slopes are steep, and nothing was measured there)."""
    nx = t2x.shape[0]
    ny = t2y.shape[0]
    xc = min(max(x, t2x[0]), t2x[nx - 1])
    y = min(max(y, t2y[0]), t2y[ny - 1])
    i = _bisect(t2x, nx, xc)
    j = _bisect(t2y, ny, y)
    dx = xc - t2x[i]
    dy = y - t2y[j]
    s = 0.0
    ds = 0.0
    for p in range(4):
        row = ((t2c[i, j, p, 0] * dy + t2c[i, j, p, 1]) * dy + t2c[i, j, p, 2]) * dy + t2c[i, j, p, 3]
        ds = ds * dx + s
        s = s * dx + row
    if xc != x:
        s += ds * CRR_SATURATION * math.tanh((x - xc) / CRR_SATURATION)
    return s


@njit(cache=True, inline="always")
def _smoothstep(s):
    """0 at s <= 0, 1 at s >= 1, C1 (3 s^2 - 2 s^3) in between."""
    if s >= 1.0:
        return 1.0
    return s * s * (3.0 - 2.0 * s)


@njit(cache=True, inline="always")
def coefficients(alpha, S, wspin, p, kind, t1x, t1c, n1, t2x, t2y, t2c):
    """The aerodynamic coefficients at angle of attack ``alpha`` in [-pi/2, pi/2] (rad; > 0 = air from
    below) and spin parameter ``S`` (AdvR), for every attitude (docs/physics.md, "Outside the measured
    range").

    Returns ``(CL, CD, CM, Croll, w)``. Inside the measured range ALPHA_LO..ALPHA_HI (-10..30 deg) they
    are the thesis's: the P&C tables (``kind`` table) or eqs. 3.1, 3.2, 3.4 and the code form of the
    roll moment (linear). Outside, each is continued by its tangent at the range end and blended, with
    weight ``w = smoothstep`` over POST_STALL_BLEND_LO / _HI, into the post-stall normal-force model
    :func:`_plate` anchored at that end; the roll moment fades to 0 with the same weight. C1 in alpha
    everywhere; at +-90 deg CL = CM = Croll = 0, CD = CD90 and dCD/dalpha = 0.
    """
    inside = ALPHA_LO <= alpha <= ALPHA_HI
    a_b = alpha if inside else (ALPHA_HI if alpha > ALPHA_HI else ALPHA_LO)  # the range end nearest
    if (kind & 7) != KIND_LINEAR:
        CL, CD, CM, dCL, dCD, dCM = _spline3(a_b, t1x, t1c, n1)  # slopes unused (and dropped) inside
        # CRr(alpha, AdvR), interp2 spline. Mirror symmetry makes the roll moment odd in spin; below
        # the first measured spin row (AdvR = 0.17) it is faded linearly to zero at zero spin, so it
        # stays continuous (the table's AdvR = 0 row, |CRr| <= 0.002, contradicts that symmetry).
        Sa = abs(S)
        Croll = _spline2(alpha, Sa, t2x, t2y, t2c)
        if Sa < t2y[1]:
            Croll *= Sa / t2y[1]
        if S < 0.0:
            Croll = -Croll
    else:
        CL = p[_CLO] + p[_CLA] * a_b  # eq. 3.1
        alpha0 = -p[_CLO] / p[_CLA]  # zero-lift angle
        CD = p[_CDO] + p[_CDA] * (a_b - alpha0) * (a_b - alpha0)  # eq. 3.2 (code form)
        CM = p[_CMO] + p[_CMA] * a_b  # eq. 3.4 without the damping term
        Croll = math.sqrt(p[_DIAM] / p[_G]) * p[_CRR] * wspin  # roll coefficient, code form (App. B)
        dCL = p[_CLA]
        dCD = 2.0 * p[_CDA] * (a_b - alpha0)
        dCM = p[_CMA]
    if inside:
        return CL, CD, CM, Croll, 0.0
    if alpha > ALPHA_HI:
        w = _smoothstep((alpha - ALPHA_HI) / POST_STALL_BLEND_HI)
    else:
        w = _smoothstep((ALPHA_LO - alpha) / POST_STALL_BLEND_LO)
    da = alpha - a_b
    CLp, CDp, CMp = _plate(alpha, a_b, CL, CD)
    CL = (1.0 - w) * (CL + dCL * da) + w * CLp
    CD = (1.0 - w) * (CD + dCD * da) + w * CDp
    CM = (1.0 - w) * (CM + dCM * da) + w * CMp
    return CL, CD, CM, (1.0 - w) * Croll, w


@njit(cache=True, inline="always")
def _plate(alpha, a_e, CL_e, CD_e):
    """The post-stall model at ``alpha``, anchored to the coefficients ``CL_e``, ``CD_e`` at the range end
    ``a_e`` (Viterna & Corrigan 1982; drag term in cos^2 so that dCD/dalpha = 0 face-on)::

        CL = CD90 sin a cos a + A2 cos^2 a / sin a,   A2 = (CL_e - CD90 sin a_e cos a_e) sin a_e / cos^2 a_e
        CD = CD90 sin^2 a + B2 cos^2 a,               B2 = max(0, CD_e - CD90 sin^2 a_e) / cos^2 a_e
        CM = XCP_PLATE cos a (CL cos a + CD sin a)    (normal force at a centre of pressure moving to 0)
    """
    se = math.sin(a_e)
    ce2 = 1.0 - se * se
    sa = math.sin(alpha)
    ca = math.cos(alpha)
    a2 = (CL_e - CD90 * se * math.cos(a_e)) * se / ce2
    b2 = max(CD_e - CD90 * se * se, 0.0) / ce2
    CL = CD90 * sa * ca + a2 * ca * ca / sa
    CD = CD90 * sa * sa + b2 * ca * ca
    return CL, CD, XCP_PLATE * ca * (CL * ca + CD * sa)


@njit(cache=True, inline="always")
def wind_scale(h, p):
    """The horizontal wind at height ``h`` (m above the ground) over its value at ``wind_zref``.

    ``wind_z0 = 0``: a uniform wind (1 everywhere). ``wind_z0 > 0``: the neutral log law of the surface
    layer, ``u(h) = u*/kappa ln(1 + h/z0)``, with roughness length z0 (Monin & Obukhov; Stull 1988, eq.
    9.7.5c), written with ``1 + h/z0`` so that it is 0 at the ground and smooth above it; below the
    ground h is clamped to 0. The vertical component of the wind is uniform in both cases.
    """
    z0 = p[_WZ0]
    if z0 <= 0.0:
        return 1.0
    return math.log1p(max(h, 0.0) / z0) / math.log1p(p[_WZREF] / z0)


@njit(cache=True, inline="always")
def aero(vx, vy, vz, c3x, c3y, c3z, wx, wy, wz, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag):
    """Aerodynamic force and moment on the disc (Hummel 2003, App. B ``discfltEOM.m``).

    Inputs are in one right-handed frame (any: the expressions are covariant): the velocity relative to
    the air ``v``, the thesis's symmetry axis ``c3`` (the disc normal pointing *down* through the
    underside), and the angular velocity ``w``. Returns ``(Fx, Fy, Fz, Mx, My, Mz)`` in that frame,
    without gravity. If ``diag`` has room it receives
    ``[alpha, S, lift, drag, roll moment, pitch moment, spin moment, q]``.
    """
    vmag = math.sqrt(vx * vx + vy * vy + vz * vz)
    wspin = wx * c3x + wy * c3y + wz * c3z  # omegaspin = w . c3 (> 0 clockwise seen from above)
    Mspin = p[_CNR] * wspin  # spin-down moment, code form CNr*omegaspin (App. B), along c3
    if vmag < 1e-9:
        if diag.shape[0] >= 8:
            diag[0] = 0.0
            diag[1] = 0.0
            for k in range(2, 6):
                diag[k] = 0.0
            diag[6] = Mspin
            diag[7] = 0.0
        return 0.0, 0.0, 0.0, Mspin * c3x, Mspin * c3y, Mspin * c3z
    area = p[_AREA]
    d = p[_DIAM]
    # velocity split into the c3 part and the in-plane part vp (App. B)
    vc3 = vx * c3x + vy * c3y + vz * c3z
    vpx = vx - vc3 * c3x
    vpy = vy - vc3 * c3y
    vpz = vz - vc3 * c3z
    vpmag = math.sqrt(vpx * vpx + vpy * vpy + vpz * vpz)
    alpha = math.atan2(vc3, vpmag)  # = atan(vc3/|vp|), finite when vp = 0
    if vpmag > _TINY * vmag:
        ux = vpx / vpmag
        uy = vpy / vpmag
        uz = vpz / vpmag
    else:  # flow along the axis: any in-plane direction (every term using it is zero at +-90 deg)
        ax, ay, az = (1.0, 0.0, 0.0) if abs(c3x) < 0.9 else (0.0, 1.0, 0.0)
        ux = ay * c3z - az * c3y
        uy = az * c3x - ax * c3z
        uz = ax * c3y - ay * c3x
        un = math.sqrt(ux * ux + uy * uy + uz * uz)
        ux /= un
        uy /= un
        uz /= un
    # ulat = c3 x uvp (thesis: "points right" for a level disc flying forward)
    lx = c3y * uz - c3z * uy
    ly = c3z * ux - c3x * uz
    lz = c3x * uy - c3y * ux
    evx = vx / vmag
    evy = vy / vmag
    evz = vz / vmag
    # ulift = -(uvel x ulat)
    Lx = -(evy * lz - evz * ly)
    Ly = -(evz * lx - evx * lz)
    Lz = -(evx * ly - evy * lx)
    w_roll = wx * ux + wy * uy + wz * uz  # omegavp
    w_lat = wx * lx + wy * ly + wz * lz  # omegalat
    qdyn = 0.5 * p[_RHO] * vmag * vmag
    S = d * wspin / (2.0 * vmag)  # AdvR, spin parameter (App. A)

    CL, CD, CM, Croll, w = coefficients(alpha, S, wspin, p, kind, t1x, t1c, n1, t2x, t2y, t2c)

    # extra force coefficients (effects the thesis lacks; zero in the presets)
    if vmag > 0.0:
        vinv = EXTRA_V_REF / vmag
    else:
        vinv = 0.0
    dC0 = 0.0
    dC1 = 0.0
    dC2 = 0.0
    for ax_i in range(3 if kind & KIND_EXTRA else 0):
        b = _X0 + 8 * ax_i
        s_ = (p[b] + p[b + 1] * alpha + p[b + 2] * alpha * alpha + p[b + 3] * S + p[b + 4] * S * alpha
              + p[b + 5] * S * S + p[b + 6] * vinv + p[b + 7] * vinv * vinv)
        if ax_i == 0:
            dC0 = s_
        elif ax_i == 1:
            dC1 = s_
        else:
            dC2 = s_

    if w > 0.0:  # outside the measured range the identified corrections fade with the tables
        dC0 *= 1.0 - w
        dC1 *= 1.0 - w
        dC2 *= 1.0 - w
    CLt = CL + dC1
    CDt = CD + dC0
    CSt = dC2
    qa = qdyn * area
    lift = CLt * qa
    drag = CDt * qa
    side = CSt * qa
    # e_S = e_L x uvel (left of the path for level flight in the public frame)
    Sx = Ly * evz - Lz * evy
    Sy = Lz * evx - Lx * evz
    Sz = Lx * evy - Ly * evx
    Fx = lift * Lx - drag * evx + side * Sx
    Fy = lift * Ly - drag * evy + side * Sy
    Fz = lift * Lz - drag * evz + side * Sz

    qad = qa * d
    crp = p[_CRP]
    cmq = p[_CMQ]
    if w > 0.0:  # past the measured range the in-plane damping blends to isotropic (face-on flow)
        cbar = 0.5 * (crp + cmq)
        crp += w * (cbar - crp)
        cmq += w * (cbar - cmq)
    Mroll = qad * (Croll + crp * w_roll)
    Mpitch = qad * (CM + cmq * w_lat)
    Mx = Mroll * ux + Mpitch * lx + Mspin * c3x
    My = Mroll * uy + Mpitch * ly + Mspin * c3y
    Mz = Mroll * uz + Mpitch * lz + Mspin * c3z
    if diag.shape[0] >= 8:
        diag[0] = alpha
        diag[1] = S
        diag[2] = lift
        diag[3] = drag
        diag[4] = Mroll
        diag[5] = Mpitch
        diag[6] = Mspin
        diag[7] = qdyn
    return Fx, Fy, Fz, Mx, My, Mz


@njit(cache=True, inline="always")
def rhs_quat(y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out):
    """Singularity-free Newton-Euler equations in the public frame (the default formulation)."""
    qw, qx, qy, qz = y[6], y[7], y[8], y[9]
    qn = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw /= qn
    qx /= qn
    qy /= qn
    qz /= qn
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
    ws = wind_scale(y[2], p)
    Fx, Fy, Fz, Mx, My, Mz = aero(
        y[3] - ws * p[_WX], y[4] - ws * p[_WY], y[5] - p[_WZ], -r02, -r12, -r22, wx, wy, wz,
        p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag,
    )
    m = p[_M]
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = Fx / m
    out[4] = Fy / m
    out[5] = Fz / m - p[_G]  # gravity, public z up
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


@njit(cache=True, inline="always")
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
    m = p[_M]
    Ia = p[_IA]
    Id = p[_ID]
    M1 = c1x * Mx + c1y * My + c1z * Mz  # M = T_c_N * M_N, expressed in C
    M2 = c2x * Mx + c2y * My + c2z * Mz
    M3 = c3x * Mx + c3y * My + c3z * Mz
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = Fx / m
    out[4] = Fy / m
    out[5] = Fz / m + p[_G]  # FgN = [0 0 m*g], z down
    out[6] = fd
    out[7] = thd
    fdd = (M1 + Id * thd * fd * st - Ia * thd * (fd * st + gd) + Id * thd * fd * st) / Id / ct
    out[8] = fdd
    out[9] = (M2 + Ia * fd * ct * (fd * st + gd) - Id * fd * fd * ct * st) / Id
    out[10] = (M3 - Ia * (fdd * st + thd * fd * ct)) / Ia
    out[11] = gd
    out[12] = 0.0


@njit(cache=True, inline="always")
def _rhs(form, y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out):
    if form == FORM_QUAT:
        rhs_quat(y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out)
    else:
        rhs_euler(y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, out)


@njit(cache=True, inline="always")
def _hermite(y0, f0, y1, f1, h, s, out, n):
    s2 = s * s
    s3 = s2 * s
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = s3 - 2 * s2 + s
    h01 = -2 * s3 + 3 * s2
    h11 = s3 - s2
    for k in range(n):
        out[k] = h00 * y0[k] + h10 * h * f0[k] + h01 * y1[k] + h11 * h * f1[k]


@njit(cache=True, inline="always")
def _hermite1(a0, d0, a1, d1, h, s):
    s2 = s * s
    s3 = s2 * s
    return (2 * s3 - 3 * s2 + 1) * a0 + (s3 - 2 * s2 + s) * h * d0 + (-2 * s3 + 3 * s2) * a1 + (s3 - s2) * h * d1


@njit(cache=True, inline="always")
def _apex_and_ground(z0, vz0, z1, vz1, h, peak, ground):
    """For an accepted step of length h with heights z0 -> z1 and vertical speeds vz0 -> vz1: the new
    peak height (the apex located on the cubic Hermite if it lies inside the step) and, if the centre of
    mass crosses z = 0 (and ``ground``), the step fraction of the crossing by bisection, else -1."""
    if vz0 > 0.0 and vz1 <= 0.0:  # apex inside the step
        peak = max(peak, _hermite1(z0, vz0, z1, vz1, h, vz0 / (vz0 - vz1)))
    peak = max(peak, z1)
    if not (ground and z0 > 0.0 and z1 <= 0.0):
        return peak, -1.0
    lo = 0.0
    hi = 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _hermite1(z0, vz0, z1, vz1, h, mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return peak, 0.5 * (lo + hi)


@njit(cache=True, inline="always")
def _fill_from(teval, it, t_stop, out_states, y):
    """Write ``y`` for the requested times from index ``it`` up to ``t_stop`` (NaN entries end the list);
    returns the next index. With ``t_stop = inf`` it also fills the NaN padding with NaN."""
    n_teval = teval.shape[0]
    while it < n_teval and (teval[it] <= t_stop or (math.isnan(teval[it]) and t_stop == math.inf)):
        for k in range(13):
            out_states[it, k] = math.nan if math.isnan(teval[it]) else y[k]
        it += 1
    return it


@njit(cache=True, inline="always")
def _next_step(h, err, order, h_max):
    """Step-size factor after an accepted step with error norm ``err`` (embedded pair of this order)."""
    fac = 5.0 if err < 1e-10 else min(5.0, max(0.2, 0.9 * err ** (-1.0 / (order + 1))))
    return min(h * fac, h_max)


@njit(cache=True, inline="always")
def _retry_step(h, err, finite, order):
    """Shorter step after a rejected one (a quarter if it went non-finite)."""
    if not finite or not math.isfinite(err):
        return h * 0.25
    return h * max(0.2, 0.9 * err ** (-1.0 / (order + 1)))


@njit(cache=True, inline="always")
def _land(y, f0, ynew, f1, h, s_land, tmp, n):
    """Replace ``y`` by the dense-output state at the ground crossing (height set to exactly 0)."""
    _hermite(y, f0, ynew, f1, h, s_land, tmp, n)
    tmp[2] = 0.0
    for k in range(n):
        y[k] = tmp[k]


@njit(cache=True, inline="always")
def _advance(y, f0, ynew, f1, n):
    """Accept the step: the new state and its derivative become the current ones (FSAL)."""
    for k in range(n):
        y[k] = ynew[k]
        f0[k] = f1[k]


@njit(cache=True, inline="always")
def _summary(out, landed, t, peak, n_rhs, steps, failed, max_steps):
    out[0] = 1.0 if landed else 0.0
    out[1] = t
    out[2] = peak
    out[3] = n_rhs
    out[4] = steps
    out[5] = 1.0 if (failed or steps >= max_steps) else 0.0


@njit(cache=True)
def fly(y0, p, km, cfg, teval, out_states, out_final, out_summary):
    """Integrate one flight with Dormand-Prince 5(4) and cubic-Hermite dense output.

    ``teval`` must be ascending with NaNs only at the end; ``out_states[k]`` receives the state at
    ``teval[k]`` (held at the landing state once landed). ``out_summary`` receives
    ``[landed, t_final, peak_height, n_rhs, n_steps, failed]``.
    """
    kind, t1x, t1c, n1, t2x, t2y, t2c = km  # the arrays travel unpacked inside (no per-call refcounting)
    form, t_end, ground, rtol, atol, h_max, max_steps = (cfg.form, cfg.t_end, cfg.ground, cfg.rtol, cfg.atol,
                                                         cfg.h_max, cfg.max_steps)
    n = 13 if form == FORM_QUAT else 12
    zsign = 1.0 if form == FORM_QUAT else -1.0  # height = zsign * y[2]
    y = np.empty(13)
    ynew = np.empty(13)
    ytmp = np.empty(13)
    K = np.empty((7, 13))  # stage derivatives; K[0] = f(t, y), K[6] = f(t + h, ynew) (FSAL)
    k1 = K[0]
    k3 = K[2]
    k4 = K[3]
    k5 = K[4]
    k6 = K[5]
    k7 = K[6]
    diag = np.empty(0)
    for k in range(13):
        y[k] = y0[k]
    n_teval = teval.shape[0]
    t = 0.0
    it = _fill_from(teval, 0, 0.0, out_states, y)
    _rhs(form, y, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, k1)
    n_rhs = 1
    peak = zsign * y[2]
    landed = False
    failed = False
    h = min(1e-3, h_max)
    steps = 0
    while t < t_end and steps < max_steps:
        if t + h > t_end:
            h = t_end - t
        # stages 2..7 through one call site (keeps the compiled code small)
        for st in range(1, 7):
            for k in range(n):
                acc = 0.0
                for j in range(st):
                    acc += _DP_A[st, j] * K[j, k]
                ytmp[k] = y[k] + h * acc
            if st == 6:
                for k in range(n):
                    ynew[k] = ytmp[k]
            _rhs(form, ytmp, p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag, K[st])
        n_rhs += 6
        err = 0.0
        finite = True
        for k in range(n):
            e = h * (_E1 * k1[k] + _E3 * k3[k] + _E4 * k4[k] + _E5 * k5[k] + _E6 * k6[k] + _E7 * k7[k])
            sc = atol + rtol * max(abs(y[k]), abs(ynew[k]))
            r = e / sc
            err += r * r
            if not math.isfinite(ynew[k]) or not math.isfinite(k7[k]):
                finite = False
        err = math.sqrt(err / n)
        if not finite or not math.isfinite(err) or err > 1.0:
            h = _retry_step(h, err, finite, 4)
            if h < 1e-12:
                failed = True
                break
            continue
        # accepted step [t, t + h]
        steps += 1
        t1 = t + h
        z0 = zsign * y[2]
        z1 = zsign * ynew[2]
        vz0 = zsign * y[5]
        vz1 = zsign * ynew[5]
        peak, s_land = _apex_and_ground(z0, vz0, z1, vz1, h, peak, ground)
        t_stop = t1
        if s_land >= 0.0:  # the centre of mass reaches the ground inside this step
            t_stop = t + s_land * h
            landed = True
        while it < n_teval and not math.isnan(teval[it]) and teval[it] <= t_stop:
            s = (teval[it] - t) / h
            _hermite(y, k1, ynew, k7, h, s, ytmp, n)
            for k in range(n):
                out_states[it, k] = ytmp[k]
            if form == FORM_QUAT:
                qn = math.sqrt(ytmp[6] ** 2 + ytmp[7] ** 2 + ytmp[8] ** 2 + ytmp[9] ** 2)
                for k in range(6, 10):
                    out_states[it, k] /= qn
            it += 1
        if landed:
            _land(y, k1, ynew, k7, h, s_land, ytmp, n)
            t = t_stop
            break
        _advance(y, k1, ynew, k7, n)
        if form == FORM_QUAT:  # project back onto the unit quaternions
            qn = math.sqrt(y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2)
            for k in range(6, 10):
                y[k] /= qn
        t = t1
        h = _next_step(h, err, 4, h_max)
    if form == FORM_QUAT:
        qn = math.sqrt(y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2)
        for k in range(6, 10):
            y[k] /= qn
    _fill_from(teval, it, math.inf, out_states, y)  # remaining requested times: hold the final state
    for k in range(13):
        out_final[k] = y[k]
    if form != FORM_QUAT:
        out_final[12] = 0.0
    _summary(out_summary, landed, t, peak, n_rhs, steps, failed, max_steps)


@njit(cache=True, inline="always")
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
    qw, qx, qy, qz = z[6], z[7], z[8], z[9]
    qn = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw /= qn
    qx /= qn
    qy /= qn
    qz /= qn
    nx = 2 * (qx * qz + qy * qw)  # body z (the normal, up) = third column of R(qc)
    ny = 2 * (qy * qz - qx * qw)
    nz = 1 - 2 * (qx * qx + qy * qy)
    s = z[13]
    px, py, pz = z[10], z[11], z[12]
    ws = wind_scale(z[2], p)
    Fx, Fy, Fz, Mx, My, Mz = aero(
        z[3] - ws * p[_WX], z[4] - ws * p[_WY], z[5] - p[_WZ], -nx, -ny, -nz, px + s * nx, py + s * ny, pz + s * nz,
        p, kind, t1x, t1c, n1, t2x, t2y, t2c, np.empty(0),
    )
    m = p[_M]
    Ia = p[_IA]
    Id = p[_ID]
    out[0] = z[3]
    out[1] = z[4]
    out[2] = z[5]
    out[3] = Fx / m
    out[4] = Fy / m
    out[5] = Fz / m - p[_G]  # gravity, public z up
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


@njit(cache=True, inline="always")
def _unit_normal(z):
    qw, qx, qy, qz = z[6], z[7], z[8], z[9]
    qn2 = qw * qw + qx * qx + qy * qy + qz * qz
    return (2 * (qx * qz + qy * qw) / qn2, 2 * (qy * qz - qx * qw) / qn2,
            (qw * qw - qx * qx - qy * qy + qz * qz) / qn2)


@njit(cache=True, inline="always")
def _gyro_term(z, nx, ny, nz, om, out):
    """``out[10:13] = Omega n x wp`` (the implicit part), other entries zero."""
    for k in range(N_SPLIT):
        out[k] = 0.0
    out[10] = om * (ny * z[12] - nz * z[11])
    out[11] = om * (nz * z[10] - nx * z[12])
    out[12] = om * (nx * z[11] - ny * z[10])


@njit(cache=True, inline="always")
def _to_split(y, z):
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


@njit(cache=True, inline="always")
def _from_split(z, y):
    """Split state -> public 13-state: q = qc (x) (cos g/2, 0, 0, sin g/2), w = wp + s n."""
    qw, qx, qy, qz = z[6], z[7], z[8], z[9]
    qn = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw /= qn
    qx /= qn
    qy /= qn
    qz /= qn
    c = math.cos(0.5 * z[14])
    sg = math.sin(0.5 * z[14])
    for k in range(6):
        y[k] = z[k]
    y[6] = qw * c - qz * sg
    y[7] = qx * c + qy * sg
    y[8] = qy * c - qx * sg
    y[9] = qz * c + qw * sg
    nx = 2 * (qx * qz + qy * qw)
    ny = 2 * (qy * qz - qx * qw)
    nz = 1 - 2 * (qx * qx + qy * qy)
    y[10] = z[10] + z[13] * nx
    y[11] = z[11] + z[13] * ny
    y[12] = z[12] + z[13] * nz


@njit(cache=True)
def fly_ark(y0, p, km, cfg, teval, out_states, out_final, out_summary):
    """Integrate one flight (public 13-state in and out) with IMEX ARK3(2)4L[2]SA on :func:`rhs_split`.

    Stage i solves ``Z_i = R_i + h g Omega(Z_i) n(Z_i) x wp_i`` for ``wp_i`` only; ``n`` and ``Omega``
    depend on components the implicit term does not touch, so the solve is exact and closed-form:
    ``(I - a [n x])^-1 b = (b + a n x b + a^2 (n . b) n) / (1 + a^2)``. Dense output, landing and outputs
    as :func:`fly` (cubic Hermite on the split state, mapped back to the public state).
    """
    kind, t1x, t1c, n1, t2x, t2y, t2c = km  # the arrays travel unpacked inside (no per-call refcounting)
    t_end, ground, rtol, atol, h_max, max_steps = cfg.t_end, cfg.ground, cfg.rtol, cfg.atol, cfg.h_max, cfg.max_steps
    ns = N_SPLIT
    z = np.empty(ns)
    znew = np.empty(ns)
    zt = np.empty(ns)
    FE = np.empty((4, ns))
    FI = np.empty((4, ns))
    fz = np.empty(ns)  # total derivative at z
    fn = np.empty(ns)  # total derivative at znew
    ypub = np.empty(13)
    _to_split(y0, z)
    n_teval = teval.shape[0]
    t = 0.0
    it = _fill_from(teval, 0, 0.0, out_states, y0)
    nx, ny, nz, om = rhs_split(z, p, kind, t1x, t1c, n1, t2x, t2y, t2c, FE[0])
    _gyro_term(z, nx, ny, nz, om, FI[0])
    for k in range(ns):
        fz[k] = FE[0, k] + FI[0, k]
    n_rhs = 1
    peak = z[2]
    landed = False
    failed = False
    h = min(1e-3, h_max)
    steps = 0
    while t < t_end and steps < max_steps:
        if t + h > t_end:
            h = t_end - t
        finite = True
        for st in range(1, 4):
            for k in range(ns):
                acc = 0.0
                for j in range(st):
                    acc += _ARK_AE[st, j] * FE[j, k] + _ARK_AI[st, j] * FI[j, k]
                zt[k] = z[k] + h * acc
            mx, my, mz = _unit_normal(zt)
            a = h * _ARK_G * p[_IA] * zt[13] / p[_ID]
            bx, by, bz = zt[10], zt[11], zt[12]
            nb = a * a * (mx * bx + my * by + mz * bz)
            inv = 1.0 / (1.0 + a * a)
            zt[10] = (bx + a * (my * bz - mz * by) + nb * mx) * inv
            zt[11] = (by + a * (mz * bx - mx * bz) + nb * my) * inv
            zt[12] = (bz + a * (mx * by - my * bx) + nb * mz) * inv
            nx, ny, nz, om = rhs_split(zt, p, kind, t1x, t1c, n1, t2x, t2y, t2c, FE[st])
            _gyro_term(zt, nx, ny, nz, om, FI[st])
        n_rhs += 3
        err = 0.0
        for k in range(ns):
            acc = 0.0
            e = 0.0
            for j in range(4):
                fj = FE[j, k] + FI[j, k]
                acc += _ARK_B[j] * fj
                e += (_ARK_B[j] - _ARK_D[j]) * fj
            znew[k] = z[k] + h * acc
            sc = atol + rtol * max(abs(z[k]), abs(znew[k]))
            r = h * e / sc
            err += r * r
            if not math.isfinite(znew[k]):
                finite = False
        err = math.sqrt(err / ns)
        if not finite or not math.isfinite(err) or err > 1.0:
            h = _retry_step(h, err, finite, 2)
            if h < 1e-12:
                failed = True
                break
            continue
        # accepted step [t, t + h]: back onto the constraints |qc| = 1 and wp . n = 0 (w unchanged)
        qn = math.sqrt(znew[6] ** 2 + znew[7] ** 2 + znew[8] ** 2 + znew[9] ** 2)
        for k in range(6, 10):
            znew[k] /= qn
        mx, my, mz = _unit_normal(znew)
        drift = znew[10] * mx + znew[11] * my + znew[12] * mz
        znew[10] -= drift * mx
        znew[11] -= drift * my
        znew[12] -= drift * mz
        znew[13] += drift
        nx, ny, nz, om = rhs_split(znew, p, kind, t1x, t1c, n1, t2x, t2y, t2c, FE[0])
        _gyro_term(znew, nx, ny, nz, om, FI[0])
        n_rhs += 1
        for k in range(ns):
            fn[k] = FE[0, k] + FI[0, k]
        steps += 1
        t1 = t + h
        z0 = z[2]
        z1 = znew[2]
        vz0 = z[5]
        vz1 = znew[5]
        peak, s_land = _apex_and_ground(z0, vz0, z1, vz1, h, peak, ground)
        t_stop = t1
        if s_land >= 0.0:  # the centre of mass reaches the ground inside this step
            t_stop = t + s_land * h
            landed = True
        while it < n_teval and not math.isnan(teval[it]) and teval[it] <= t_stop:
            _hermite(z, fz, znew, fn, h, (teval[it] - t) / h, zt, ns)
            _from_split(zt, ypub)
            for k in range(13):
                out_states[it, k] = ypub[k]
            it += 1
        if landed:
            _land(z, fz, znew, fn, h, s_land, zt, ns)
            t = t_stop
            break
        _advance(z, fz, znew, fn, ns)
        t = t1
        h = _next_step(h, err, 2, h_max)
    _from_split(z, ypub)
    _fill_from(teval, it, math.inf, out_states, ypub)
    for k in range(13):
        out_final[k] = ypub[k]
    _summary(out_summary, landed, t, peak, n_rhs, steps, failed, max_steps)


@njit(cache=True, inline="always")
def _fly_row(i, Y0, P, km, cfg, TE, out_states, out_final, out_summary):
    """Fly row ``i`` of ``Y0`` (N, 13): parameter rows ``P`` (1 or N), the model ``km``
    (:class:`KernelModel`), settings ``cfg`` (:class:`Integration`), sample times ``TE`` (1 or N, M)."""
    ii = np.int64(i)
    ip = ii if P.shape[0] > 1 else np.int64(0)
    ie = ii if TE.shape[0] > 1 else np.int64(0)
    io = ii if out_states.shape[0] > 1 else np.int64(0)
    if cfg.method == METHOD_ARK3:
        fly_ark(Y0[i], P[ip], km, cfg, TE[ie], out_states[io], out_final[i], out_summary[i])
    else:
        fly(Y0[i], P[ip], km, cfg, TE[ie], out_states[io], out_final[i], out_summary[i])


@njit(cache=True)
def fly_batch_serial(Y0, P, km, cfg, TE, out_states, out_final, out_summary):
    """Every row of ``Y0`` on this core (:func:`_fly_row`)."""
    for i in range(Y0.shape[0]):
        _fly_row(i, Y0, P, km, cfg, TE, out_states, out_final, out_summary)


@njit(cache=True, parallel=True)
def fly_batch_parallel(Y0, P, km, cfg, TE, out_states, out_final, out_summary):
    """Every row of ``Y0`` over all cores (:func:`_fly_row`)."""
    for i in prange(Y0.shape[0]):
        _fly_row(i, Y0, P, km, cfg, TE, out_states, out_final, out_summary)


@njit(cache=True)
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
        qw, qx, qy, qz = y[6], y[7], y[8], y[9]
        qn = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        qw /= qn
        qx /= qn
        qy /= qn
        qz /= qn
        r02 = 2 * (qx * qz + qy * qw)
        r12 = 2 * (qy * qz - qx * qw)
        r22 = 1 - 2 * (qx * qx + qy * qy)
        ws = wind_scale(y[2], p)
        F = aero(y[3] - ws * p[_WX], y[4] - ws * p[_WY], y[5] - p[_WZ], -r02, -r12, -r22, y[10], y[11], y[12],
                 p, kind, t1x, t1c, n1, t2x, t2y, t2c, diag)
        for k in range(8):
            out[i, k] = diag[k]
        for k in range(6):
            out[i, 8 + k] = F[k]


@njit(cache=True)
def coefficient_curves(alpha, S, wspin, p, km, out):
    """:func:`coefficients` along body angles of attack ``alpha`` (n,) in [-pi/2, pi/2]:
    ``out[:, :5]`` = CL, CD, CM, Croll, blend weight."""
    kind, t1x, t1c, n1, t2x, t2y, t2c = km  # the arrays travel unpacked inside (no per-call refcounting)
    for i in range(alpha.shape[0]):
        r = coefficients(alpha[i], S, wspin, p, kind, t1x, t1c, n1, t2x, t2y, t2c)
        for k in range(5):
            out[i, k] = r[k]


@njit(cache=True)
def fly_state(y0, wind_x, wind_y, wind_z, p, km, cfg):
    """One public 13-state ``y0`` flown in a uniform wind: the single-flight fast path. It makes the batch
    kernel's own call for N = 1 (after simulate_batch's quaternion normalisation), so the landing is the
    batch's to the last bit. Returns ``(landed, t_final, peak_height, x, y, z, vx, vy, vz, n_rhs,
    failed)`` of the final state."""
    Y0 = np.empty((1, 13))
    for k in range(13):
        Y0[0, k] = y0[k]
    normalize_quaternion(Y0[0])
    pw = p.copy().reshape(1, p.shape[0])
    pw[0, _WX] = wind_x
    pw[0, _WY] = wind_y
    pw[0, _WZ] = wind_z
    te = np.empty((1, 0))
    out_states = np.empty((1, 0, 13))
    fins = np.empty((1, 13))
    summs = np.empty((1, 6))
    fly_batch_serial(Y0, pw, km, cfg, te, out_states, fins, summs)
    fin = fins[0]
    summ = summs[0]
    return (summ[0] > 0.5, summ[1], summ[2], fin[0], fin[1], fin[2], fin[3], fin[4], fin[5], summ[3],
            summ[5] > 0.5)


@njit(cache=True)
def fly_state_flat(y0, wind_x, wind_y, wind_z, p, kind, t1x, t1c, n1, t2x, t2y, t2c, form, method, t_end, ground,
                   rtol, atol, h_max, max_steps):
    """:func:`fly_state` with the :class:`KernelModel` and :class:`Integration` fields passed one by one
    (the same call, the same landing to the last bit): numba's dispatcher types and unboxes the two named
    tuples in about 4.5 us a call against under 2 us for plain arrays and scalars, which matters to the
    callers that fly once per env step (``Flyer.fly_state_unchecked``)."""
    km = KernelModel(kind, t1x, t1c, n1, t2x, t2y, t2c)
    cfg = Integration(form, method, t_end, ground, rtol, atol, h_max, max_steps)
    return fly_state(y0, wind_x, wind_y, wind_z, p, km, cfg)


@njit(cache=True)
def fly_release(speed, spin, pitch, roll, aoa, height, wind_x, wind_y, wind_z, p, km, cfg):
    """One release (:func:`~frisbee_gym.physics.frames.release_state_into`, angles in degrees) flown in a
    uniform wind with :func:`fly_state`; the same return."""
    y0 = np.empty(13)
    release_state_into(speed, spin, pitch, roll, aoa, height, 0.0, y0)
    return fly_state(y0, wind_x, wind_y, wind_z, p, km, cfg)
