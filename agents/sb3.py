"""Stable-Baselines3 helpers: training environments, tuned hyperparameters, training and evaluation.

``FrisbeeThrow-v0`` trains on the native batched env through :class:`FrisbeeThrowSB3VecEnv` (one
``simulate_batch`` call per vector step) and is evaluated on the native vector env: ``n`` evaluation
episodes are one batched step of ``n`` sub-envs seeded ``seed, seed + 1, ...``, which equals ``n`` single
envs reset with those seeds. Other envs (``ArmThrow-v0``) use SB3's ``make_vec_env`` and are evaluated
episode by episode on single envs seeded the same way.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

FRISBEE_ID = "FrisbeeThrow-v0"

# Bandit-like one-step env: every transition is terminal, so gamma and GAE do not matter; what matters is
# many throws per update, several epochs over them, and a policy std that shrinks as the mean converges.
PPO_FRISBEE = dict(
    n_steps=8,
    batch_size=256,
    n_epochs=10,
    learning_rate=1e-3,
    gamma=0.0,
    gae_lambda=1.0,
    clip_range=0.2,
    ent_coef=0.0,
    vf_coef=0.5,
    max_grad_norm=0.5,
    policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-0.5),
)
SAC_FRISBEE = dict(
    learning_rate=1e-3,
    buffer_size=200_000,
    learning_starts=1_000,
    batch_size=256,
    gamma=0.0,
    tau=0.02,
    train_freq=1,
    gradient_steps=2,
    policy_kwargs=dict(net_arch=[64, 64]),
)
N_ENVS = {"ppo": 64, "sac": 16}
# Training and evaluation both fly FrisbeeThrow as configured: its defaults (IMEX ``ark3`` at rtol 3e-3)
# are already the fast setting, so there is no separate training tolerance.
DEFAULT_TIMESTEPS = {"ppo": 40_000, "sac": 40_000}


def hyperparameters(algo: str, env_id: str) -> dict[str, Any]:
    """The tuned SB3 keyword arguments for ``algo`` on ``env_id`` (SB3 defaults for unknown envs)."""
    algo = algo.lower()
    if env_id.split(":")[-1] == FRISBEE_ID:
        return dict(PPO_FRISBEE if algo == "ppo" else SAC_FRISBEE)
    if env_id.split(":")[-1] == "ArmThrow-v0":
        try:
            from agents import arm  # lazily: the arm may not exist yet

            hp = getattr(arm, f"{algo.upper()}_HYPERPARAMETERS", None)
            if hp is not None:
                return dict(hp)
        except ImportError:
            pass
    return {}


class TqdmCallback(BaseCallback):
    """A tqdm progress bar over the training timesteps (SB3's own bar needs ``rich``)."""

    def __init__(self, total: int, desc: str = "training") -> None:
        super().__init__()
        self.total = int(total)
        self.desc = desc
        self._bar: Any = None
        self._last = 0

    def _on_training_start(self) -> None:
        from tqdm.auto import tqdm

        self._bar = tqdm(total=self.total, desc=self.desc, unit="step", dynamic_ncols=True)

    def _on_step(self) -> bool:
        n = self.num_timesteps - self._last
        if n > 0 and self._bar is not None:
            self._bar.update(n)
            self._last = self.num_timesteps
        return True

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()


def is_frisbee(env_id: str) -> bool:
    return env_id.split(":")[-1] == FRISBEE_ID


def make_train_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict[str, Any] | None = None) -> Any:
    """An SB3 ``VecEnv``: the native batched adapter for FrisbeeThrow, ``make_vec_env`` otherwise."""
    import frisbee_gym  # noqa: F401  (registers the envs)

    env_kwargs = dict(env_kwargs or {})
    if is_frisbee(env_id):
        from frisbee_gym.envs.vector import FrisbeeThrowSB3VecEnv

        venv = FrisbeeThrowSB3VecEnv(n_envs, **env_kwargs)
        venv.seed(seed)
        return venv
    from stable_baselines3.common.env_util import make_vec_env

    return make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs)


