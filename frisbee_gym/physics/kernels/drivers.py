"""The entry points that fly flights: a batch on one core or all cores, and one state or one release (the
envs' per-step fast paths)."""

from __future__ import annotations

import numpy as np
from numba import prange

from ..frames import normalize_quaternion, release_state_into
from ..jit import njit_cached
from .integrators import fly, fly_ark
from .records import _WX, _WY, _WZ, METHOD_ARK3, Integration, KernelModel


@njit_cached(inline="always")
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


@njit_cached()
def fly_batch_serial(Y0, P, km, cfg, TE, out_states, out_final, out_summary):
    """Every row of ``Y0`` on this core (:func:`_fly_row`)."""
    for i in range(Y0.shape[0]):
        _fly_row(i, Y0, P, km, cfg, TE, out_states, out_final, out_summary)


@njit_cached(parallel=True)
def fly_batch_parallel(Y0, P, km, cfg, TE, out_states, out_final, out_summary):
    """Every row of ``Y0`` over all cores (:func:`_fly_row`)."""
    for i in prange(Y0.shape[0]):
        _fly_row(i, Y0, P, km, cfg, TE, out_states, out_final, out_summary)



@njit_cached()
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


@njit_cached()
def fly_state_flat(y0, wind_x, wind_y, wind_z, p, kind, t1x, t1c, n1, t2x, t2y, t2c, form, method, t_end, ground,
                   rtol, atol, h_max, max_steps):
    """:func:`fly_state` with the :class:`KernelModel` and :class:`Integration` fields passed one by one
    (the same call, the same landing to the last bit): numba's dispatcher types and unboxes the two named
    tuples in about 4.5 us a call against under 2 us for plain arrays and scalars, which matters to the
    callers that fly once per env step (``Flyer.fly_state_unchecked``)."""
    km = KernelModel(kind, t1x, t1c, n1, t2x, t2y, t2c)
    cfg = Integration(form, method, t_end, ground, rtol, atol, h_max, max_steps)
    return fly_state(y0, wind_x, wind_y, wind_z, p, km, cfg)


@njit_cached()
def fly_release(speed, spin, pitch, roll, aoa, height, wind_x, wind_y, wind_z, p, km, cfg):
    """One release (:func:`~frisbee_gym.physics.frames.release_state_into`, angles in degrees) flown in a
    uniform wind with :func:`fly_state`; the same return."""
    y0 = np.empty(13)
    release_state_into(speed, spin, pitch, roll, aoa, height, 0.0, y0)
    return fly_state(y0, wind_x, wind_y, wind_z, p, km, cfg)
