"""FrisbeeThrow-v0: the Gymnasium/SB3 contract, the release mapping, and physics through the env."""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import frisbee_gym  # noqa: F401  (registers the envs)
from frisbee_gym.envs.frisbee_throw import COMMON_THROW, FrisbeeThrowEnv, ThrowTask
from frisbee_gym.envs.info_keys import DEPRECATED_INFO_KEYS

CONFIGS = {
    "distance": dict(reward="distance"),
    "target": dict(reward="target"),
    "distance-random-wind": dict(reward="distance", wind="random"),
    "target-fixed-wind-noise": dict(
        reward="target", wind=(2.0, -1.0, 0.0), release_noise=(0.5, 2.0, 1.0, 1.0, 1.0)
    ),
}


def release_action(env, release) -> np.ndarray:
    return env.unwrapped.task.release_to_action(release).astype(np.float32)


def test_registered_under_both_ids():
    for env_id in ("frisbee_gym:FrisbeeThrow-v0", "FrisbeeThrow-v0"):
        env = gym.make(env_id)
        assert isinstance(env.unwrapped, FrisbeeThrowEnv)
        env.close()


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_gymnasium_and_sb3_checkers_pass_with_warnings_as_errors(name):
    from gymnasium.utils.env_checker import check_env as gym_check_env

    sb3_check_env = pytest.importorskip("stable_baselines3.common.env_checker").check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(FrisbeeThrowEnv(**CONFIGS[name]), skip_render_check=True)
        sb3_check_env(FrisbeeThrowEnv(**CONFIGS[name]), warn=True)


def test_common_throw_matches_the_thesis():
    """Sec. 2.4.3 / Fig. 2-9 (P&C tables, 1 m release): ~25 m, ~3.5 s, peak 2.55 m; read as +-10 %."""
    env = gym.make("FrisbeeThrow-v0")
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(release_action(env, COMMON_THROW))
    assert terminated is True and truncated is False
    assert [info[f"release_{k}"] for k in ("speed", "spin", "pitch", "roll", "aoa")] == pytest.approx(
        COMMON_THROW
    )
    assert reward == info["reward_distance"] == info["range_m"]
    assert reward == pytest.approx(25.0, rel=0.10)
    assert info["flight_time_s"] == pytest.approx(3.5, rel=0.10)
    assert info["peak_height"] == pytest.approx(2.55, rel=0.10)
    # "ends near 1/3 of its speed" (Sec. 2.4.3): generous band, the text gives no digits
    assert 0.2 * 14.0 < info["landing_speed"] < 0.5 * 14.0
    assert info["landed"] is True


def test_deprecated_info_keys_alias_the_new_ones_and_are_documented():
    """One release of grace: each old landing key holds the new key's value in the single and the vector
    env's info, and docs/envs.md lists it in its deprecation table."""
    env = FrisbeeThrowEnv(reward="target")
    env.reset(seed=0)
    info = env.step(release_action(env, COMMON_THROW))[4]
    venv = gym.make_vec("FrisbeeThrow-v0", num_envs=3, reward="target")
    venv.reset(seed=0)
    final = venv.step(np.zeros((3, 5), np.float32))[4]["final_info"]
    doc = (Path(__file__).resolve().parents[1] / "docs" / "envs.md").read_text()
    assert set(DEPRECATED_INFO_KEYS) == {"landing_x", "landing_y", "flight_time"}
    for old, new in DEPRECATED_INFO_KEYS.items():
        assert info[old] == info[new] and np.isfinite(info[new])
        assert np.array_equal(final[old], final[new])
        assert f"| `{old}` | `{new}` |" in doc, old


def test_action_box_maps_linearly_onto_the_documented_ranges():
    env = FrisbeeThrowEnv(speed_range=(8.0, 20.0), spin_range=(20.0, 60.0))
    cfg = env.task
    lo, hi = cfg.action_to_release(-np.ones((1, 5)))[0], cfg.action_to_release(np.ones((1, 5)))[0]
    assert lo.tolist() == [8.0, 20.0, -10.0, -30.0, -10.0]
    assert hi.tolist() == [20.0, 60.0, 30.0, 30.0, 20.0]
    mid = cfg.action_to_release(np.zeros((1, 5)))[0]
    assert mid == pytest.approx((lo + hi) / 2)
    rel = np.array([14.0, 50.0, 11.0, 0.0, 5.0])
    assert cfg.action_to_release(cfg.release_to_action(rel)[None])[0] == pytest.approx(rel)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.ones(5, np.float32))
    assert info["release_speed"] == 20.0 and info["release_aoa"] == 20.0


