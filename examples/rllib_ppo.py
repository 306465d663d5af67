#!/usr/bin/env python
"""PPO from Ray RLlib (new API stack) on ``FrisbeeThrow-v0`` or ``ArmThrow-v0``, on one machine or a cluster.

Needs the ``ray`` extra (``pip install -e ".[ray]"`` in a venv of its own: Ray pins gymnasium 1.2.x).

Examples::

    python examples/rllib_ppo.py                                   # FrisbeeThrow-v0, local Ray, 1 env runner
    python examples/rllib_ppo.py --num-env-runners 2 --num-envs-per-env-runner 64
    python examples/rllib_ppo.py --env ArmThrow-v0 --iterations 50 --num-env-runners 2
    RAY_ADDRESS=HEAD_IP:6379 python examples/rllib_ppo.py --num-env-runners 32   # a running cluster

On a cluster: ``ray start --head`` on one machine, ``ray start --address HEAD_IP:6379`` on the others
(each with this package installed), then run the script anywhere with ``RAY_ADDRESS`` set; ``ray.init()``
joins that cluster instead of starting a local one. The env runners are Ray actors, one CPU each.

How the envs are vectorized: RLlib builds each env runner's envs with ``gym.make_vec``. For
``FrisbeeThrow-v0`` this script asks for ``vectorization_mode="vector_entry_point"``, so an env runner
with ``--num-envs-per-env-runner N`` gets the native batched env (all N throws in one ``simulate_batch``
call) instead of RLlib's default, a ``SyncVectorEnv`` of N single envs; the native env runs with
``autoreset_mode="next_step"``, the autoreset RLlib's env runner expects. ``ArmThrow-v0`` likewise gets
its native batched env (all N sub-envs' control steps in one compiled call).

Compiling before sampling: the envs' numba kernels compile on their first call in each env runner (minutes
on a cold cache: ~3 on a loaded 2-core host) unless its numba cache has them. RLlib drops an env runner's
``sample()`` that takes longer than ``sample_timeout_s`` (60 s) and PPO's ``training_step`` then returns
without sampling or training, so that iteration's result has no ``env_runners`` entry. :func:`train`
therefore flies a throwaway copy of the envs in every env runner first, with no timeout, so the kernels
are compiled (or loaded from the cache) before the first ``sample()``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from frisbee_gym.envs import ARM_THROW_ID as ARM
from frisbee_gym.envs import FRISBEE_THROW_ID as FRISBEE
from frisbee_gym.hyperparams import zoo_hyperparams

#: RLlib's own batch per learner (rl-zoo3's n_envs x n_steps is not its unit of collection).
TRAIN_BATCH_PER_LEARNER = {FRISBEE: 2048, ARM: 4096}


def rllib_ppo(env_id: str) -> dict[str, Any]:
    """The rl-zoo3 PPO settings (:mod:`frisbee_gym.hyperparams.ppo`, their one home) under RLlib's names,
    where they mean the same, plus RLlib's batch per learner; ``hiddens`` is the policy's layer sizes."""
    hp = zoo_hyperparams("ppo", env_id)
    return dict(gamma=hp["gamma"], lambda_=hp["gae_lambda"], lr=hp["learning_rate"], num_epochs=hp["n_epochs"],
                minibatch_size=hp["batch_size"], clip_param=hp["clip_range"],
                train_batch_size_per_learner=TRAIN_BATCH_PER_LEARNER[env_id],
                hiddens=list(hp["policy_kwargs"]["net_arch"]["pi"]))


def env_settings(env_id: str, env_kwargs: dict[str, Any] | None = None) -> tuple[str, dict[str, Any], str]:
    """RLlib's env id, its ``env_config`` (make_vec keyword arguments) and its vectorize mode."""
    env_config = dict(env_kwargs or {})
    if env_id == FRISBEE:
        env_config.setdefault("autoreset_mode", "next_step")
        return f"frisbee_gym:{FRISBEE}", env_config, "vector_entry_point"
    if env_id == ARM:
        env_config.setdefault("autoreset_mode", "next_step")
        return f"frisbee_gym:{ARM}", env_config, "vector_entry_point"
    raise ValueError(f"env must be {FRISBEE!r} or {ARM!r}, got {env_id!r}")


