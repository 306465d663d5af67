"""The native FrisbeeThrow vector env: equal to single envs with the same seeds, autoreset contracts."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import frisbee_gym  # noqa: F401
from frisbee_gym.envs.frisbee_throw import FrisbeeThrowEnv
from frisbee_gym.envs.vector import FrisbeeThrowVectorEnv

NOISY = dict(reward="target", wind="random", release_noise=(0.5, 2.0, 1.0, 1.0, 1.0))


def test_make_vec_uses_the_native_vector_env():
    venv = gym.make_vec("frisbee_gym:FrisbeeThrow-v0", num_envs=1024)
    assert isinstance(venv, FrisbeeThrowVectorEnv) and venv.num_envs == 1024
    assert venv.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert venv.action_space.shape == (1024, 5) and venv.observation_space.shape == (1024, 1)


def test_1024_throws_equal_1024_single_envs_with_the_same_seeds():
    n = 1024
    venv = gym.make_vec("FrisbeeThrow-v0", num_envs=n, **NOISY)
    actions = np.random.default_rng(0).uniform(-1, 1, (n, 5)).astype(np.float32)
    obs, _ = venv.reset(seed=100)
    obs2, rewards, terminated, truncated, info = venv.step(actions)
    assert terminated.all() and not truncated.any()
    final = info["final_info"]
    for i in range(n):
        env = FrisbeeThrowEnv(**NOISY)
        o, _ = env.reset(seed=100 + i)
        assert np.array_equal(o, obs[i])
        o_end, r, _, _, inf = env.step(actions[i])
        assert r == rewards[i]
        assert np.array_equal(o_end, info["final_obs"][i])
        for k, v in inf.items():
            assert final[k][i] == v, k
        o_next, _ = env.reset()  # SAME_STEP: the next episode's observation, from the same stream
        assert np.array_equal(o_next, obs2[i])


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
def test_matches_sync_vector_env_over_several_steps(mode):
    n, steps = 6, 4
    native = FrisbeeThrowVectorEnv(n, autoreset_mode=mode, **NOISY)
    sync = SyncVectorEnv([lambda: FrisbeeThrowEnv(**NOISY) for _ in range(n)], autoreset_mode=mode)
    rng = np.random.default_rng(1)
    o1, i1 = native.reset(seed=7)
    o2, i2 = sync.reset(seed=7)
    assert np.array_equal(o1, o2)
    assert np.array_equal(i1["target_x"], i2["target_x"])
    for _ in range(steps):
        a = rng.uniform(-1, 1, (n, 5)).astype(np.float32)
        r1, r2 = native.step(a), sync.step(a)
        for x, y in zip(r1[:4], r2[:4], strict=True):
            assert np.array_equal(x, y)
        if mode == AutoresetMode.SAME_STEP:
            for k in ("reward_miss", "hit", "range_m", "release_speed"):
                assert np.array_equal(r1[4]["final_info"][k], r2[4]["final_info"][k]), k
        else:
            for k in ("range_m", "target_x"):
                if k in r2[4]:
                    mask = r2[4]["_" + k]
                    assert np.array_equal(r1[4]["_" + k], mask), k
                    assert np.array_equal(r1[4][k][mask], r2[4][k][mask]), k


def test_next_step_mode_spends_every_other_step_on_the_reset():
    venv = FrisbeeThrowVectorEnv(3, autoreset_mode="NextStep")
    venv.reset(seed=0)
    a = np.zeros((3, 5))
    _, r, term, _, _ = venv.step(a)
    assert term.all() and np.all(r > 0)
    _, r, term, _, _ = venv.step(a)
    assert not term.any() and np.all(r == 0)


def test_disabled_mode_needs_an_explicit_reset():
    venv = FrisbeeThrowVectorEnv(2, autoreset_mode=AutoresetMode.DISABLED)
    venv.reset(seed=0)
    venv.step(np.zeros((2, 5)))
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 5)))
    venv.reset(options={"reset_mask": np.array([True, True])})
    _, r, term, _, _ = venv.step(np.zeros((2, 5)))
    assert term.all()


def test_vector_env_rejects_nan_actions_and_a_missing_reset():
    venv = FrisbeeThrowVectorEnv(2)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 5)))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        venv.step(np.array([[0, 0, 0, 0, 0], [0, np.nan, 0, 0, 0]]))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 5)))
