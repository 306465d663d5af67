"""The IMEX integrator (``method="ark3"``): its tableau, its agreement with Dormand-Prince on the same
physics, the analytic torque-free and precession solutions, and its accuracy at the loose tolerances
it exists for.

``ark3`` integrates the quaternion form in gyroscopic-split variables (kernels.rhs_split) with the
Kennedy-Carpenter ARK3(2)4L[2]SA pair, the gyroscopic term implicit. ``dp5`` integrates the same
physics in the original variables with an explicit method, so agreement between them at tight
tolerances checks the split's algebra, the implicit solve and the conversion of states both ways.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_flight_analytic import IA, ID
from test_flight_numerics import random_releases

from frisbee_gym.physics import Release, kernels, release_state, simulate, simulate_batch
from frisbee_gym.physics.frames import normal_up, thesis_to_public

COMMON = Release(14.0, 50.0, 11.0, 0.0, 5.0, 1.0)


def test_tableau_order_conditions():
    """ARK3(2)4L[2]SA: both tables consistent with one c, order 3 with shared b (the additive
    coupling conditions reduce to b.AE c = b.AI c = 1/6 when the two c agree), embedding order 2,
    stiffly accurate implicit table (b = its last row, so the stiff limit is exact)."""
    AE, AI, b, d, c = kernels.ARK_AE, kernels.ARK_AI, kernels.ARK_B, kernels.ARK_D, kernels.ARK_C
    np.testing.assert_allclose(AE.sum(1), c, atol=1e-15)
    np.testing.assert_allclose(AI.sum(1), c, atol=1e-15)
    assert np.allclose(np.triu(AE), 0) and np.allclose(np.triu(AI, 1), 0)
    for A in (AE, AI):
        assert b.sum() == pytest.approx(1.0, abs=1e-15)
        assert b @ c == pytest.approx(1 / 2, abs=1e-15)
        assert b @ c**2 == pytest.approx(1 / 3, abs=1e-15)
        assert b @ A @ c == pytest.approx(1 / 6, abs=1e-15)
    assert d.sum() == pytest.approx(1.0, abs=1e-15)
    assert d @ c == pytest.approx(1 / 2, abs=1e-15)
    assert abs(d @ c**2 - 1 / 3) > 1e-3  # a genuine 2nd-order embedding, so b - d estimates the error
    np.testing.assert_allclose(AI[-1], b, atol=1e-15)
    # L-stability of the implicit table: the stability function vanishes at infinity
    s = len(b)
    for z in (1e8j, -1e8, 1e8 * (1 + 1j)):
        R = 1 + z * b @ np.linalg.solve(np.eye(s) - z * AI, np.ones(s))
        assert abs(R) < 1e-6


def test_split_state_round_trip(f2302):
    y = thesis_to_public(f2302)
    z = np.empty(kernels.N_SPLIT)
    back = np.empty(13)
    kernels.to_split(y, z)
    kernels.from_split(z, back)
    np.testing.assert_allclose(back, y, atol=1e-14)
    n = normal_up(y)
    assert abs(z[10:13] @ n) < 1e-14  # wp is in the disc plane
    assert z[13] == pytest.approx(y[10:13] @ n, abs=1e-14)


@pytest.mark.parametrize("model", ["hummel-long", "potts-crowther"])
def test_ark3_agrees_with_dp5_at_tight_tolerance(model, f2302):
    """The same trajectories from two integrators and two sets of variables: 1e-6 m (the agreement
    docs/physics.md, "Integrators", states), on flight f2302 (which starts wobbling) and scattered releases."""
    Y = np.vstack([thesis_to_public(f2302)[None], random_releases(6, seed=3)])
    t = np.linspace(0.0, 1.4, 15)
    a = simulate_batch(Y, model=model, t_eval=t, rtol=1e-9, atol=1e-10, method="ark3")
    b = simulate_batch(Y, model=model, t_eval=t, rtol=1e-11, atol=1e-12, method="dp5")
    np.testing.assert_allclose(a.states[..., :3], b.states[..., :3], atol=1e-6)
    np.testing.assert_allclose(a.states[..., 3:6], b.states[..., 3:6], atol=1e-6)
    np.testing.assert_allclose(normal_up(a.states), normal_up(b.states), atol=1e-7)
    np.testing.assert_allclose(a.states[..., 10:13], b.states[..., 10:13], atol=1e-5)
    np.testing.assert_allclose(a.final_state[:, :2], b.final_state[:, :2], atol=1e-6)
    np.testing.assert_allclose(a.flight_time_s, b.flight_time_s, atol=1e-8)


# The exact torque-free cone and the precession rate run for both methods in test_flight_analytic.py.


@pytest.mark.parametrize("model", ["hummel-long", "potts-crowther"])
def test_ark3_common_throw_within_1cm_at_loose_tolerance(model):
    """What ark3 is for: the benchmark's matched accuracy (landing within 1 cm of a tight reference)
    at rtol = 1e-2, in under 250 evaluations. DP5 needs ~415-830 here because the ~95 rad/s nutation
    mode caps an explicit step near 0.04 s; an ark3 count near that would mean the split has lost
    its point."""
    y = release_state(COMMON)[None]
    ref = simulate_batch(y, model=model, rtol=1e-11, atol=1e-12)
    for rtol in (1e-2, 3e-3, 1e-3):
        b = simulate_batch(y, model=model, rtol=rtol, atol=rtol / 10, method="ark3")
        assert np.linalg.norm(b.final_state[0, :2] - ref.final_state[0, :2]) < 0.01, rtol
    b = simulate_batch(y, model=model, rtol=1e-2, atol=1e-3, method="ark3")
    assert b.n_rhs[0] < 250


def test_ark3_batch_equals_single_bit_for_bit():
    Y = random_releases(40, seed=5)
    kw = dict(model="potts-crowther", rtol=3e-3, atol=3e-4, method="ark3", t_eval=np.linspace(0, 3, 7))
    batch = simulate_batch(Y, **kw)
    for i in (0, 17, 39):
        one = simulate_batch(Y[i:i + 1], **kw)
        assert np.array_equal(one.final_state[0], batch.final_state[i])
        assert np.array_equal(one.states[0], batch.states[i], equal_nan=True)


def test_ark3_energy_never_increases():
    """No wind: aerodynamics only dissipate (drag, damping moments; lift does no work)."""
    Y = random_releases(8, seed=9)
    t = np.linspace(0.0, 2.5, 126)
    b = simulate_batch(Y, model="potts-crowther", t_eval=t, rtol=1e-6, atol=1e-7, method="ark3")
    for i in range(len(Y)):
        s = b.states[i]
        ok = t < b.flight_time_s[i]
        v = s[ok, 3:6]
        w = s[ok, 10:13]
        n = normal_up(s[ok])
        wn = np.einsum("ij,ij->i", w, n)
        wp = w - wn[:, None] * n
        E = (0.5 * 0.175 * np.einsum("ij,ij->i", v, v) + 0.175 * 9.7935 * s[ok, 2]
             + 0.5 * (ID * np.einsum("ij,ij->i", wp, wp) + IA * wn**2))
        assert np.all(np.diff(E) <= 1e-6 * E[0]), i


def test_ark3_bad_arguments():
    with pytest.raises(ValueError, match="method"):
        simulate(COMMON, method="rk4")
    with pytest.raises(ValueError, match="quaternion"):
        simulate(COMMON, method="ark3", formulation="euler")
