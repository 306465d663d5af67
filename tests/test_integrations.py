"""The envs in other people's RL stacks: rl-zoo3, TorchRL and Ray RLlib (and the Ray sweep).

Each test skips when its stack is not installed; .ci/run runs this file in a venv of its own with the
``zoo``, ``torchrl`` and ``ray`` extras (there Ray pins gymnasium 1.2.x, so the env tests run there too).
Budgets are tiny: these check that the stacks run the envs and learn, not how well.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.integration


def _env_with_root() -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))


# ----------------------------------------------------------------------------------------------- rl-zoo3
ZOO_RUNS = {
    # env, algo, --n-timesteps, --hyperparams overrides that shrink the first update to the tiny budget
    "ppo-FrisbeeThrow": ("FrisbeeThrow-v0", "ppo", 512, []),
    "sac-FrisbeeThrow": ("FrisbeeThrow-v0", "sac", 256, ["learning_starts:64"]),
    "ppo-ArmThrow": ("ArmThrow-v0", "ppo", 256, ["n_envs:2", "n_steps:128", "batch_size:128"]),
    "sac-ArmThrow": ("ArmThrow-v0", "sac", 256, ["n_envs:2", "learning_starts:64"]),
}


@pytest.mark.parametrize("run", sorted(ZOO_RUNS))
def test_rl_zoo3_trains_with_the_shipped_hyperparameters(run, tmp_path):
    pytest.importorskip("rl_zoo3")
    env_id, algo, n, overrides = ZOO_RUNS[run]
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", env_id, "--gym-packages", "frisbee_gym",
           "--conf-file", f"frisbee_gym.hyperparams.{algo}", "-n", str(n), "-f", str(tmp_path), "--eval-freq", "-1",
           "--seed", "0", "--log-interval", "-1"]
    if overrides:
        cmd += ["--hyperparams", *overrides]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=900, cwd=tmp_path, env=_env_with_root())
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    assert "Using 'default' hyperparameters" not in out.stdout  # the shipped entry was found
    assert list(tmp_path.glob(f"{algo}/{env_id}_1/{env_id}.zip")), out.stdout[-2000:]


# ------------------------------------------------------------------------------------------------ TorchRL
@pytest.mark.parametrize("env_id", ["FrisbeeThrow-v0", "ArmThrow-v0"])
def test_torchrl_gym_env_passes_check_env_specs(env_id):
    pytest.importorskip("torchrl")
    from torchrl.envs import GymEnv
    from torchrl.envs.utils import check_env_specs

    import frisbee_gym  # noqa: F401  (registers the envs)

    env = GymEnv(env_id)
    env.set_seed(0)
    check_env_specs(env)
    td = env.rollout(200)
    assert bool(td["next", "done"][-1]) and np.all(np.isfinite(td["next", "reward"].numpy()))


# -------------------------------------------------------------------------------------------------- Ray
def _examples():
    path = str(ROOT / "examples")
    if path not in sys.path:
        sys.path.insert(0, path)


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray")
    pytest.importorskip("ray.rllib")
    _examples()
    # the workers import the package from this checkout, like the driver
    ray.init(num_cpus=2, include_dashboard=False, runtime_env={"env_vars": {"PYTHONPATH": str(ROOT)}})
    yield ray
    ray.shutdown()


def test_rllib_ppo_example_improves_the_reward(local_ray):
    import rllib_ppo

    records = rllib_ppo.train("FrisbeeThrow-v0", iterations=4, num_env_runners=1, num_envs_per_env_runner=64,
                              seed=0, verbose=False)
    returns = [r["episode_return_mean"] for r in records]
    assert all(math.isfinite(r) for r in returns) and all(r["env_steps"] > 0 for r in records)
    # random releases fly ~12 m; a few PPO iterations lift the mean episode return by several metres
    assert np.mean(returns[-2:]) > returns[0] + 2.0, returns


def test_rllib_arm_example_runs(local_ray):
    import rllib_ppo

    records = rllib_ppo.train("ArmThrow-v0", iterations=1, num_env_runners=1, num_envs_per_env_runner=2,
                              seed=0, train_batch_size=256, verbose=False)
    assert records[0]["env_steps"] > 0 and math.isfinite(records[0]["episode_return_mean"])


def test_rllib_env_runners_get_the_native_batched_env(local_ray):
    import rllib_ppo

    # defined here so that Ray ships the function itself (the tests folder is not on the workers' path)
    def _probe_runner(runner):
        """In an env runner: which env it has, and simulator calls for the env steps it samples."""
        from frisbee_gym.envs import frisbee_throw

        calls = [0]
        real = frisbee_throw.simulate_batch

        def counting(*args, **kwargs):
            calls[0] += 1
            return real(*args, **kwargs)

        frisbee_throw.simulate_batch = counting
        try:
            episodes = runner.sample(num_timesteps=128, random_actions=True)
        finally:
            frisbee_throw.simulate_batch = real
        return type(runner.env.unwrapped).__name__, runner.num_envs, calls[0], sum(len(e) for e in episodes)

    algo = rllib_ppo.build_config("FrisbeeThrow-v0", num_env_runners=1, num_envs_per_env_runner=16).build_algo()
    try:
        (name, num_envs, calls, steps), = algo.env_runner_group.foreach_env_runner(_probe_runner,
                                                                                   local_env_runner=False)
    finally:
        algo.stop()
    assert name == "FrisbeeThrowVectorEnv" and num_envs == 16
    assert steps >= 128 and calls * 16 == steps  # every call flies all 16 sub-envs' throws


def test_rllib_arm_env_runner_gets_the_native_batched_env(local_ray):
    import rllib_ppo

    def _probe_runner(runner):
        episodes = runner.sample(num_timesteps=64, random_actions=True)
        return type(runner.env.unwrapped).__name__, runner.num_envs, sum(len(e) for e in episodes)

    algo = rllib_ppo.build_config("ArmThrow-v0", num_env_runners=1, num_envs_per_env_runner=8,
                                  train_batch_size=256).build_algo()
    try:
        (name, num_envs, steps), = algo.env_runner_group.foreach_env_runner(_probe_runner, local_env_runner=False)
        result = algo.train()  # one PPO iteration on it
    finally:
        algo.stop()
    assert name == "ArmThrowVectorEnv" and num_envs == 8 and steps >= 64
    assert result["env_runners"]["num_env_steps_sampled"] > 0


def test_ray_sweep_equals_one_batch(local_ray):
    import ray_sweep

    rel = ray_sweep.random_releases(600, seed=3)
    out = ray_sweep.sweep(rel, block_size=128)
    assert np.array_equal(out, ray_sweep.fly_block(rel), equal_nan=True)
    with pytest.raises(ValueError, match="block_size"):
        ray_sweep.sweep(rel, block_size=0)
