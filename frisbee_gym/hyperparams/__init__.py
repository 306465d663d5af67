"""Tuned hyperparameters for both envs, in rl-zoo3's format: one module per algorithm.

Each module (:mod:`.ppo`, :mod:`.sac`) holds ``hyperparams``, a dict keyed by env id, each entry an
rl-zoo3 hyperparameter set: ``n_envs``, ``n_timesteps``, ``policy`` and the algorithm's keyword
arguments. rl-zoo3 reads a Python module given as its config, so from a plain install::

    python -m rl_zoo3.train --algo ppo --env FrisbeeThrow-v0 --gym-packages frisbee_gym \\
        --conf-file frisbee_gym.hyperparams.ppo

The repository's ``train.py`` (``agents/sb3.py``) reads the same dicts, so the tuned values have one
home. Plain data: nothing here imports torch or Stable-Baselines3. rl-zoo3 needs the module-level
``hyperparams`` dicts; treat them as read-only and take copies with :func:`zoo_hyperparams`.
"""

from __future__ import annotations

import copy
import importlib
from typing import Any

ALGOS = ("ppo", "sac")
ZOO_ONLY_KEYS = ("n_envs", "n_timesteps", "policy")


def zoo_hyperparams(algo: str, env_id: str) -> dict[str, Any]:
    """A copy of rl-zoo3's entry for ``algo`` on ``env_id`` (``"frisbee_gym:"`` prefixes allowed).

    Raises:
        ValueError: unknown algorithm or an env with no tuned entry.
    """
    algo = algo.lower()
    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    table = importlib.import_module(f"{__name__}.{algo}").hyperparams
    key = env_id.split(":")[-1]
    if key not in table:
        raise ValueError(f"no tuned {algo} hyperparameters for {env_id!r}; known: {sorted(table)}")
    return copy.deepcopy(table[key])
