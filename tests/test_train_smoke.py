"""train.py with Stable-Baselines3: tiny PPO and SAC runs, and a saved model evaluated again
(the real training runs are train.py's, see docs/results.md; the torch-free paths: test_evaluate.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3", reason="train.py's PPO and SAC need the 'rl' extra")

import frisbee_gym  # noqa: E402, F401
from agents.evaluate import evaluate, load_trained  # noqa: E402
from agents.sb3 import train  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import train as train_script  # noqa: E402


def test_train_script_ppo_and_sac_smoke(tmp_path):
    """A saved PPO model, loaded again (``--load``), pays the same on the same seeded episodes: the
    evaluation is a function of the weights and the seeds."""
    import importlib.util

    has_tb = importlib.util.find_spec("tensorboard") is not None  # a dev extra: logs only where installed
    tb_args = ["--tensorboard-log", str(tmp_path / "tb")] if has_tb else []
    out = train_script.run(
        ["--algo", "ppo", "--timesteps", "512", "--eval-episodes", "8", "--json", "--n-envs", "16", *tb_args,
         "--save", str(tmp_path / "ppo.zip")]
    )
    assert np.isfinite(out["mean_reward"]) and (tmp_path / "ppo.zip").exists() and out["timesteps"] == 512
    if has_tb:
        assert any((tmp_path / "tb").iterdir())
    again = train_script.run(["--algo", "ppo", "--load", str(tmp_path / "ppo.zip"), "--eval-episodes", "8", "--json"])
    assert again["mean_reward"] == pytest.approx(out["mean_reward"], rel=1e-6) and again["timesteps"] is None
    assert evaluate(load_trained("ppo", str(tmp_path / "ppo.zip")), n_episodes=8).mean_reward == again["mean_reward"]
    model = train("sac", timesteps=200, n_envs=4, progress=False, hyperparams=dict(learning_starts=50))
    ev = evaluate(model, n_episodes=4)
    assert np.isfinite(ev.mean_reward)
