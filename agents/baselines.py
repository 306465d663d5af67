"""Baselines for ``FrisbeeThrow-v0``: random, the thesis's hand-crafted throw, and the search oracle.

All three have Stable-Baselines3's ``predict(obs, state=None, episode_start=None, deterministic=True)
-> (action, None)`` and take single observations (obs_dim,) or batches (n, obs_dim).

* :class:`RandomAgent`: uniform actions in the box, from its own seeded generator.
* :class:`HandcraftedThrow`: the thesis's common throw (Sec. 2.4.3: 14 m/s, 50 rad/s, pitch 11 deg,
  roll 0, alpha 5 deg). In target mode the same throw aimed at the target: the speed is scaled by
  sqrt(distance to target / 25 m) (a range proportional to v^2, anchored at the thesis's 25 m for the
  common throw). The env has no throw-direction action, so its lateral aim is left as it is.
* :class:`OracleAgent`: the best release for each observation, found by a cross-entropy search over
  the batched simulator (``ThrowTask.fly`` = ``simulate_batch``), all observations of a batch searched
  together. It maximises the noise-free reward, so it is the ceiling for an agent that sees the same
  observation (with ``release_noise`` the env still adds its noise to the oracle's release).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from frisbee_gym.envs.frisbee_throw import COMMON_THROW, COMMON_THROW_RANGE_M, ThrowTask


def _config(env_or_config: Any) -> ThrowTask:
    if isinstance(env_or_config, ThrowTask):
        return env_or_config
    cfg = getattr(getattr(env_or_config, "unwrapped", env_or_config), "task", None)
    if not isinstance(cfg, ThrowTask):
        raise TypeError(
            "expected a FrisbeeThrow env (single, vector or SB3 adapter) or a ThrowTask, "
            f"got {type(env_or_config).__name__}"
        )
    return cfg


def _batch(obs: Any, dim: int) -> tuple[np.ndarray, bool]:
    o = np.asarray(obs, dtype=np.float64)
    single = o.ndim == 1
    o = o.reshape(-1, dim) if o.size else o.reshape(0, dim)
    if o.shape[1] != dim:
        raise ValueError(f"observation must have {dim} elements per row, got shape {np.shape(obs)}")
    return o, single


def decode_observation(cfg: ThrowTask, obs: Any) -> tuple[np.ndarray, np.ndarray]:
    """(targets (n, 2) in m, winds (n, 3) in m/s) from observations, inverting ``ThrowTask.observe``."""
    o, _ = _batch(obs, cfg.obs_dim)
    n = len(o)
    targets = np.zeros((n, 2))
    winds = np.zeros((n, 3))
    col = 1
    if cfg.has_target:
        targets[:] = cfg.targets.decode(o[:, col : col + 2])
        col += 2
    if cfg.has_wind:
        winds[:] = o[:, col : col + 3] * cfg.wind_scale
    return targets, winds


class RandomAgent:
    """Uniform random actions in the env's Box action space, from a generator seeded with ``seed``."""

    def __init__(self, env: Any = None, seed: int | None = 0) -> None:
        space = env if hasattr(env, "low") else getattr(env, "single_action_space", None)
        space = space if space is not None else getattr(env, "action_space", None)
        if space is None:
            self.low, self.high = -np.ones(5), np.ones(5)
        else:
            self.low, self.high = np.asarray(space.low, float), np.asarray(space.high, float)
        self._rng = np.random.default_rng(seed)

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        o = np.asarray(obs)
        n = 1 if o.ndim <= 1 else o.shape[0]
        a = self._rng.uniform(self.low, self.high, size=(n, *self.low.shape)).astype(np.float32)
        return (a[0] if o.ndim <= 1 else a), None


class HandcraftedThrow:
    """The thesis's common throw (Sec. 2.4.3), in target mode with its speed scaled to the target distance."""

    def __init__(self, env: Any) -> None:
        self.task = _config(env)

    def release(self, obs: Any) -> np.ndarray:
        """(n, 5) physical releases for the observations."""
        o, _ = _batch(obs, self.task.obs_dim)
        rel = np.tile(np.asarray(COMMON_THROW, float), (len(o), 1))
        if self.task.has_target:
            targets, _ = decode_observation(self.task, o)
            dist = np.hypot(targets[:, 0], targets[:, 1])
            rel[:, 0] = COMMON_THROW[0] * np.sqrt(dist / COMMON_THROW_RANGE_M)
        return rel

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        o, single = _batch(obs, self.task.obs_dim)
        a = self.task.release_to_action(self.release(o)).astype(np.float32)
        return (a[0] if single else a), None