def test_galilean_invariance_of_a_horizontal_headwind():
    """A level release (pitch = aoa, velocity horizontal along x) at speed s in a wind (w, 0, 0) flies,
    relative to the air, exactly like speed s - w in still air: same time, same lateral, x shifted by w T."""
    s, w = 14.0, 3.0
    still = FrisbeeThrowEnv()
    windy = FrisbeeThrowEnv(wind=(w, 0.0, 0.0))
    still.reset(seed=0)
    windy.reset(seed=0)
    _, _, _, _, a = still.step(still.task.release_to_action([s - w, 50.0, 5.0, 3.0, 5.0]))
    _, _, _, _, b = windy.step(windy.task.release_to_action([s, 50.0, 5.0, 3.0, 5.0]))
    assert b["flight_time_s"] == pytest.approx(a["flight_time_s"], abs=1e-5)
    assert b["lateral_m"] == pytest.approx(a["lateral_m"], abs=1e-4)
    assert b["range_m"] == pytest.approx(a["range_m"] + w * a["flight_time_s"], abs=1e-4)
    # and the wind is felt: the same release lands elsewhere in still air
    assert (
        abs(b["range_m"] - (still.step(still.task.release_to_action([s, 50, 5, 3, 5]))[4]["range_m"]))
        > 1.0
    )


def test_target_reward_parts_hit_and_miss():
    env = FrisbeeThrowEnv()
    env.reset(seed=0)
    a = env.task.release_to_action(COMMON_THROW)
    land = env.step(a)[4]
    x, y = land["range_m"], land["lateral_m"]
    # a target exactly where the common throw lands: miss 0, a hit, reward = the bonus
    tenv = FrisbeeThrowEnv(reward="target", target_x_range=(x, x), target_y_range=(y, y), hit_bonus=7.0)
    obs, info0 = tenv.reset(seed=3)
    assert info0["target_x"] == x and info0["target_y"] == y
    _, reward, _, _, info = tenv.step(a)
    assert info["miss_distance"] == pytest.approx(0.0, abs=1e-9)
    assert info["hit"] is True and reward == pytest.approx(7.0, abs=1e-8)
    # 10 m further: miss 10 m, no bonus
    fenv = FrisbeeThrowEnv(
        reward="target", target_x_range=(x + 10, x + 10), target_y_range=(y, y), miss_weight=0.5
    )
    fenv.reset(seed=3)
    _, reward, _, _, info = fenv.step(a)
    assert info["hit"] is False and info["reward_hit"] == 0.0
    assert reward == pytest.approx(-5.0, abs=1e-8)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_types_and_reward_parts_sum_exactly(name):
    env = gym.make("FrisbeeThrow-v0", **CONFIGS[name])
    obs, _ = env.reset(seed=1)
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert terminated and not truncated
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    parts = [v for k, v in info.items() if k.startswith("reward_")]
    assert parts and sum(parts) == reward
    if "target" in name:
        assert isinstance(info["hit"], bool)
        assert info["miss_distance"] >= 0.0


def test_same_seed_same_result_and_seeds_differ():
    kw = CONFIGS["target-fixed-wind-noise"] | {"wind": "random"}

    def episode(seed):
        env = FrisbeeThrowEnv(**kw)
        obs, _ = env.reset(seed=seed)
        out = env.step(np.full(5, 0.2, np.float32))
        obs2, _ = env.reset()  # continues the seeded stream
        return obs, out[1], out[4], obs2

    a, b, c = episode(5), episode(5), episode(6)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1] and a[2] == b[2] and np.array_equal(a[3], b[3])
    assert not np.array_equal(a[0], c[0]) and a[1] != c[1]


def test_release_noise_is_gaussian_with_the_given_std_and_clipped():
    env = FrisbeeThrowEnv(release_noise=(1.0, 0.0, 0.0, 0.0, 2.0))
    env.reset(seed=0)
    rel = env.task.action_to_release(np.zeros((1, 5)))[0]
    z = np.array([env.task.draw_noise(env.np_random) for _ in range(4000)])
    flown = env.task.apply_noise(np.tile(rel, (4000, 1)), z)
    assert np.std(flown[:, 0]) == pytest.approx(1.0, rel=0.05)  # 4000 draws: sampling error ~1.1 %
    assert np.std(flown[:, 4]) == pytest.approx(2.0, rel=0.05)
    assert np.all(flown[:, 1:4] == rel[1:4])
    task = env.task
    edge = task.apply_noise(task.action_to_release(np.ones((1, 5))), np.full((1, 5), 3.0))
    top = [hi for _, hi in (task.speed_range, task.spin_range, task.pitch_range, task.roll_range, task.aoa_range)]
    assert np.all(edge <= top)


def test_targets_follow_the_documented_distribution():
    env = FrisbeeThrowEnv(reward="target", target_x_range=(20.0, 30.0), target_y_range=(-4.0, 4.0))
    env.reset(seed=0)
    t = np.array([env.task.draw_episode(env.np_random)[0] for _ in range(3000)])
    assert t[:, 0].min() >= 20 and t[:, 0].max() <= 30 and t[:, 1].min() >= -4 and t[:, 1].max() <= 4
    assert t.mean(axis=0) == pytest.approx([25.0, 0.0], abs=0.25)  # uniform: std of the mean 0.05, 0.04 m
    from agents.baselines import decode_observation

    obs = env.task.observe(t[:5], np.zeros((5, 3)))
    assert decode_observation(env.task, obs)[0] == pytest.approx(t[:5], abs=1e-5)


