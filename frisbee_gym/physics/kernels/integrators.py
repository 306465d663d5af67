"""The two integrators of one flight: adaptive Dormand-Prince 5(4) (:func:`fly`, either formulation) and
the IMEX ARK3(2)4L[2]SA on the gyroscopic split (:func:`fly_ark`), with their tableaux."""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit_cached
from .records import _IA, _ID, FORM_QUAT, N_SPLIT
from .rhs import _gyro_term, _rhs, _unit_normal, from_split, rhs_split, to_split
from .stepping import (
    _advance,
    _fill_from,
    _hermite,
    _judge_step,
    _land,
    _next_step,
    _step_end,
    _summary,
)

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
# ARKODE ships them). Explicit table ARK_AE, ESDIRK table ARK_AI (diagonal ARK_G), shared weights
# ARK_B (3rd order) and embedded ARK_D (2nd order). tests/test_flight_imex.py checks the order conditions,
# coupling conditions included.
ARK_G = 0.4358665215084589994160194511935568425293
ARK_AE = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [0.8717330430169179988320389023871136850586, 0.0, 0.0, 0.0],
    [0.52758901197630041156180797140291790433, 0.07241098802369958843819202859708209566999, 0.0, 0.0],
    [0.3990960076760701320627260736092142797856, -0.437557654613519443722846363831022571942,
     1.038461646937449311660120290221808292156, 0.0],
])
ARK_AI = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [ARK_G, ARK_G, 0.0, 0.0],
    [0.2576482460664272457999960162840797092643, -0.09351476757488624521601546747763655179361, ARK_G, 0.0],
    [0.1876410243467238251612921441668043913795, -0.5952974735769549480478230275858851737782,
     0.9717899277217721234705114322255239398694, ARK_G],
])
ARK_B = np.array([0.1876410243467238251612921441668043913795, -0.5952974735769549480478230275858851737782,
                  0.9717899277217721234705114322255239398694, ARK_G])
ARK_D = np.array([0.2147402862233891404862383406484193714659, -0.4851622638849390928209050808398155895845,
                  0.86872500252038755116621237682951240796, 0.4016969751411624011684543633618838101586])
ARK_C = np.array([0.0, 0.8717330430169179988320389023871136850586, 0.6, 1.0])


@njit_cached()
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
    landed, failed, steps = False, False, 0
    h = min(1e-3, h_max)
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
        err, h, verdict = _judge_step(err, n, finite, h, 4)
        if verdict == 2:
            failed = True
            break
        if verdict == 1:
            continue
        # accepted step [t, t + h]
        steps += 1
        t1 = t + h
        peak, s_land, t_stop, landed = _step_end(zsign * y[2], zsign * y[5], zsign * ynew[2], zsign * ynew[5], t,
                                                 h, peak, ground)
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



@njit_cached()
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
    to_split(y0, z)
    n_teval = teval.shape[0]
    t = 0.0
    it = _fill_from(teval, 0, 0.0, out_states, y0)
    nx, ny, nz, om = rhs_split(z, p, kind, t1x, t1c, n1, t2x, t2y, t2c, FE[0])
    _gyro_term(z, nx, ny, nz, om, FI[0])
    for k in range(ns):
        fz[k] = FE[0, k] + FI[0, k]
    n_rhs = 1
    peak = z[2]
    landed, failed, steps = False, False, 0
    h = min(1e-3, h_max)
    while t < t_end and steps < max_steps:
        if t + h > t_end:
            h = t_end - t
        finite = True
        for st in range(1, 4):
            for k in range(ns):
                acc = 0.0
                for j in range(st):
                    acc += ARK_AE[st, j] * FE[j, k] + ARK_AI[st, j] * FI[j, k]
                zt[k] = z[k] + h * acc
            mx, my, mz = _unit_normal(zt)
            a = h * ARK_G * p[_IA] * zt[13] / p[_ID]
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
                acc += ARK_B[j] * fj
                e += (ARK_B[j] - ARK_D[j]) * fj
            znew[k] = z[k] + h * acc
            sc = atol + rtol * max(abs(z[k]), abs(znew[k]))
            r = h * e / sc
            err += r * r
            if not math.isfinite(znew[k]):
                finite = False
        err, h, verdict = _judge_step(err, ns, finite, h, 2)
        if verdict == 2:
            failed = True
            break
        if verdict == 1:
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
        peak, s_land, t_stop, landed = _step_end(z[2], z[5], znew[2], znew[5], t, h, peak, ground)
        while it < n_teval and not math.isnan(teval[it]) and teval[it] <= t_stop:
            _hermite(z, fz, znew, fn, h, (teval[it] - t) / h, zt, ns)
            from_split(zt, ypub)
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
    from_split(z, ypub)
    _fill_from(teval, it, math.inf, out_states, ypub)
    for k in range(13):
        out_final[k] = ypub[k]
    _summary(out_summary, landed, t, peak, n_rhs, steps, failed, max_steps)
