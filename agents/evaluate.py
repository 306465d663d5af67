"""Evaluate policies on the frisbee-gym envs without torch: random, hand-crafted, oracle and trained.

Every policy is anything with Stable-Baselines3's ``predict(obs, deterministic=True) -> (action, state)``.
The baselines (:data:`BASELINES`) come from :func:`make_baseline` and need only numpy; a trained
policy is a saved SB3 model, and :func:`load_trained` imports SB3 (and with it torch) only when called.

``FrisbeeThrow-v0`` is evaluated on the native vector env: ``n`` evaluation episodes are one batched
step of ``n`` sub-envs seeded ``seed, seed + 1, ...``, which equals ``n`` single envs reset with those
seeds. ``ArmThrow-v0`` is evaluated episode by episode on single envs seeded the same way. So the
numbers depend only on the policy, the env keyword arguments and the seed.

:func:`evaluate_agents` evaluates several policies on the same episodes and returns the record
``train.py`` prints; :func:`format_table` is its table.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from frisbee_gym.envs import FRISBEE_THROW_ID

#: The policies :func:`make_baseline` builds (``oracle`` for ``FrisbeeThrow-v0`` only).
BASELINES = ("random", "handcrafted", "oracle")
#: The SB3 algorithms :func:`load_trained` loads.
TRAINED = ("ppo", "sac")
#: ``env_means`` columns :func:`format_table` shows, where the env reports them.
TABLE_COLUMNS = ("range_m", "hit", "miss_distance", "flight_time_s")


@dataclass(frozen=True)
class Evaluation:
    """Mean and std of the episode return over ``n_episodes`` seeded episodes, plus the env's own means.

    Attributes:
        mean_reward, std_reward: over the episodes' returns.
        n_episodes: how many episodes.
        env_means: the mean of each numeric key of the episodes' last ``info`` (e.g. ``range_m``).
        seconds: wall time of the evaluation, s.
    """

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
            env_means=dict(self.env_means),
            seconds=self.seconds,
        )


def is_frisbee(env_id: str) -> bool:
    """Whether ``env_id`` (``frisbee_gym:`` prefix allowed) is ``FrisbeeThrow-v0``."""
    return env_id.split(":")[-1] == FRISBEE_THROW_ID


def _numeric_means(infos: list[Mapping[str, Any]]) -> dict[str, float]:
    """The mean of each key that every info holds as a number (gymnasium's ``_key`` masks left out)."""
    means = {}
    for k in sorted({k for d in infos for k in d if not k.startswith("_")}):
        vals = [d[k] for d in infos if k in d]
        arr = np.asarray(vals)
        if arr.dtype.kind in "biuf" and arr.ndim == 1 and len(vals) == len(infos):
            means[k] = float(np.mean(arr.astype(float)))
    return means


def _vector_means(info: Mapping[str, Any]) -> dict[str, float]:
    """The mean of each numeric array of a vector env's info (its ``_key`` masks left out)."""
    out = {}
    for k, v in info.items():
        arr = np.asarray(v)
        if not k.startswith("_") and arr.dtype.kind in "biuf" and arr.size:
            out[k] = float(np.mean(arr.astype(float)))
    return out


def evaluate(
    agent: Any,
    env_id: str = FRISBEE_THROW_ID,
    *,
    n_episodes: int = 100,
    seed: int = 10_000,
    env_kwargs: dict[str, Any] | None = None,
    deterministic: bool = True,
) -> Evaluation:
    """Evaluate ``agent`` (SB3's ``predict``) over ``n_episodes`` episodes seeded ``seed + i``.

    Raises:
        ValueError: ``n_episodes < 1``.
    """
    from frisbee_gym.envs.vector import FrisbeeThrowVectorEnv

    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    t0 = time.perf_counter()
    env_kwargs = dict(env_kwargs or {})
    if is_frisbee(env_id):
        venv = FrisbeeThrowVectorEnv(n_episodes, **env_kwargs)
        obs, _ = venv.reset(seed=seed)
        action, _ = agent.predict(obs, deterministic=deterministic)
        _, rewards, _, _, info = venv.step(np.asarray(action))
        returns = np.asarray(rewards, float)
        means = _vector_means(info["final_info"])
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
        means = _numeric_means(infos)
    return Evaluation(
        mean_reward=float(np.mean(returns)),
        std_reward=float(np.std(returns)),
        n_episodes=int(n_episodes),
        env_means=means,
        seconds=time.perf_counter() - t0,
    )


def make_baseline(
    name: str, env_id: str = FRISBEE_THROW_ID, *, env_kwargs: dict[str, Any] | None = None, seed: int = 0,
    progress: bool = False,
) -> Any:
    """The baseline policy ``name`` (one of :data:`BASELINES`) for ``env_id`` with ``env_kwargs``.

    The oracle's search is sized to its job: one search in distance mode without wind (256 samples, 10
    iterations), one per observation otherwise (128 samples, 6 iterations).

    Raises:
        ValueError: an unknown name, or the oracle asked for ``ArmThrow-v0`` (it searches releases over
            the batched flight simulator, which the arm has no counterpart of).
    """
    import frisbee_gym  # noqa: F401  (registers the envs)

    if name not in BASELINES:
        raise ValueError(f"baseline must be one of {BASELINES}, got {name!r}")
    kwargs = dict(env_kwargs or {})
    if not is_frisbee(env_id):
        if name == "oracle":
            raise ValueError(f"the oracle is defined only for {FRISBEE_THROW_ID}, not {env_id!r}")
        env = gym.make(env_id, **kwargs)
        if name == "handcrafted":
            from agents.arm import ArmHandcrafted

            return ArmHandcrafted(env)
        from agents.baselines import RandomAgent

        return RandomAgent(env, seed=seed)
    from agents.baselines import HandcraftedThrow, OracleAgent, RandomAgent
    from frisbee_gym.envs.frisbee_throw import ThrowTask

    task = ThrowTask(**kwargs)
    if name == "random":
        return RandomAgent(task.action_space(), seed=seed)
    if name == "handcrafted":
        return HandcraftedThrow(task)
    one_search = not task.has_target and not task.has_wind
    size = dict(population=256, iterations=10) if one_search else dict(population=128, iterations=6)
    return OracleAgent(task, seed=seed, show_progress=progress, **size)


def load_trained(algo: str, path: str) -> Any:
    """A saved Stable-Baselines3 model (``algo`` in :data:`TRAINED`), on the CPU. Imports SB3 and torch.

    Raises:
        ValueError: an unknown algorithm.
        ImportError: SB3 is not installed (the ``rl`` extra).
    """
    if algo not in TRAINED:
        raise ValueError(f"algo must be one of {TRAINED}, got {algo!r}")
    sb3 = importlib.import_module("stable_baselines3")
    return getattr(sb3, algo.upper()).load(path, device="cpu")


def evaluate_agents(
    agents: Mapping[str, tuple[Any, float]],
    env_id: str = FRISBEE_THROW_ID,
    *,
    n_episodes: int = 100,
    seed: int = 10_000,
    env_kwargs: dict[str, Any] | None = None,
) -> dict[str, dict[str, Any]]:
    """Each agent of ``agents`` (name -> (policy, seconds spent preparing it)) on the same seeded episodes.

    Returns:
        name -> :meth:`Evaluation.as_dict` plus ``prepare_seconds``, in the order given: the ``rows`` of
        the record :func:`format_table` prints.
    """
    rows: dict[str, dict[str, Any]] = {}
    for name, (agent, seconds) in agents.items():
        ev = evaluate(agent, env_id, n_episodes=n_episodes, seed=seed, env_kwargs=env_kwargs)
        rows[name] = dict(ev.as_dict(), prepare_seconds=seconds)
    return rows


def format_table(out: Mapping[str, Any]) -> str:
    """The table of a record with ``env``, ``env_kwargs``, ``n_episodes``, ``eval_seed``, ``rows`` (from
    :func:`evaluate_agents`) and ``total_seconds``: one line per agent, with its share of the oracle's
    mean reward where there is an oracle row."""
    rows = out["rows"]
    oracle = rows.get("oracle", {}).get("mean_reward")
    extra = [k for k in TABLE_COLUMNS if k in next(iter(rows.values()))["env_means"]]
    head = f"{'agent':<12} {'mean reward':>12} {'+- std':>8}"
    head += f" {'% oracle':>9}" if oracle else ""
    head += "".join(f" {k:>13}" for k in extra) + f" {'seconds':>8}"
    n = out["n_episodes"]
    lines = [
        f"{out['env']} {out['env_kwargs']}: {n} evaluation episodes, "
        f"seeds {out['eval_seed']}..{out['eval_seed'] + n - 1}",
        head,
        "-" * len(head),
    ]
    for name, r in rows.items():
        line = f"{name:<12} {r['mean_reward']:>12.3f} {r['std_reward']:>8.3f}"
        if oracle:
            line += f" {100.0 * r['mean_reward'] / oracle:>8.1f}%"
        line += "".join(f" {r['env_means'].get(k, float('nan')):>13.3f}" for k in extra)
        line += f" {r['prepare_seconds'] + r['seconds']:>8.1f}"
        lines.append(line)
    lines.append(f"total {out['total_seconds']:.1f} s")
    return "\n".join(lines)


__all__ = [
    "BASELINES", "TABLE_COLUMNS", "TRAINED", "Evaluation", "evaluate", "evaluate_agents",
    "format_table", "is_frisbee", "load_trained", "make_baseline",
]
