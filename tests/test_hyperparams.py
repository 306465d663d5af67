"""frisbee_gym.hyperparams: rl-zoo3's format, and every entry is a valid SB3 constructor argument set."""

from __future__ import annotations

import pytest

from frisbee_gym.envs import ENV_IDS
from frisbee_gym.hyperparams import ALGOS, ZOO_ONLY_KEYS, zoo_hyperparams

ENVS = ENV_IDS


@pytest.mark.parametrize("algo", ALGOS)
@pytest.mark.parametrize("env_id", ENVS)
def test_entries_have_what_rl_zoo3_requires(algo, env_id):
    hp = zoo_hyperparams(algo, f"frisbee_gym:{env_id}")
    assert hp["policy"] == "MlpPolicy" and hp["n_envs"] >= 1 and hp["n_timesteps"] > 0
    hp["n_envs"] = -1  # a copy: the shipped table is not touched
    assert zoo_hyperparams(algo, env_id)["n_envs"] >= 1


def test_unknown_algo_or_env_is_a_clear_error():
    with pytest.raises(ValueError, match="algo must be one of"):
        zoo_hyperparams("a2c", "FrisbeeThrow-v0")
    with pytest.raises(ValueError, match="no tuned ppo hyperparameters for 'CartPole-v1'"):
        zoo_hyperparams("ppo", "CartPole-v1")


@pytest.mark.parametrize("algo", ALGOS)
@pytest.mark.parametrize("env_id", ENVS)
def test_sb3_accepts_every_entry(algo, env_id):
    sb3 = pytest.importorskip("stable_baselines3")
    from agents.sb3 import make_train_env
    from frisbee_gym.hyperparams import default_n_envs, hyperparameters

    hp = hyperparameters(algo, env_id)
    assert not set(hp) & set(ZOO_ONLY_KEYS)
    cls = sb3.PPO if algo == "ppo" else sb3.SAC
    venv = make_train_env(env_id, default_n_envs(algo, env_id), seed=0)
    model = cls("MlpPolicy", venv, device="cpu", **hp)
    assert model.gamma == hp["gamma"]
