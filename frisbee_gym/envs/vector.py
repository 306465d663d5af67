"""Native batched ``FrisbeeThrow-v0``: all sub-env throws flown in one ``simulate_batch`` call.

* :class:`FrisbeeThrowVectorEnv` is a ``gymnasium.vector.VectorEnv`` (what
  ``gym.make_vec("FrisbeeThrow-v0", num_envs=N)`` returns). Each sub-env keeps its own generator, seeded
  like ``SyncVectorEnv`` seeds its sub-envs (``seed + i``), and all the per-throw numbers come from the
  same :class:`~frisbee_gym.envs.frisbee_throw.ThrowTask` code the single env runs, so its results
  equal ``N`` single envs with the same seeds.
* ``agents.sb3.FrisbeeThrowSB3VecEnv`` (in the repository's ``agents/``, with the rest of the SB3 code)
  adapts it to Stable-Baselines3's ``VecEnv``; this module imports neither SB3 nor torch.

Autoreset: the mode is the ``autoreset_mode`` kwarg, declared in ``metadata["autoreset_mode"]``.
The default is ``SAME_STEP`` because every episode is one throw: each ``step`` throws in every sub-env,
returns the *next* episode's observation, and puts the finished episode's observation and info in
``info["final_obs"]`` ((N, obs_dim) float32) and ``info["final_info"]`` (dict of (N,) arrays).
``NEXT_STEP`` (Gymnasium's default; needed by Gymnasium's vector observation wrappers) and ``DISABLED``
are supported too, with the same meaning as in ``SyncVectorEnv``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from frisbee_gym.envs.frisbee_throw import ThrowTask


def _mode(value: Any) -> AutoresetMode:
    """An ``AutoresetMode`` from itself, its value (``"NextStep"``) or its name (``"next_step"``)."""
    if isinstance(value, AutoresetMode):
        return value
    by_name = {m.name.lower(): m for m in AutoresetMode}
    if isinstance(value, str) and value.lower() in by_name:
        return by_name[value.lower()]
    try:
        return AutoresetMode(value)
    except ValueError as err:
        names = [m.value for m in AutoresetMode] + list(by_name)
        raise ValueError(f"autoreset_mode must be an AutoresetMode or one of {names}, got {value!r}") from err


def _with_masks(arrays: dict[str, np.ndarray], mask: np.ndarray) -> dict[str, np.ndarray]:
    """Gymnasium's vector info layout: each key's array plus ``_key``, the sub-envs that have it."""
    out: dict[str, np.ndarray] = {}
    for k, v in arrays.items():
        out[k] = v
        out["_" + k] = mask.copy()
    return out



def sub_env_rng(rngs: list, i: int) -> np.random.Generator:
    """Sub-env ``i``'s generator from ``rngs``, created from fresh entropy on first use, like
    ``Env.np_random`` (a reset with a seed puts a seeded one in its place)."""
    if rngs[i] is None:
        rngs[i], _ = seeding.np_random()
    return rngs[i]

class FrisbeeThrowVectorEnv(VectorEnv):
    """``num_envs`` copies of ``FrisbeeThrow-v0`` flown as one batch.

    Args:
        num_envs: number of sub-environments.
        autoreset_mode: ``AutoresetMode.SAME_STEP`` (default), ``NEXT_STEP`` or ``DISABLED`` (or their
            string values).
        render_mode: only None (render single envs to look at flights).
        **kwargs: the ``FrisbeeThrowEnv`` keyword arguments (:class:`ThrowTask`).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        *,
        autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(
                "FrisbeeThrowVectorEnv does not render; render a single FrisbeeThrow-v0 env instead "
                f"(got render_mode={render_mode!r})"
            )
        kwargs.pop("max_episode_steps", None)  # make_vec may forward it; every episode is one step anyway
        self.num_envs = int(num_envs)
        self.task = ThrowTask(**kwargs)
        self.render_mode = None
        self.autoreset_mode = _mode(autoreset_mode)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        self.single_action_space = self.task.action_space()
        self.single_observation_space = self.task.observation_space()
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._targets = np.zeros((self.num_envs, 2))
        self._winds = np.zeros((self.num_envs, 3))
        self._started = np.zeros(self.num_envs, dtype=bool)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)  # finished, waiting for a reset

    # ----------------------------------------------------------------- helpers
    def _rng(self, i: int) -> np.random.Generator:
        return sub_env_rng(self._rngs, i)

    def _reset_envs(self, idx: np.ndarray) -> dict[str, np.ndarray]:
        """Draw new episodes for the sub-envs ``idx``; returns their reset-info arrays (full length)."""
        for i in idx:
            self._targets[i], self._winds[i] = self.task.draw_episode(self._rng(int(i)))
        self._started[idx] = True
        self._autoreset[idx] = False
        info: dict[str, np.ndarray] = {}
        if self.task.has_target:
            info.update(target_x=self._targets[:, 0].copy(), target_y=self._targets[:, 1].copy())
        if self.task.has_wind:
            info.update(
                wind_x=self._winds[:, 0].copy(),
                wind_y=self._winds[:, 1].copy(),
                wind_z=self._winds[:, 2].copy(),
            )
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[idx] = True
        return _with_masks(info, mask)

    def _throw(self, actions: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Fly the throws of sub-envs ``idx``: rewards (len(idx),) and info arrays (len(idx),)."""
        cfg = self.task
        release = cfg.action_to_release(actions[idx])
        if cfg.noisy:
            z = np.stack([cfg.draw_noise(self._rng(int(i))) for i in idx])
            release = cfg.apply_noise(release, z)
        result = cfg.fly(release, self._winds[idx])
        return cfg.outcome(result, release, self._targets[idx], self._winds[idx])

    @staticmethod
    def _scatter(values: dict[str, np.ndarray], idx: np.ndarray, n: int) -> dict[str, np.ndarray]:
        out = {}
        for k, v in values.items():
            full = np.zeros(n, dtype=v.dtype)
            full[idx] = v
            out[k] = full
        return out

    # ----------------------------------------------------------------- API
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(
                    f"If seeds are passed as a list the length must match num_envs={self.num_envs} "
                    f"but got length={len(seeds)}."
                )
        mask = np.ones(self.num_envs, dtype=bool)
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(
                    f"options['reset_mask'] must be a bool array of shape ({self.num_envs},) "
                    "with at least one True value"
                )
        idx = np.flatnonzero(mask)
        for i in idx:
            if seeds[i] is not None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
        info = self._reset_envs(idx)
        obs = self.task.observe(self._targets, self._winds)
        return obs, info

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        n = self.num_envs
        if not self._started.all():
            raise RuntimeError("call reset() before step() (some sub-envs were never reset)")
        a = self.task.check_actions(actions, n)
        rewards = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        all_idx = np.arange(n)
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            r, throw_info = self._throw(a, all_idx)
            rewards[:] = r
            terminated[:] = True
            final_obs = self.task.observe(self._targets, self._winds)
            info: dict[str, Any] = {
                "final_obs": final_obs,
                "_final_obs": np.ones(n, dtype=bool),
                "final_info": _with_masks(throw_info, np.ones(n, dtype=bool)),
                "_final_info": np.ones(n, dtype=bool),
            }
            info.update(self._reset_envs(all_idx))
        else:
            to_reset = np.flatnonzero(self._autoreset)
            if self.autoreset_mode == AutoresetMode.DISABLED and to_reset.size:
                raise RuntimeError(
                    f"autoreset_mode=DISABLED: sub-envs {to_reset.tolist()} have terminated; reset them "
                    "with reset(options={'reset_mask': ...}) before stepping"
                )
            to_throw = np.flatnonzero(~self._autoreset)
            info = {}
            if to_throw.size:
                r, throw_info = self._throw(a, to_throw)
                rewards[to_throw] = r
                terminated[to_throw] = True
                mask = np.zeros(n, dtype=bool)
                mask[to_throw] = True
                info.update(_with_masks(self._scatter(throw_info, to_throw, n), mask))
            if to_reset.size:
                reset_info = self._reset_envs(to_reset)
                for k, v in reset_info.items():  # keys shared with the throw info merge by mask
                    if k in info and not k.startswith("_"):
                        info[k] = np.where(reset_info["_" + k], v, info[k])
                        info["_" + k] = info["_" + k] | reset_info["_" + k]
                    elif k not in info:
                        info[k] = v
            self._autoreset = terminated.copy()
        obs = self.task.observe(self._targets, self._winds)
        return obs, rewards, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        pass
