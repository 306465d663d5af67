"""The single-flight path (physics.Flyer) lands where simulate_batch lands, to the last bit."""

from __future__ import annotations

import numpy as np
import pytest

from frisbee_gym.physics import FLIGHT_INTEGRATOR as TOL
from frisbee_gym.physics import Air, Flyer, release_states, simulate_batch


@pytest.mark.parametrize("model", ["potts-crowther", "hummel-long"])
def test_flyer_is_bit_for_bit_simulate_batch(model):
    rng = np.random.default_rng(5)
    n = 40
    R = np.column_stack([rng.uniform(5, 22, n), rng.uniform(-90, 90, n), rng.uniform(-10, 30, n),
                         rng.uniform(-30, 30, n), rng.uniform(-10, 20, n)])
    W = rng.uniform(-5, 5, (n, 3))
    Y = release_states(R[:, 0], R[:, 1], R[:, 2], R[:, 3], R[:, 4], height=1.3)
    ref = simulate_batch(Y, model=model, wind=W, **TOL)
    f = Flyer(model=model, **TOL)
    for i in range(n):
        a = f.fly_release(*R[i], height=1.3, wind=W[i])
        b = f.fly_state(Y[i], wind=W[i])
        for o in (a, b):
            assert o.landed == ref.landed[i] and o.n_rhs == ref.n_rhs[i]
            assert (o.range_m, o.lateral_m, o.flight_time_s) == (ref.final_state[i, 0], ref.final_state[i, 1],
                                                                   ref.flight_time_s[i])
            assert o.landing_speed_m_s == pytest.approx(ref.landing_speed_m_s[i], rel=1e-15)


def test_unchecked_path_is_bit_for_bit_the_checked_one():
    """``fly_state_unchecked`` (the arm env's per-step path) skips the checks, not the physics."""
    rng = np.random.default_rng(6)
    n = 20
    Y = release_states(rng.uniform(5, 22, n), rng.uniform(-90, 90, n), rng.uniform(-10, 30, n),
                       rng.uniform(-30, 30, n), rng.uniform(-10, 20, n), height=1.3)
    f = Flyer(model="potts-crowther", air=Air(wind=(2.0, -1.0, 0.5)), **TOL)
    for i in range(n):
        assert f.fly_state_unchecked(np.ascontiguousarray(Y[i])) == f.fly_state(Y[i])


def test_flyer_refuses_bad_input():
    f = Flyer()
    with pytest.raises(ValueError, match="finite"):
        f.fly_release(float("nan"), 50, 11, 0, 5)
    with pytest.raises(ValueError, match="speed"):
        f.fly_release(-1.0, 50, 11, 0, 5)
    with pytest.raises(ValueError, match="wind"):
        f.fly_release(14, 50, 11, 0, 5, wind=(1.0, 2.0))
    with pytest.raises(ValueError, match="13 finite"):
        f.fly_state(np.zeros(12))
    y = release_states(14, 50, 11, 0, 5)[0]
    y[2] = -1.0
    with pytest.raises(ValueError, match="below the ground"):
        f.fly_state(y)
    with pytest.raises(ValueError, match="rtol"):
        Flyer(rtol=0.0)
    with pytest.raises(ValueError, match="method"):
        Flyer(method="rk4")
