"""The aerodynamic model: the coefficients inside the measured range (P&C splines or the linear model), the
post-stall continuation beyond it, the wind profile, and the thesis's force and moment model (:func:`aero`),
written once and covariant, so that both right-hand sides evaluate it in their own frame."""

from __future__ import annotations

import math

from ..coefficients import (
    ALPHA_HI,
    ALPHA_LO,
    CD90,
    CRR_SATURATION,
    EXTRA_V_REF,
    KIND_LINEAR,
    POST_STALL_BLEND_HI,
    POST_STALL_BLEND_LO,
    XCP_PLATE,
)
from ..jit import njit_cached
from .records import (
    _AREA,
    _CDA,
    _CDO,
    _CLA,
    _CLO,
    _CMA,
    _CMO,
    _CMQ,
    _CNR,
    _CRP,
    _CRR,
    _DIAM,
    _G,
    _RHO,
    _WZ0,
    _WZREF,
    _X0,
    KIND_EXTRA,
)

_TINY = 1e-12


@njit_cached(inline="always")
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


@njit_cached(inline="always")
def _piece(k, i, dx, t1c):
    """Table k's cubic on interval i at offset dx: value and slope."""
    a, b, c, d = t1c[k, i, 0], t1c[k, i, 1], t1c[k, i, 2], t1c[k, i, 3]
    return ((a * dx + b) * dx + c) * dx + d, (3.0 * a * dx + 2.0 * b) * dx + c


@njit_cached(inline="always")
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


@njit_cached(inline="always")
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


@njit_cached(inline="always")
def _smoothstep(s):
    """0 at s <= 0, 1 at s >= 1, C1 (3 s^2 - 2 s^3) in between."""
    if s >= 1.0:
        return 1.0
    return s * s * (3.0 - 2.0 * s)


@njit_cached(inline="always")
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


@njit_cached(inline="always")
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


@njit_cached(inline="always")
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


@njit_cached(inline="always")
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
