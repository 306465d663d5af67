"""ArmThrow-v0: env checkers, determinism, finiteness, reward parts, the hand-crafted throw."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

import frisbee_gym  # noqa: F401  (registers the envs)
from agents.arm import ArmHandcrafted
from frisbee_gym.envs.arm_throw import ArmThrowEnv


def _episode(env, policy, seed):
    obs, _ = env.reset(seed=seed)
    total = 0.0
    out = []
    for _ in range(env.unwrapped.max_steps + 1):
        a = policy(obs)
        obs, r, term, trunc, info = env.step(a)
        assert np.all(np.isfinite(obs)) and math.isfinite(r)
        assert env.observation_space.contains(obs)
        parts = sum(v for k, v in info.items() if k.startswith("reward_"))
        assert parts == r  # exactly: the reward is the sum of its parts
        total += r
        out.append((obs.copy(), r))
        if term or trunc:
            return total, info, out
    raise AssertionError("episode did not end")


def test_gymnasium_env_checker_with_warnings_as_errors():
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(ArmThrowEnv(), skip_render_check=True)
        check_env(ArmThrowEnv(reward="target"), skip_render_check=True)


def test_sb3_env_checker_with_warnings_as_errors():
    check_env = pytest.importorskip("stable_baselines3.common.env_checker").check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(ArmThrowEnv(), warn=True)


def test_make_and_same_seed_same_result():
    env1 = gym.make("frisbee_gym:ArmThrow-v0")
    env2 = gym.make("ArmThrow-v0")
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (200, 7)).astype(np.float32)
    actions[:, 6] = -1.0
    actions[60, 6] = 1.0
    it1, it2 = iter(actions), iter(actions)
    r1 = _episode(env1, lambda o: next(it1), seed=7)
    r2 = _episode(env2, lambda o: next(it2), seed=7)
    assert r1[0] == r2[0]
    for (o1, _), (o2, _) in zip(r1[2], r2[2], strict=True):
        assert np.array_equal(o1, o2)
    o_a, _ = env1.reset(seed=1)
    o_b, _ = env1.reset(seed=2)
    assert not np.array_equal(o_a, o_b)  # the start is randomised


def test_finite_for_any_action_and_failures_are_penalised():
    env = ArmThrowEnv()
    for bad in (np.full(7, np.nan), np.full(7, 1e30), np.r_[np.full(6, -1e30), -1.0]):
        _episode(env, lambda o, bad=bad: bad, seed=0)  # finite obs and rewards checked inside
    rng = np.random.default_rng(1)
    for seed in range(2):
        _, info, _ = _episode(env, lambda o: np.r_[rng.choice([-1.0, 1.0], 6), -1.0], seed=seed)
        assert "failure" in info and info["reward_fail"] == -env.fail_penalty


def test_no_release_ends_as_failure_at_t_max():
    env = ArmThrowEnv()
    hc = ArmHandcrafted(env, release_time=10.0)  # never releases
    _, info, steps = _episode(env, lambda o: hc.predict(o)[0], seed=0)
    assert info["failure"] in ("no release by t_max", "joint out of range", "elbow hyperextension")
    assert len(steps) <= env.max_steps


def test_handcrafted_throw_releases_at_zero_and_flies():
    env = gym.make("ArmThrow-v0")
    hc = ArmHandcrafted(env)
    _, info, steps = _episode(env, lambda o: hc.predict(o)[0], seed=0)
    assert info.get("released") and "failure" not in info
    assert info["release_t"] == pytest.approx(0.0, abs=1e-9)
    assert len(steps) == round(-env.unwrapped.t0 / env.unwrapped.dt) + 1
    # the measured throw was built to fly downrange, level, at alpha 7.5 deg (params.GRIP_TILT)
    assert abs(info["release_direction"]) < 3.0
    assert abs(info["release_roll"]) < 3.0
    assert 2.5 < info["release_alpha"] < 12.5
    assert info["release_speed"] > 7.0 and info["release_spin"] > 15.0
    assert info["reward_distance"] > 10.0


def test_target_mode_rewards():
    env = ArmThrowEnv(reward="target")
    hc = ArmHandcrafted(env)
    r, info, _ = _episode(env, lambda o: hc.predict(o)[0], seed=3)
    assert 15 <= info["target_x"] <= 45 and -8 <= info["target_y"] <= 8
    assert info["reward_miss"] == pytest.approx(-info["miss_distance"])


def test_render_rgb_array():
    env = ArmThrowEnv(render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.std() > 1.0  # something is drawn


def test_bad_arguments():
    with pytest.raises(ValueError, match="dt"):
        ArmThrowEnv(dt=0.01)
    with pytest.raises(ValueError, match="torque_limits"):
        ArmThrowEnv(torque_limits=(1, 2, 3))
    with pytest.raises(ValueError, match="reward"):
        ArmThrowEnv(reward="far")
    with pytest.raises(ValueError, match="action must have 7"):
        e = ArmThrowEnv()
        e.reset(seed=0)
        e.step(np.zeros(3))


def test_release_alpha_range_guard():
    """With release_alpha_range_deg set, a release outside it fails (penalty, no flight); the
    hand-crafted throw (alpha 2.5-12.5 deg) passes a (-10, 30) guard and fails a (20, 30) one."""
    for rng, ok in (((-10.0, 30.0), True), ((20.0, 30.0), False)):
        env = ArmThrowEnv(release_alpha_range_deg=rng)
        hc = ArmHandcrafted(env)
        r, info, _ = _episode(env, lambda o, hc=hc: hc.predict(o)[0], seed=0)
        if ok:
            assert "failure" not in info and info["reward_distance"] > 10.0
        else:
            assert "alpha" in info["failure"] and info["reward_fail"] == -env.fail_penalty
            assert "reward_distance" not in info or info["reward_distance"] == 0.0
    with pytest.raises(ValueError, match="release_alpha_range_deg"):
        ArmThrowEnv(release_alpha_range_deg=(30.0, -10.0))


def test_start_state_is_the_reference_plus_numpys_uniform_draws():
    """reset draws q then u as two ``np_random.uniform(-noise, noise, 6)`` calls would (it makes the 12
    draws in one call, for speed), so a seed's start state is the documented one. The observed joint
    angles and rates are those draws rounded to float32, the observation's precision, exactly."""
    env = ArmThrowEnv()
    ref = env.reference(env.t0)
    for seed in range(50):
        obs, _ = env.reset(seed=seed)
        g = np.random.Generator(np.random.PCG64(seed))  # gymnasium.utils.seeding.np_random(seed)
        q = ref[:, 0] + g.uniform(-env.start_noise, env.start_noise, 6)
        u = ref[:, 1] + g.uniform(-env.start_rate_noise, env.start_rate_noise, 6)
        assert np.array_equal(obs[:12], np.concatenate([q, u]).astype(np.float32))


def test_release_observation_is_the_released_state():
    """A release step leaves the arm as it was: it returns the observation of the state it released from
    (the one the step before returned), with the potential entry 0 (Phi of the end of the episode)."""
    env = ArmThrowEnv(observe_potential=True)
    rng = np.random.default_rng(2)
    for n_control in (0, 1, 5):
        before, _ = env.reset(seed=n_control)
        for _ in range(n_control):
            before = env.step(np.append(rng.uniform(-0.2, 0.2, 6), -1.0).astype(np.float32))[0]
        obs, _, term, _, info = env.step(np.array([0, 0, 0, 0, 0, 0, 1.0], np.float32))
        assert term and info["released"]
        assert np.array_equal(obs[:-1], before[:-1]) and obs[-1] == 0.0
