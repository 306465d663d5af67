"""train.py and the agents: tiny smoke runs (the real training runs are train.py's, see docs/results.md)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3", reason="train.py and agents/sb3.py need the 'rl' extra")

import frisbee_gym  # noqa: E402, F401
from agents.baselines import HandcraftedThrow, OracleAgent, RandomAgent  # noqa: E402
from agents.sb3 import evaluate, train  # noqa: E402
from frisbee_gym.envs.frisbee_throw import COMMON_THROW, FrisbeeThrowEnv, ThrowTask  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import train as train_script  # noqa: E402


def test_handcrafted_is_the_thesis_common_throw():
    cfg = ThrowTask()
    a, _ = HandcraftedThrow(cfg).predict(np.ones((3, 1), np.float32))
    assert cfg.action_to_release(a) == pytest.approx(np.tile(COMMON_THROW, (3, 1)), abs=1e-5)
    ev = evaluate(HandcraftedThrow(cfg), n_episodes=5)
    env = FrisbeeThrowEnv()
    env.reset(seed=0)
    single = env.step(a[0])[1]
    assert ev.std_reward == pytest.approx(0.0, abs=1e-12) and ev.mean_reward == pytest.approx(
        single, abs=1e-4
    )


def test_handcrafted_target_speed_scales_with_the_target_distance():
    cfg = ThrowTask(reward="target")
    obs = cfg.observe(np.array([[25.0, 0.0], [45.0, 0.0], [15.0, 0.0]]), np.zeros((3, 3)))
    rel = HandcraftedThrow(cfg).release(obs)
    assert rel[:, 0] == pytest.approx(14.0 * np.sqrt(np.array([25.0, 45.0, 15.0]) / 25.0), rel=1e-5)


def test_oracle_beats_the_handcrafted_throw_and_its_score_is_what_the_env_pays():
    cfg = ThrowTask()
    oracle = OracleAgent(cfg, population=64, iterations=3)
    ev_o = evaluate(oracle, n_episodes=4)
    ev_h = evaluate(HandcraftedThrow(cfg), n_episodes=4)
    assert ev_o.mean_reward > ev_h.mean_reward
    ((best_action, best_score),) = oracle._cache.values()
    assert ev_o.mean_reward == pytest.approx(best_score, abs=1e-9)  # noise-free env: the search's own reward
    assert oracle.n_simulated == 4 * 64 + 3 * 64  # cached: one search for the one observation


def test_oracle_in_target_mode_searches_each_target():
    cfg = ThrowTask(reward="target")
    oracle = OracleAgent(cfg, population=64, iterations=4)
    ev = evaluate(oracle, env_kwargs=dict(reward="target"), n_episodes=6)
    ev_r = evaluate(RandomAgent(cfg.action_space(), seed=0), env_kwargs=dict(reward="target"), n_episodes=6)
    assert len(oracle._cache) == 6
    assert ev.env_means["miss_distance"] < ev_r.env_means["miss_distance"]


def test_random_agent_is_seeded():
    a = RandomAgent(ThrowTask().action_space(), seed=3).predict(np.ones((4, 1)))[0]
    b = RandomAgent(ThrowTask().action_space(), seed=3).predict(np.ones((4, 1)))[0]
    assert np.array_equal(a, b) and a.shape == (4, 5) and np.all(np.abs(a) <= 1)


def test_train_script_json_for_each_cheap_algo(capsys):
    import json

    for algo in ("random", "handcrafted"):
        out = train_script.run(["--algo", algo, "--eval-episodes", "8", "--json", "--reward", "target"])
        printed = json.loads(capsys.readouterr().out)
        assert printed["mean_reward"] == out["mean_reward"] and np.isfinite(out["std_reward"])
        assert out["n_episodes"] == 8 and "hit" in out["env_means"] and "miss_distance" in out["env_means"]


def test_train_script_ppo_and_sac_smoke(tmp_path):
    import importlib.util

    has_tb = importlib.util.find_spec("tensorboard") is not None  # a dev extra: logs only where installed
    tb_args = ["--tensorboard-log", str(tmp_path / "tb")] if has_tb else []
    out = train_script.run(
        ["--algo", "ppo", "--timesteps", "512", "--eval-episodes", "8", "--json", "--n-envs", "16", *tb_args,
         "--save", str(tmp_path / "ppo.zip")]
    )
    assert np.isfinite(out["mean_reward"]) and (tmp_path / "ppo.zip").exists()
    if has_tb:
        assert any((tmp_path / "tb").iterdir())
    model = train("sac", timesteps=200, n_envs=4, progress=False, hyperparams=dict(learning_starts=50))
    ev = evaluate(model, n_episodes=4)
    assert np.isfinite(ev.mean_reward)


def test_train_script_refuses_an_oracle_for_the_arm(capsys):
    with pytest.raises(SystemExit):
        train_script.parse_args(["--env", "ArmThrow-v0", "--algo", "oracle"])
    assert "oracle is defined only for FrisbeeThrow-v0" in capsys.readouterr().err


def test_train_script_arm_handcrafted():
    pytest.importorskip("agents.arm")
    out = train_script.run(
        ["--env", "ArmThrow-v0", "--algo", "handcrafted", "--eval-episodes", "2", "--json"]
    )
    assert np.isfinite(out["mean_reward"])


def test_train_script_arm_target_mode():
    pytest.importorskip("agents.arm")
    out = train_script.run(
        ["--env", "ArmThrow-v0", "--algo", "handcrafted", "--reward", "target", "--eval-episodes", "2", "--json"]
    )
    assert out["env_kwargs"]["reward"] == "target"
    assert np.isfinite(out["mean_reward"]) and 0.0 <= out["env_means"]["hit"] <= 1.0


def test_train_script_help_runs():
    res = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "--help"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert res.returncode == 0 and "--algo" in res.stdout
