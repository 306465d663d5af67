#!/usr/bin/env python
"""Train and evaluate agents on the frisbee-gym environments.

``python train.py`` (no arguments) trains PPO on ``FrisbeeThrow-v0`` (distance) on the native batched
env, then prints one table: random, hand-crafted, PPO and the search oracle, each as mean +- std of the
episode reward over ``--eval-episodes`` seeded evaluation episodes (seeds ``--eval-seed + i``).

Examples::

    python train.py                                      # the table, PPO distance
    python train.py --algo sac --reward target --seed 1 --json
    python train.py --algo oracle --reward target --json
    python train.py --env ArmThrow-v0 --algo handcrafted
    python train.py --env ArmThrow-v0 --algo ppo --seed 1   # the tuned default: excitations + shaping
    python train.py --env ArmThrow-v0 --algo sac --env-kwargs '{"action_mode": "residual"}'  # residual mode
    python train.py --env ArmThrow-v0 --algo ppo --plain-env  # the env's own plain setting (no shaping)
    python train.py --algo ppo --save runs/ppo_distance.zip --tensorboard-log runs/tb
    python train.py --algo ppo --load runs/ppo_distance.zip   # evaluate a saved model, no training

For ``ArmThrow-v0`` train.py trains and evaluates with the env keyword arguments of
``frisbee_gym.hyperparams.TRAIN_ENV_KWARGS`` (the env's own excitations with potential-based shaping, no
residual, no guard; docs/arm.md), then ``--reward``, then ``--env-kwargs`` on top; ``--plain-env`` drops
them (the env's own defaults: sparse reward, no shaping).

Only PPO and SAC need Stable-Baselines3 and torch (the ``rl`` extra), and train.py imports them only
for those: ``--algo random``, ``handcrafted`` and ``oracle`` run in a plain install
(:mod:`agents.evaluate`).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from agents.evaluate import BASELINES, TRAINED, evaluate_agents, format_table, load_trained, make_baseline
from frisbee_gym.envs import ARM_THROW_ID, ENV_IDS, FRISBEE_THROW_ID

ALGOS = TRAINED + BASELINES


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--env", default=FRISBEE_THROW_ID,
                   help=f"environment id ({' or '.join(ENV_IDS)}; default {FRISBEE_THROW_ID})")
    p.add_argument(
        "--algo",
        choices=ALGOS,
        default=None,
        help="one agent to train/evaluate; default: the table of random, handcrafted, ppo and oracle",
    )
    p.add_argument("--timesteps", type=int, default=None, help="training env steps (default: the tuned budget)")
    p.add_argument("--seed", type=int, default=0, help="training seed (default 0)")
    p.add_argument("--eval-episodes", type=int, default=100, help="seeded evaluation episodes (default 100)")
    p.add_argument("--eval-seed", type=int, default=10_000, help="seed of the first evaluation episode")
    p.add_argument(
        "--reward",
        choices=("distance", "target"),
        default=None,
        help="reward mode, both envs (default distance)",
    )
    p.add_argument("--wind", choices=("none", "random"), default="none", help=f"{FRISBEE_THROW_ID} wind (default none)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel envs for training (default: tuned)")
    p.add_argument("--env-kwargs", default=None, metavar="JSON",
                   help='more env keyword arguments as a JSON object, e.g. \'{"release_alpha_range_deg": [-10, 30]}\'')
    p.add_argument("--plain-env", action="store_true",
                   help="the env's own defaults, without train.py's tuned env keyword arguments (ArmThrow-v0)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--save", default=None, help="save the trained SB3 model to this path")
    p.add_argument("--load", default=None, metavar="PATH",
                   help="evaluate this saved SB3 model of --algo (ppo or sac) instead of training one")
    p.add_argument("--tensorboard-log", default=None,
                   help="tensorboard log dir ('' for none; default runs/tensorboard when tensorboard is installed)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.eval_episodes < 1:
        p.error("--eval-episodes must be >= 1")
    if args.timesteps is not None and args.timesteps < 1:
        p.error("--timesteps must be >= 1")
    env = args.env.split(":")[-1]
    if env not in ENV_IDS:
        p.error(f"--env must be {FRISBEE_THROW_ID} or {ARM_THROW_ID}, got {args.env!r}")
    args.env = env
    if env == ARM_THROW_ID and args.algo == "oracle":
        p.error(
            f"--algo oracle is defined only for {FRISBEE_THROW_ID}: the oracle searches release conditions over the "
            f"batched flight simulator, and {ARM_THROW_ID} has no such batched search"
        )
    if args.load is not None and args.algo not in TRAINED:
        p.error(f"--load needs --algo {' or '.join(TRAINED)}")
    if env == ARM_THROW_ID and args.wind != "none":
        p.error(f"--wind applies to {FRISBEE_THROW_ID} only")
    extra = {}
    if args.env_kwargs is not None:
        try:
            extra = json.loads(args.env_kwargs)
        except json.JSONDecodeError as e:
            p.error(f"--env-kwargs is not valid JSON: {e}")
        if not isinstance(extra, dict):
            p.error("--env-kwargs must be a JSON object")
    args.env_kwargs = extra
    return args


def env_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    from frisbee_gym.hyperparams import train_env_kwargs

    kw: dict[str, Any] = {} if getattr(args, "plain_env", False) else train_env_kwargs(args.env)
    if args.env == ARM_THROW_ID and args.reward is not None:
        kw["reward"] = args.reward
    if args.env == FRISBEE_THROW_ID:
        kw["reward"] = args.reward or "distance"
        if args.wind == "random":
            kw["wind"] = "random"
    kw.update(getattr(args, "env_kwargs", None) or {})
    return kw


def make_agent(name: str, args: argparse.Namespace, kwargs: dict[str, Any], progress: bool) -> tuple[Any, float]:
    """The agent for ``name`` and the seconds spent training, loading or preparing it."""
    t0 = time.perf_counter()
    if name in BASELINES:
        agent = make_baseline(name, args.env, env_kwargs=kwargs, seed=args.seed, progress=progress)
        return agent, time.perf_counter() - t0
    if args.load is not None:
        return load_trained(name, args.load), time.perf_counter() - t0
    from agents.sb3 import train

    tb = args.tensorboard_log
    if tb is None:  # the default: log only if the optional tensorboard package is there
        import importlib.util

        tb = "runs/tensorboard" if importlib.util.find_spec("tensorboard") is not None else None
    model = train(
        name,
        args.env,
        timesteps=args.timesteps,
        seed=args.seed,
        env_kwargs=kwargs,
        n_envs=args.n_envs,
        tensorboard_log=tb or None,
        progress=progress,
    )
    if args.save:
        model.save(args.save)
    return model, time.perf_counter() - t0


RL_EXTRA_HINT = (
    "PPO and SAC need Stable-Baselines3 and torch, the 'rl' extra of frisbee-gym (not part of a plain "
    "install): pip install torch==2.13.0 (the CPU wheel first), then pip install -e \".[rl]\" "
    "(or \".[dev]\", which includes it); --algo random, handcrafted and oracle run without them"
)


def require_rl_extra() -> None:
    """Exit with the install command when the ``rl`` extra (Stable-Baselines3, torch) is missing."""
    import importlib.util

    missing = [m for m in ("stable_baselines3", "torch") if importlib.util.find_spec(m) is None]
    if missing:
        raise SystemExit(f"{RL_EXTRA_HINT}; missing: {', '.join(missing)}")


def agent_names(args: argparse.Namespace) -> list[str]:
    """The agents of the run: ``--algo``, or the table of random, handcrafted, ppo (and oracle)."""
    if args.algo is not None:
        return [args.algo]
    return ["random", "handcrafted", "ppo"] + (["oracle"] if args.env == FRISBEE_THROW_ID else [])


def run(argv: list[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    names = agent_names(args)
    if any(n in TRAINED for n in names):
        require_rl_extra()
    t_start = time.perf_counter()
    kwargs = env_kwargs(args)
    progress = not args.no_progress and not args.json
    agents: dict[str, tuple[Any, float]] = {}
    for name in names:
        try:
            agents[name] = make_agent(name, args, kwargs, progress)
        except ImportError as err:  # an optional package the agent needs
            raise SystemExit(f"cannot build {name} for {args.env}: {err}") from err
    rows = evaluate_agents(agents, args.env, n_episodes=args.eval_episodes, seed=args.eval_seed, env_kwargs=kwargs)
    main = args.algo or "ppo"
    trained_here = main in TRAINED and args.load is None
    out: dict[str, Any] = dict(
        env=args.env,
        algo=main,
        env_kwargs=kwargs,
        seed=args.seed,
        timesteps=effective_timesteps(main, args.env, args.timesteps) if trained_here else None,
        eval_seed=args.eval_seed,
        mean_reward=rows[main]["mean_reward"],
        std_reward=rows[main]["std_reward"],
        n_episodes=rows[main]["n_episodes"],
        env_means=rows[main]["env_means"],
        rows=rows,
        total_seconds=time.perf_counter() - t_start,
    )
    print(json.dumps(out) if args.json else format_table(out))
    return out


def effective_timesteps(algo: str, env_id: str, timesteps: int | None) -> int | None:
    """The training budget actually used (the tuned default when --timesteps is not given)."""
    if algo not in TRAINED:
        return None
    from frisbee_gym.hyperparams import default_timesteps

    return int(timesteps) if timesteps is not None else default_timesteps(algo, env_id)


def main(argv: list[str] | None = None) -> int:
    run(argv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
