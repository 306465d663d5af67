"""Numerical properties: two formulations agree, convergence, batch == single, energy, symmetry,
Galilean invariance of wind, finiteness in every attitude (property-based), and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from frisbee_gym.physics import (
    MODEL_NAMES,
    Air,
    Release,
    param_matrix,
    release_states,
    simulate,
    simulate_batch,
    thesis_to_public,
)
from frisbee_gym.physics.frames import normal_up, public_to_thesis

#: The documented release ranges (docs/physics.md) that the fuzzing covers.
RANGES = dict(speed=(0.0, 35.0), spin=(-150.0, 150.0), pitch=(-90.0, 90.0), roll=(-90.0, 90.0),
              aoa=(-90.0, 90.0), height=(0.0, 3.0))


def random_releases(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return release_states(speed=rng.uniform(5, 25, n), spin=rng.uniform(-80, 80, n),
                          pitch=rng.uniform(-10, 30, n), roll=rng.uniform(-30, 30, n),
                          aoa=rng.uniform(-5, 20, n), height=rng.uniform(0.5, 2, n))


def test_frames_round_trip(f2302):
    y = thesis_to_public(f2302)
    back = public_to_thesis(y)
    np.testing.assert_allclose(back[:11], f2302[:11], atol=1e-12)
    assert np.angle(np.exp(1j * (back[11] - f2302[11]))) == pytest.approx(0.0, abs=1e-12)
    # P = diag(1, -1, -1): positions and velocities flip y and z
    np.testing.assert_allclose(y[:6], f2302[:6] * [1, -1, -1, 1, -1, -1])


def test_release_states_closed_form_equals_the_thesis_route():
    """release_states builds quaternions in closed form; the reference goes through the thesis's x0 set
    (App. A) and the one thesis->public conversion, then turns the throw about z by matrices."""
    from frisbee_gym.physics.frames import matrix_to_quat, quat_to_matrix, rot_z

    rng = np.random.default_rng(0)
    n = 2000
    v, w, pit, rol, aoa = (rng.uniform(0, 30, n), rng.uniform(-150, 150, n), rng.uniform(-90, 90, n),
                           rng.uniform(-180, 180, n), rng.uniform(-90, 90, n))
    h, dirn = rng.uniform(0, 3, n), rng.uniform(-180, 180, n)
    th = np.radians(pit)
    s = np.zeros((n, 12))
    s[:, 2] = -h
    s[:, 3] = v * np.cos(th - np.radians(aoa))
    s[:, 5] = -v * np.sin(th - np.radians(aoa))
    s[:, 6] = np.radians(rol)
    s[:, 7] = th
    s[:, 10] = w
    ref = thesis_to_public(s)
    np.testing.assert_allclose(release_states(v, w, pit, rol, aoa, h), ref, atol=1e-13)
    Rz = rot_z(np.radians(dirn))
    for k in (0, 3, 10):
        ref[:, k:k + 3] = np.einsum("nij,nj->ni", Rz, ref[:, k:k + 3])
    ref[:, 6:10] = matrix_to_quat(Rz @ quat_to_matrix(ref[:, 6:10]))
    np.testing.assert_allclose(release_states(v, w, pit, rol, aoa, h, dirn), ref, atol=1e-13)


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_two_formulations_agree(model, f2302):
    """The appendix's Euler-angle equations and the quaternion form give the same trajectory (1e-6 m)."""
    kw = dict(model=model, t_end=1.46, ground=False, dt_out=0.01, rtol=1e-11, atol=1e-12)
    a = simulate(thesis_to_public(f2302), formulation="euler", **kw)
    b = simulate(thesis_to_public(f2302), formulation="quaternion", **kw)
    assert np.abs(a.position - b.position).max() < 1e-6
    np.testing.assert_allclose(a.thesis_state[:, 6:11], b.thesis_state[:, 6:11], atol=1e-6)
    Y = random_releases(16, seed=3)
    ea = simulate_batch(Y, formulation="euler", model=model, rtol=1e-11, atol=1e-12)
    qa = simulate_batch(Y, formulation="quaternion", model=model, rtol=1e-11, atol=1e-12)
    assert np.abs(ea.final_state[:, :3] - qa.final_state[:, :3]).max() < 1e-6