def train(
    algo: str,
    env_id: str = FRISBEE_ID,
    *,
    timesteps: int | None = None,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    n_envs: int | None = None,
    tensorboard_log: str | None = None,
    progress: bool = True,
    hyperparams: dict[str, Any] | None = None,
) -> Any:
    """Train PPO or SAC; returns the SB3 model. ``hyperparams`` override :func:`hyperparameters`."""
    import torch
    from stable_baselines3 import PPO, SAC

    algo = algo.lower()
    if algo not in ("ppo", "sac"):
        raise ValueError(f"algo must be 'ppo' or 'sac', got {algo!r}")
    timesteps = int(timesteps if timesteps is not None else DEFAULT_TIMESTEPS[algo])
    if timesteps <= 0:
        raise ValueError(f"timesteps must be positive, got {timesteps}")
    torch.set_num_threads(1)  # small MLPs: threads cost more than they give on 2 cores
    hp = hyperparameters(algo, env_id)
    hp.update(hyperparams or {})
    n = int(n_envs if n_envs is not None else N_ENVS[algo])
    env_kwargs = dict(env_kwargs or {})
    venv = make_train_env(env_id, n, seed, env_kwargs)
    cls = PPO if algo == "ppo" else SAC
    if algo == "ppo" and "batch_size" in hp:
        hp["batch_size"] = min(hp["batch_size"], hp.get("n_steps", 2048) * n)
    model = cls("MlpPolicy", venv, seed=seed, verbose=0, tensorboard_log=tensorboard_log, device="cpu", **hp)
    callbacks = [TqdmCallback(timesteps, desc=f"{algo.upper()} {env_id.split(':')[-1]}")] if progress else []
    model.learn(total_timesteps=timesteps, callback=callbacks, tb_log_name=f"{algo}_{env_id.split(':')[-1]}_s{seed}")
    return model


@dataclass
class Evaluation:
    """Mean and std of the episode return over ``n_episodes`` seeded episodes, plus the env's own means."""

    mean_reward: float
    std_reward: float
    n_episodes: int
    env_means: dict[str, float] = field(default_factory=dict)
    seconds: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return dict(
            mean_reward=self.mean_reward,
            std_reward=self.std_reward,
            n_episodes=self.n_episodes,
            env_means=self.env_means,
            seconds=self.seconds,
        )


def _means(info: dict[str, Any]) -> dict[str, float]:
    out = {}
    for k, v in info.items():
        if k.startswith("_"):
            continue
        arr = np.asarray(v)
        if arr.dtype.kind in "biuf" and arr.size:
            out[k] = float(np.mean(arr.astype(float)))
    return out


def evaluate(
    agent: Any,
    env_id: str = FRISBEE_ID,
    *,
    n_episodes: int = 100,
    seed: int = 10_000,
    env_kwargs: dict[str, Any] | None = None,
    deterministic: bool = True,
) -> Evaluation:
    """Evaluate an agent with SB3's ``predict`` over ``n_episodes`` episodes seeded ``seed + i``."""
    import frisbee_gym  # noqa: F401

    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    t0 = time.perf_counter()
    env_kwargs = dict(env_kwargs or {})
    if is_frisbee(env_id):
        from frisbee_gym.envs.vector import FrisbeeThrowVectorEnv

        venv = FrisbeeThrowVectorEnv(n_episodes, **env_kwargs)
        obs, _ = venv.reset(seed=seed)
        action, _ = agent.predict(obs, deterministic=deterministic)
        _, rewards, _, _, info = venv.step(np.asarray(action))
        returns = np.asarray(rewards, float)
        means = _means(info["final_info"])
    else:
        env = gym.make(env_id, **env_kwargs)
        returns_list, infos = [], []
        for i in range(n_episodes):
            obs, _ = env.reset(seed=seed + i)
            total, done, info = 0.0, False, {}
            while not done:
                action, _ = agent.predict(obs, deterministic=deterministic)
                obs, r, term, trunc, info = env.step(action)
                total += float(r)
                done = term or trunc
            returns_list.append(total)
            infos.append(info)
        env.close()
        returns = np.asarray(returns_list)
        keys = {k for d in infos for k in d}
        means = {}
        for k in sorted(keys):
            vals = [d[k] for d in infos if k in d]
            arr = np.asarray(vals)
            if arr.dtype.kind in "biuf" and arr.ndim == 1 and len(vals) == len(infos):
                means[k] = float(np.mean(arr.astype(float)))
    return Evaluation(
        mean_reward=float(np.mean(returns)),
        std_reward=float(np.std(returns)),
        n_episodes=int(n_episodes),
        env_means=means,
        seconds=time.perf_counter() - t0,
    )