def build_config(
    env_id: str = FRISBEE,
    *,
    num_env_runners: int = 1,
    num_envs_per_env_runner: int = 1,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    train_batch_size: int | None = None,
) -> Any:
    """The RLlib ``PPOConfig`` for ``env_id`` (the ``frisbee_gym:`` id makes each env runner import the
    package, which registers the envs)."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    if num_env_runners < 0 or num_envs_per_env_runner < 1:
        raise ValueError(
            f"need num_env_runners >= 0 and num_envs_per_env_runner >= 1, got {num_env_runners}, "
            f"{num_envs_per_env_runner}"
        )
    name, env_config, mode = env_settings(env_id, env_kwargs)
    hp = rllib_ppo(env_id)
    hiddens = hp.pop("hiddens")
    if train_batch_size is not None:
        hp["train_batch_size_per_learner"] = int(train_batch_size)
        hp["minibatch_size"] = min(hp["minibatch_size"], int(train_batch_size))
    return (
        PPOConfig()
        .environment(name, env_config=env_config)
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs_per_env_runner,
            gym_env_vectorize_mode=mode,
            num_cpus_per_env_runner=1,
        )
        .training(**hp)
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=hiddens, vf_share_layers=False))
        .debugging(seed=seed)
    )


def compile_in_env_runner(env_id: str, env_kwargs: dict[str, Any] | None = None) -> Any:
    """A function for ``EnvRunnerGroup.foreach_env_runner``: in an env runner, step a throwaway copy of its
    envs (random actions) until each sub-env has ended one episode, so that every kernel a sample calls
    is compiled in that process; the runner's own envs, episodes and metrics are left alone. Returns the
    env steps it took. A nested function, so Ray ships it by value (``examples/`` is not on the env runners'
    path)."""
    name, env_config, mode = env_settings(env_id, env_kwargs)

    def compile_kernels(runner: Any) -> int:
        import gymnasium as gym
        import numpy as np

        env = gym.make_vec(name, num_envs=runner.num_envs, vectorization_mode=mode, **env_config)
        try:
            env.reset(seed=0)
            ended = np.zeros(env.num_envs, dtype=bool)
            steps = 0
            while not ended.all() and steps < 10_000:
                _, _, terminated, truncated, _ = env.step(env.action_space.sample())
                ended |= np.asarray(terminated) | np.asarray(truncated)
                steps += 1
        finally:
            env.close()
        return steps

    return compile_kernels


def train(
    env_id: str = FRISBEE,
    *,
    iterations: int = 10,
    num_env_runners: int = 1,
    num_envs_per_env_runner: int = 1,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    train_batch_size: int | None = None,
    verbose: bool = True,
) -> list[dict[str, float]]:
    """Run PPO for ``iterations``; one record per iteration (mean episode return, env steps, seconds)."""
    import ray

    if not ray.is_initialized():
        ray.init(ignore_reinit_error=True, include_dashboard=False)  # joins RAY_ADDRESS's cluster if set
    config = build_config(
        env_id,
        num_env_runners=num_env_runners,
        num_envs_per_env_runner=num_envs_per_env_runner,
        seed=seed,
        env_kwargs=env_kwargs,
        train_batch_size=train_batch_size,
    )
    from ray.rllib.utils.metrics import ENV_RUNNER_RESULTS, EPISODE_RETURN_MEAN, NUM_ENV_STEPS_SAMPLED

    algo = config.build_algo()
    records = []
    try:
        # compile the kernels in every remote env runner before the first sample() (no timeout here; see
        # the module's docstring); with no remote runners the local one samples, without a timeout
        algo.env_runner_group.foreach_env_runner(compile_in_env_runner(env_id, env_kwargs), local_env_runner=False)
        for i in range(iterations):
            t0 = time.perf_counter()
            result = algo.train()
            if ENV_RUNNER_RESULTS not in result:
                raise RuntimeError(
                    f"iteration {i + 1} sampled nothing: no env runner's sample() returned within "
                    f"sample_timeout_s = {config.sample_timeout_s} s, so RLlib dropped them and skipped the update"
                )
            runners = result[ENV_RUNNER_RESULTS]
            rec = dict(
                iteration=i + 1,
                episode_return_mean=float(runners.get(EPISODE_RETURN_MEAN, float("nan"))),
                env_steps=int(runners.get(NUM_ENV_STEPS_SAMPLED, 0)),
                seconds=time.perf_counter() - t0,
            )
            records.append(rec)
            if verbose:
                print(
                    f"iter {rec['iteration']:3d}  return {rec['episode_return_mean']:9.3f}  "
                    f"env steps {rec['env_steps']:6d}  {rec['seconds']:6.1f} s",
                    flush=True,
                )
    finally:
        algo.stop()
    return records


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", default=FRISBEE, choices=(FRISBEE, ARM))
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("--num-env-runners", type=int, default=1, help="Ray actors sampling the env (1 CPU each)")
    p.add_argument("--num-envs-per-env-runner", type=int, default=1, help="envs per runner, stepped as a batch")
    p.add_argument("--train-batch-size", type=int, default=None, help="env steps per iteration (default tuned)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--env-kwargs", type=json.loads, default=None, help='env keyword arguments as JSON')
    p.add_argument("--json", action="store_true", help="print the per-iteration records as one JSON line")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    records = train(
        args.env,
        iterations=args.iterations,
        num_env_runners=args.num_env_runners,
        num_envs_per_env_runner=args.num_envs_per_env_runner,
        seed=args.seed,
        env_kwargs=args.env_kwargs,
        train_batch_size=args.train_batch_size,
        verbose=not args.json,
    )
    if args.json:
        print(json.dumps(records))
    return 0


if __name__ == "__main__":
    sys.exit(main())