@pytest.mark.parametrize("model", ["potts-crowther", "hummel-long"])
def test_convergence_landing_point(model):
    """Halving the step (rtol / 2^5 for a 5th-order method) moves the landing point by < 1 mm."""
    Y = random_releases(64, seed=1)
    a = simulate_batch(Y, model=model)
    b = simulate_batch(Y, model=model, rtol=1e-7 / 32, atol=1e-8 / 32)
    assert np.median(b.n_steps) > 1.7 * np.median(a.n_steps)
    d = np.linalg.norm(a.final_state[:, :2] - b.final_state[:, :2], axis=1)
    assert d.max() < 1e-3


def test_batch_equals_one_by_one():
    Y = random_releases(40, seed=2)
    wind = np.random.default_rng(5).normal(0, 2, (40, 3))
    par = simulate_batch(Y, wind=wind, t_eval=np.linspace(0, 2, 9), parallel=True)
    for i in range(0, 40, 7):
        one = simulate_batch(Y[i], wind=wind[i], t_eval=np.linspace(0, 2, 9), parallel=False)
        assert np.array_equal(one.final_state[0], par.final_state[i])
        assert np.array_equal(one.states[0], par.states[i])
        assert one.flight_time_s[0] == par.flight_time_s[i]
    r = simulate(Y[3], air=Air(wind=tuple(wind[3])), t_eval=np.linspace(0, 2, 9))
    assert r.range_m == par.range_m[3]


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_mechanical_energy_never_increases_without_wind(model):
    """App. A's 'mechenrgy' m(v^2/2 + g z) only falls: lift is normal to v, drag opposes it (CD > 0)."""
    Y = random_releases(24, seed=4)
    t = np.linspace(0, 8, 801)
    b = simulate_batch(Y, model=model, t_eval=t)
    s = b.states
    E = 0.5 * np.sum(s[:, :, 3:6] ** 2, axis=2) + 9.7935 * s[:, :, 2]
    assert np.all(np.diff(E, axis=1) <= 1e-9)


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_mirror_symmetry(model):
    """Mirroring a throw in the vertical x-z plane (spin, roll -> -spin, -roll) mirrors its flight: y -> -y."""
    a = simulate(Release(14.0, 50.0, 11.0, 8.0, 5.0, 1.0), model=model)
    b = simulate(Release(14.0, -50.0, 11.0, -8.0, 5.0, 1.0), model=model)
    assert b.range_m == pytest.approx(a.range_m, abs=1e-9)
    assert b.lateral_m == pytest.approx(-a.lateral_m, abs=1e-9)


