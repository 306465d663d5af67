"""agents/evaluate.py and the baselines: the evaluation needs no torch, and its numbers follow from the seed.

Runs in a plain install (no SB3, no torch); the SB3 paths are in test_train_smoke.py.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import frisbee_gym  # noqa: F401
from agents.baselines import HandcraftedThrow, OracleAgent, RandomAgent
from agents.evaluate import evaluate, evaluate_agents, format_table, make_baseline
from frisbee_gym.envs.frisbee_throw import COMMON_THROW, FrisbeeThrowEnv, ThrowTask

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import train as train_script  # noqa: E402

#: train.py with torch and SB3 made unimportable (``None`` in ``sys.modules``: ``import torch`` fails and
#: ``importlib.util.find_spec("torch")`` is None, as in an install without the ``rl`` extra).
NO_TORCH = textwrap.dedent(
    """
    import sys
    for name in ("torch", "stable_baselines3"):
        sys.modules[name] = None
    import train
    train.main(sys.argv[1:])
    print("LOADED", sorted({m.split(".")[0] for m, v in sys.modules.items() if v is not None}
                           & {"torch", "stable_baselines3"}))
    """
)


def test_handcrafted_is_the_thesis_common_throw():
    """The hand-crafted policy flies COMMON_THROW (Sec. 2.4.3) in every episode: zero spread, and the
    batched evaluation pays what one single-env throw pays (1e-4 m: the two share the integrator)."""
    cfg = ThrowTask()
    a, _ = HandcraftedThrow(cfg).predict(np.ones((3, 1), np.float32))
    assert cfg.action_to_release(a) == pytest.approx(np.tile(COMMON_THROW, (3, 1)), abs=1e-5)
    ev = evaluate(HandcraftedThrow(cfg), n_episodes=5)
    env = FrisbeeThrowEnv()
    env.reset(seed=0)
    single = env.step(a[0])[1]
    assert ev.std_reward == pytest.approx(0.0, abs=1e-12) and ev.mean_reward == pytest.approx(single, abs=1e-4)


def test_handcrafted_target_speed_scales_with_the_target_distance():
    """Range ~ v^2 anchored at the thesis's 25 m for 14 m/s: the speed scales as sqrt(distance / 25 m)."""
    cfg = ThrowTask(reward="target")
    obs = cfg.observe(np.array([[25.0, 0.0], [45.0, 0.0], [15.0, 0.0]]), np.zeros((3, 3)))
    rel = HandcraftedThrow(cfg).release(obs)
    assert rel[:, 0] == pytest.approx(14.0 * np.sqrt(np.array([25.0, 45.0, 15.0]) / 25.0), rel=1e-5)


def test_oracle_beats_the_handcrafted_throw_and_its_score_is_what_the_env_pays():
    """Without noise the env pays the oracle exactly the reward its search found (same integrator, same
    float32 action), and one search serves the single observation of distance mode."""
    cfg = ThrowTask()
    oracle = OracleAgent(cfg, population=64, iterations=3)
    ev_o = evaluate(oracle, n_episodes=4)
    ev_h = evaluate(HandcraftedThrow(cfg), n_episodes=4)
    assert ev_o.mean_reward > ev_h.mean_reward
    ((_, best_score),) = oracle.searched.values()
    assert ev_o.mean_reward == pytest.approx(best_score, abs=1e-9)
    assert oracle.n_simulated == 4 * 64 + 3 * 64


def test_oracle_in_target_mode_searches_each_target():
    cfg = ThrowTask(reward="target")
    oracle = OracleAgent(cfg, population=64, iterations=4)
    ev = evaluate(oracle, env_kwargs=dict(reward="target"), n_episodes=6)
    ev_r = evaluate(RandomAgent(cfg.action_space(), seed=0), env_kwargs=dict(reward="target"), n_episodes=6)
    assert len(oracle.searched) == 6
    assert ev.env_means["miss_distance"] < ev_r.env_means["miss_distance"]


def test_random_agent_is_seeded():
    a = RandomAgent(ThrowTask().action_space(), seed=3).predict(np.ones((4, 1)))[0]
    b = RandomAgent(ThrowTask().action_space(), seed=3).predict(np.ones((4, 1)))[0]
    assert np.array_equal(a, b) and a.shape == (4, 5) and np.all(np.abs(a) <= 1)


