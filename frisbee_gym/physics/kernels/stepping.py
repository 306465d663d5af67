"""What both integrators share: step-size control, cubic-Hermite dense output, the apex and the landing
(event finding on the dense output), and the summary row."""

from __future__ import annotations

import math

from ..jit import njit_cached


@njit_cached(inline="always")
def _hermite(y0, f0, y1, f1, h, s, out, n):
    s2 = s * s
    s3 = s2 * s
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = s3 - 2 * s2 + s
    h01 = -2 * s3 + 3 * s2
    h11 = s3 - s2
    for k in range(n):
        out[k] = h00 * y0[k] + h10 * h * f0[k] + h01 * y1[k] + h11 * h * f1[k]


@njit_cached(inline="always")
def _hermite1(a0, d0, a1, d1, h, s):
    s2 = s * s
    s3 = s2 * s
    return (2 * s3 - 3 * s2 + 1) * a0 + (s3 - 2 * s2 + s) * h * d0 + (-2 * s3 + 3 * s2) * a1 + (s3 - s2) * h * d1


@njit_cached(inline="always")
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


@njit_cached(inline="always")
def _fill_from(teval, it, t_stop, out_states, y):
    """Write ``y`` for the requested times from index ``it`` up to ``t_stop`` (NaN entries end the list);
    returns the next index. With ``t_stop = inf`` it also fills the NaN padding with NaN."""
    n_teval = teval.shape[0]
    while it < n_teval and (teval[it] <= t_stop or (math.isnan(teval[it]) and t_stop == math.inf)):
        for k in range(13):
            out_states[it, k] = math.nan if math.isnan(teval[it]) else y[k]
        it += 1
    return it


@njit_cached(inline="always")
def _next_step(h, err, order, h_max):
    """Step-size factor after an accepted step with error norm ``err`` (embedded pair of this order)."""
    fac = 5.0 if err < 1e-10 else min(5.0, max(0.2, 0.9 * err ** (-1.0 / (order + 1))))
    return min(h * fac, h_max)


@njit_cached(inline="always")
def _retry_step(h, err, finite, order):
    """Shorter step after a rejected one (a quarter if it went non-finite)."""
    if not finite or not math.isfinite(err):
        return h * 0.25
    return h * max(0.2, 0.9 * err ** (-1.0 / (order + 1)))


@njit_cached(inline="always")
def _judge_step(err2, n, finite, h, order):
    """The step's error norm from its sum of squares ``err2`` over ``n`` components, and the verdict:
    ``(err, h_retry, verdict)``, verdict 0 = accept, 1 = retry with ``h_retry``, 2 = give up (the
    retry step fell below 1e-12 s)."""
    err = math.sqrt(err2 / n)
    if finite and math.isfinite(err) and err <= 1.0:
        return err, h, 0
    h_retry = _retry_step(h, err, finite, order)
    return err, h_retry, 2 if h_retry < 1e-12 else 1


@njit_cached(inline="always")
def _step_end(z0, vz0, z1, vz1, t, h, peak, ground):
    """The accepted step [t, t + h]'s apex and ground crossing (heights and vertical speeds at its
    ends): ``(peak, s_land, t_stop, landed)``, where ``t_stop`` is the landing time inside the step or
    its end."""
    peak, s_land = _apex_and_ground(z0, vz0, z1, vz1, h, peak, ground)
    if s_land >= 0.0:
        return peak, s_land, t + s_land * h, True
    return peak, s_land, t + h, False


@njit_cached(inline="always")
def _land(y, f0, ynew, f1, h, s_land, tmp, n):
    """Replace ``y`` by the dense-output state at the ground crossing (height set to exactly 0)."""
    _hermite(y, f0, ynew, f1, h, s_land, tmp, n)
    tmp[2] = 0.0
    for k in range(n):
        y[k] = tmp[k]


@njit_cached(inline="always")
def _advance(y, f0, ynew, f1, n):
    """Accept the step: the new state and its derivative become the current ones (FSAL)."""
    for k in range(n):
        y[k] = ynew[k]
        f0[k] = f1[k]


@njit_cached(inline="always")
def _summary(out, landed, t, peak, n_rhs, steps, failed, max_steps):
    out[0] = 1.0 if landed else 0.0
    out[1] = t
    out[2] = peak
    out[3] = n_rhs
    out[4] = steps
    out[5] = 1.0 if (failed or steps >= max_steps) else 0.0