def test_random_wind_is_horizontal_and_in_range():
    env = FrisbeeThrowEnv(wind="random", wind_speed_range=(1.0, 4.0))
    env.reset(seed=0)
    w = np.array([env.task.draw_episode(env.np_random)[1] for _ in range(500)])
    speed = np.hypot(w[:, 0], w[:, 1])
    assert np.all(w[:, 2] == 0) and speed.min() >= 1.0 and speed.max() <= 4.0
    obs, info = env.reset(seed=2)
    assert obs[1:] * env.task.wind_scale == pytest.approx([info["wind_x"], info["wind_y"], 0.0], abs=1e-5)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0, width=32), min_size=5, max_size=5))
def test_any_action_in_the_box_gives_finite_results(action):
    env = FrisbeeThrowEnv(reward="target", wind=(3.0, 2.0, 0.0))
    env.reset(seed=0)
    obs, reward, _, _, info = env.step(np.array(action, np.float32))
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert all(np.isfinite(v) for v in info.values())


def test_box_corners_give_finite_results():
    corners = np.array(np.meshgrid(*[[-1.0, 1.0]] * 5)).reshape(5, -1).T
    cfg = ThrowTask(reward="distance")
    release = cfg.action_to_release(corners)
    reward, info = cfg.outcome(
        cfg.fly(release, np.zeros((32, 3))), release, np.zeros((32, 2)), np.zeros((32, 3))
    )
    assert np.all(np.isfinite(reward)) and np.all(info["landed"])


def test_bad_actions_and_kwargs_raise_clear_errors():
    env = gym.make("FrisbeeThrow-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.unwrapped.step(np.array([0, np.nan, 0, 0, 0], np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.unwrapped.step(np.zeros(4, np.float32))
    # finite actions outside the box are clipped (documented)
    a = env.unwrapped.step(np.full(5, 3.0, np.float32))[4]
    b = env.unwrapped.step(np.ones(5, np.float32))[4]
    assert a == b
    for bad in (
        dict(reward="height"),
        dict(speed_range=(10.0, 5.0)),
        dict(speed_range=(0.0, 5.0)),
        dict(release_noise=(1.0, 2.0)),
        dict(release_noise=(-1.0, 0, 0, 0, 0)),
        dict(wind="gusty"),
        dict(wind=(1.0, np.nan, 0.0)),
        dict(model="no-such-model"),
        dict(hit_radius=float("nan")),
    ):
        with pytest.raises(ValueError):
            FrisbeeThrowEnv(**bad)


def test_env_pickles_and_runs_in_subproc_vec_env():
    env = FrisbeeThrowEnv(reward="target", wind="random")
    env.reset(seed=4)
    clone = pickle.loads(pickle.dumps(env))
    a = np.full(5, 0.1, np.float32)
    assert clone.step(a)[1] == env.step(a)[1]

    SubprocVecEnv = pytest.importorskip("stable_baselines3.common.vec_env").SubprocVecEnv

    venv = SubprocVecEnv([lambda: FrisbeeThrowEnv(reward="target") for _ in range(2)])
    try:
        venv.seed(0)
        obs = venv.reset()
        obs2, rewards, dones, infos = venv.step(np.zeros((2, 5), np.float32))
        assert obs.shape == (2, 3) and dones.all() and np.all(np.isfinite(rewards))
        assert "terminal_observation" in infos[0]
    finally:
        venv.close()


def test_rgb_array_render_shows_the_flight():
    env = gym.make("FrisbeeThrow-v0", render_mode="rgb_array", reward="target", wind=(1.0, 1.0, 0.0))
    assert env.metadata["render_fps"] > 0 and set(env.metadata["render_modes"]) == {"human", "rgb_array"}
    env.reset(seed=0)
    blank = env.render()
    env.step(release_action(env, COMMON_THROW))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert blank.shape == frame.shape and not np.array_equal(blank, frame)  # the track is drawn
    env.close()


def test_default_integrator_accuracy_matches_docs():
    """docs/envs.md: the env's default integrator (ark3, rtol 3e-3) lands within 2 cm of the converged
    flight for 99 % of uniformly random actions (0.6 mm median). Checked on 400 actions against an
    rtol 1e-10 DP5 solution, with a little headroom for the smaller sample: median < 1.5 mm, p99 < 3 cm."""
    from frisbee_gym.physics import simulate_batch

    cfg = ThrowTask()
    rng = np.random.default_rng(7)
    release = cfg.action_to_release(rng.uniform(-1, 1, (400, 5)))
    winds = np.zeros((400, 3))
    fast = cfg.fly(release, winds)
    ref = simulate_batch(cfg.initial_states(release), rtol=1e-10, atol=1e-11)
    err = np.linalg.norm(fast.final_state[:, :2] - ref.final_state[:, :2], axis=1)
    assert np.median(err) < 1.5e-3
    assert np.quantile(err, 0.99) < 0.03
    assert fast.n_rhs.mean() < 250  # the point of the setting: DP5 needs ~500 for similar accuracy