@pytest.mark.parametrize("name", ["random", "oracle"])
def test_evaluation_is_a_function_of_the_seeds(name):
    """Same agent seed and evaluation seeds: the same numbers to the bit. Other evaluation seeds draw
    other targets and winds, so the numbers change (the seed is used, not ignored)."""
    kw = dict(reward="target", wind="random")

    def run(eval_seed: int) -> dict:
        agents = {name: (make_baseline(name, env_kwargs=kw, seed=1), 0.0)}
        return evaluate_agents(agents, n_episodes=6, seed=eval_seed, env_kwargs=kw)[name]

    a, b, c = run(10_000), run(10_000), run(20_000)
    for k in ("mean_reward", "std_reward", "env_means"):
        assert a[k] == b[k], k
    assert a["env_means"]["target_x"] != c["env_means"]["target_x"]


def test_make_baseline_refuses_what_it_cannot_build():
    with pytest.raises(ValueError, match="baseline must be one of"):
        make_baseline("ppo")
    with pytest.raises(ValueError, match="oracle is defined only for FrisbeeThrow-v0"):
        make_baseline("oracle", "ArmThrow-v0")


def test_train_script_json_for_each_cheap_algo(capsys):
    for algo in ("random", "handcrafted"):
        out = train_script.run(["--algo", algo, "--eval-episodes", "8", "--json", "--reward", "target"])
        printed = json.loads(capsys.readouterr().out)
        assert printed["mean_reward"] == out["mean_reward"] and np.isfinite(out["std_reward"])
        assert out["n_episodes"] == 8 and "hit" in out["env_means"] and "miss_distance" in out["env_means"]
        assert "hit" in format_table(out).splitlines()[1]


def test_train_script_random_runs_without_torch_or_sb3():
    """``train.py --algo random`` in an install without the rl extra: it runs, prints the table, and
    never imports torch or SB3."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    res = subprocess.run([sys.executable, "-c", NO_TORCH, "--algo", "random", "--eval-episodes", "4"],
                         capture_output=True, text=True, cwd=ROOT, env=env, timeout=900)
    assert res.returncode == 0, res.stderr
    assert "random" in res.stdout and "mean reward" in res.stdout
    assert "LOADED []" in res.stdout


def test_train_script_asks_for_the_rl_extra_only_for_ppo_and_sac():
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    res = subprocess.run([sys.executable, "-c", NO_TORCH, "--algo", "ppo"],
                         capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert res.returncode != 0 and "'rl' extra" in res.stderr and "missing: stable_baselines3, torch" in res.stderr


def test_train_script_refuses_an_oracle_for_the_arm(capsys):
    with pytest.raises(SystemExit):
        train_script.parse_args(["--env", "ArmThrow-v0", "--algo", "oracle"])
    assert "oracle is defined only for FrisbeeThrow-v0" in capsys.readouterr().err


def test_train_script_load_needs_a_trained_algo(capsys):
    with pytest.raises(SystemExit):
        train_script.parse_args(["--algo", "random", "--load", "x.zip"])
    assert "--load needs --algo ppo or sac" in capsys.readouterr().err


def test_train_script_arm_handcrafted():
    out = train_script.run(["--env", "ArmThrow-v0", "--algo", "handcrafted", "--eval-episodes", "2", "--json"])
    assert np.isfinite(out["mean_reward"])


def test_train_script_arm_target_mode():
    out = train_script.run(
        ["--env", "ArmThrow-v0", "--algo", "handcrafted", "--reward", "target", "--eval-episodes", "2", "--json"]
    )
    assert out["env_kwargs"]["reward"] == "target"
    assert np.isfinite(out["mean_reward"]) and 0.0 <= out["env_means"]["hit"] <= 1.0


def test_train_script_help_runs():
    res = subprocess.run([sys.executable, str(ROOT / "train.py"), "--help"], capture_output=True, text=True,
                         cwd=ROOT, timeout=120)
    assert res.returncode == 0 and "--algo" in res.stdout
