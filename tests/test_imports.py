"""The package without the RL extras: importing it, making and stepping both envs (single and vector)
never imports torch, Stable-Baselines3, another RL stack or the repository's agents."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

HEAVY = ("torch", "stable_baselines3", "ray", "rl_zoo3", "torchrl", "tensordict", "agents")

PROBE = textwrap.dedent(
    """
    import sys
    import gymnasium as gym
    import numpy as np
    import frisbee_gym
    import frisbee_gym.hyperparams, frisbee_gym.identify, frisbee_gym.viz, frisbee_gym.cli

    env = gym.make("FrisbeeThrow-v0")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    venv = gym.make_vec("FrisbeeThrow-v0", num_envs=4)
    venv.reset(seed=0)
    venv.step(venv.action_space.sample())
    arm = gym.make("ArmThrow-v0")
    arm.reset(seed=0)
    arm_vec = gym.make_vec("ArmThrow-v0", num_envs=2)
    arm_vec.reset(seed=0)
    print("HEAVY", sorted(set(m.split(".")[0] for m in sys.modules) & set(sys.argv[1:])))
    """
)


def test_envs_never_import_the_rl_stacks():
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run(
        [sys.executable, "-c", PROBE, *HEAVY], capture_output=True, text=True, timeout=600, env=env, cwd="/"
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert "HEAVY []" in out.stdout, out.stdout