def test_wind_is_galilean():
    """In a uniform wind W the flight equals the still-air flight of v0 - W, carried along by W t."""
    W = np.array([3.0, -2.0, 0.5])
    y0 = release_states(14.0, 50.0, 11.0, 3.0, 5.0, 1.0)[0]
    y_still = y0.copy()
    y_still[3:6] -= W
    t = np.linspace(0, 2.5, 11)
    a = simulate_batch(y0, air=Air(wind=tuple(W)), t_eval=t, ground=False, rtol=1e-11, atol=1e-12)
    b = simulate_batch(y_still, t_eval=t, ground=False, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(a.states[0, :, :3], b.states[0, :, :3] + W * t[:, None], atol=1e-7)


@pytest.mark.parametrize("model", MODEL_NAMES)
@pytest.mark.parametrize(
    "release",
    [
        Release(speed=15.0, spin=50.0, pitch=90.0, roll=0.0, aoa=0.0, height=1.0),  # vertical throw
        Release(speed=0.0, spin=50.0, pitch=0.0, roll=0.0, aoa=0.0, height=2.0),  # dropped flat
        Release(speed=0.0, spin=0.0, pitch=0.0, roll=0.0, aoa=0.0, height=2.0),  # dropped, no spin
        Release(speed=14.0, spin=0.0, pitch=11.0, roll=0.0, aoa=5.0, height=1.0),  # zero spin
        Release(speed=10.0, spin=50.0, pitch=-90.0, roll=0.0, aoa=0.0, height=3.0),  # straight down
        Release(speed=10.0, spin=30.0, pitch=90.0, roll=0.0, aoa=90.0, height=1.0),  # flat, straight up
    ],
)
@pytest.mark.parametrize("method,rtol", [("dp5", 1e-7), ("ark3", 3e-3)])
def test_finite_in_every_attitude(model, release, method, rtol):
    r = simulate(release, model=model, t_end=30.0, method=method, rtol=rtol, atol=rtol / 10)
    assert r.landed
    assert np.all(np.isfinite(r.state)) and np.all(np.isfinite(r.alpha))
    assert np.all(np.isfinite(r.thesis_state[:, :6]))


@pytest.mark.parametrize("method", ["dp5", "ark3"])
def test_tumbling_through_pitch_90(method):
    """A disc tumbling end over end passes theta = 90 deg (edge-on), where the Euler form is singular."""
    y0 = release_states(12.0, 5.0, 60.0, 0.0, 0.0, 2.0)[0]
    y0[10:13] += [0.0, -60.0, 0.0]  # pitch-up tumble (public -y is thesis +y)
    r = simulate(y0, t_end=10.0, dt_out=1e-3, method=method)
    assert r.landed
    assert np.all(np.isfinite(r.state))
    n_z = normal_up(r.state)[:, 2]
    assert n_z.min() < -0.5  # it turned past vertical, upside down
    with pytest.raises(ValueError, match="singular"):
        simulate(release_states(12.0, 5.0, 90.0, 0.0, 0.0, 2.0)[0], formulation="euler")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    speed=st.floats(*RANGES["speed"]), spin=st.floats(*RANGES["spin"]), pitch=st.floats(*RANGES["pitch"]),
    roll=st.floats(*RANGES["roll"]), aoa=st.floats(*RANGES["aoa"]), height=st.floats(*RANGES["height"]),
    model=st.sampled_from(MODEL_NAMES),
    wind=st.tuples(*(st.floats(-10, 10),) * 3),
    method=st.sampled_from([("dp5", 1e-7), ("ark3", 3e-3)]),
)
def test_fuzz_no_nan_or_inf(speed, spin, pitch, roll, aoa, height, model, wind, method):
    y0 = release_states(speed, spin, pitch, roll, aoa, height)
    b = simulate_batch(y0, model=model, wind=np.array(wind), t_end=20.0, t_eval=np.linspace(0, 20, 21),
                       method=method[0], rtol=method[1], atol=method[1] / 10)
    assert np.all(np.isfinite(b.final_state))
    assert np.all(np.isfinite(b.states))
    assert not b.failed[0]
    assert b.landed[0] or b.flight_time_s[0] == pytest.approx(20.0)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="speed"):
        Release(speed=-1.0, spin=50, pitch=11, roll=0, aoa=5)
    with pytest.raises(ValueError, match="spin"):
        Release(speed=14.0, spin=float("nan"), pitch=11, roll=0, aoa=5)
    with pytest.raises(ValueError, match="initial state 1"):
        simulate_batch(np.vstack([release_states(14, 50, 11, 0, 5), np.full((1, 13), np.nan)]))
    with pytest.raises(ValueError, match="below the ground"):
        y = release_states(14, 50, 11, 0, 5)[0]
        y[2] = -1
        simulate(y)
    with pytest.raises(ValueError, match="unknown model"):
        simulate(Release(14, 50, 11, 0, 5), model="nope")
    P = param_matrix()
    P[0, 0] = np.nan
    with pytest.raises(ValueError, match="column 0"):
        simulate(Release(14, 50, 11, 0, 5), params=P)
    with pytest.raises(ValueError, match="wind"):
        Air(wind=(1.0, float("inf"), 0.0))


@pytest.mark.parametrize("method", ["dp5", "ark3"])
def test_extra_force_terms_act_only_when_set(method):
    """The kernels skip the 24 extra-force terms unless some row sets one (kind flag KIND_EXTRA): a
    constant side-force coefficient must move the landing sideways, by the same amount whether it is
    set on every row or on one row of a batch, and zeros must leave the flight bit for bit unchanged."""
    from frisbee_gym.physics import PARAM_INDEX

    Y = release_states(14.0, 50.0, 11.0, 0.0, 5.0, 1.0)
    P = param_matrix("hummel-long")
    kw = dict(model="hummel-long", method=method, rtol=1e-6, atol=1e-7)
    base = simulate_batch(Y, params=P, **kw)
    P_side = P.copy()
    P_side[0, PARAM_INDEX["x_S_1"]] = 0.05  # side force 0.05 q A towards e_S (left of the path)
    side = simulate_batch(Y, params=P_side, **kw)
    assert side.final_state[0, 1] - base.final_state[0, 1] > 0.5
    both = simulate_batch(np.vstack([Y, Y]), params=np.vstack([P, P_side]), parallel=False, **kw)
    assert np.array_equal(both.final_state[0], base.final_state[0])
    assert np.array_equal(both.final_state[1], side.final_state[0])