class OracleAgent:
    """Best release per observation by a batched cross-entropy search over the simulator.

    Args:
        env: a FrisbeeThrow env or its ``ThrowTask``.
        population: samples per observation and iteration.
        iterations: CEM iterations after the first, uniform, sample of ``4 * population``.
        elite_frac: share of the population that sets the next mean and spread.
        seed: of the search's own generator (the search is deterministic given it).
        show_progress: a tqdm bar over the iterations.
        search_tolerances: e.g. ``dict(rtol=1e-5, atol=1e-6)`` to search with a cheaper integrator; the
            chosen actions are then paid by the env at its own tolerances.
    Observations already searched are cached (a distance-mode env without wind has one observation).
    """

    def __init__(
        self,
        env: Any,
        population: int = 256,
        iterations: int = 10,
        elite_frac: float = 0.1,
        seed: int = 0,
        show_progress: bool = False,
        search_tolerances: dict[str, float] | None = None,
    ) -> None:
        self.task = _config(env)
        # the search may fly with looser integrator tolerances than the env (rtol/atol); None: the env's own
        self.search_config = dataclasses.replace(self.task, **search_tolerances) if search_tolerances else self.task
        self.population = int(population)
        self.iterations = int(iterations)
        self.n_elite = max(2, int(round(elite_frac * self.population)))
        self.seed = seed
        self.show_progress = show_progress
        self._cache: dict[bytes, tuple[np.ndarray, float]] = {}
        self.n_simulated = 0

    @property
    def searched(self) -> Mapping[bytes, tuple[np.ndarray, float]]:
        """The observations searched so far (their float32 bytes) -> (best action (5,), its noise-free
        reward), read-only."""
        return MappingProxyType(self._cache)

    def _score(self, actions: np.ndarray, targets: np.ndarray, winds: np.ndarray) -> np.ndarray:
        """Noise-free rewards (n, p) of actions (n, p, 5) for n observations."""
        cfg = self.search_config
        n, p, _ = actions.shape
        actions[:] = actions.astype(np.float32)  # score exactly the float32 actions predict() hands out
        release = cfg.action_to_release(actions.reshape(-1, 5))
        t = np.repeat(targets, p, axis=0)
        w = np.repeat(winds, p, axis=0)
        reward, _ = cfg.outcome(cfg.fly(release, w), release, t, w)
        self.n_simulated += n * p
        return reward.reshape(n, p)

    def search(self, targets: np.ndarray, winds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Best actions (n, 5) and their noise-free rewards (n,) for targets (n, 2) and winds (n, 3)."""
        rng = np.random.default_rng(self.seed)
        n = len(targets)
        a = rng.uniform(-1.0, 1.0, size=(n, 4 * self.population, 5))
        score = self._score(a, targets, winds)
        rows = np.arange(n)[:, None]
        order = np.argsort(-score, axis=1)[:, : self.n_elite]
        elite = a[rows, order]
        best_a, best_s = elite[:, 0].copy(), score[rows[:, 0], order[:, 0]].copy()
        mean, std = elite.mean(axis=1), elite.std(axis=1) + 0.05
        it = range(self.iterations)
        if self.show_progress:
            from tqdm.auto import tqdm

            it = tqdm(it, desc="oracle search", leave=False)
        for _ in it:
            a = np.clip(mean[:, None] + std[:, None] * rng.standard_normal((n, self.population, 5)), -1, 1)
            a[:, 0] = best_a  # keep the best so far
            score = self._score(a, targets, winds)
            order = np.argsort(-score, axis=1)[:, : self.n_elite]
            elite = a[rows, order]
            top = score[rows[:, 0], order[:, 0]]
            better = top > best_s
            best_a[better], best_s[better] = elite[better, 0], top[better]
            mean, std = elite.mean(axis=1), np.maximum(elite.std(axis=1), 1e-3)
        return best_a, best_s

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        o, single = _batch(obs, self.task.obs_dim)
        o32 = o.astype(np.float32)
        keys = [row.tobytes() for row in o32]
        todo = sorted({k: i for i, k in enumerate(keys) if k not in self._cache}.items(), key=lambda kv: kv[1])
        if todo:
            idx = np.array([i for _, i in todo])
            targets, winds = decode_observation(self.task, o[idx])
            best_a, best_s = self.search(targets, winds)
            for (k, _), act, s in zip(todo, best_a, best_s, strict=True):
                self._cache[k] = (act, float(s))
        a = np.stack([self._cache[k][0] for k in keys]).astype(np.float32)
        return (a[0] if single else a), None
