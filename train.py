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

For ``ArmThrow-v0`` train.py trains and evaluates with the env keyword arguments of
``frisbee_gym.hyperparams.TRAIN_ENV_KWARGS`` (the env's own excitations with potential-based shaping, no
residual, no guard; docs/arm.md), then ``--reward``, then ``--env-kwargs`` on top; ``--plain-env`` drops
them (the env's own defaults: sparse reward, no shaping).
    python train.py --algo ppo --save runs/ppo_distance.zip --tensorboard-log runs/tb
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

ALGOS = ("ppo", "sac", "handcrafted", "oracle", "random")
FRISBEE = "FrisbeeThrow-v0"
ARM = "ArmThrow-v0"


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--env", default=FRISBEE, help=f"environment id ({FRISBEE} or {ARM}; default {FRISBEE})")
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
    p.add_argument("--wind", choices=("none", "random"), default="none", help=f"{FRISBEE} wind (default none)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel envs for training (default: tuned)")
    p.add_argument("--env-kwargs", default=None, metavar="JSON",
                   help='more env keyword arguments as a JSON object, e.g. \'{"release_alpha_range_deg": [-10, 30]}\'')
    p.add_argument("--plain-env", action="store_true",
                   help="the env's own defaults, without train.py's tuned env keyword arguments (ArmThrow-v0)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--save", default=None, help="save the trained SB3 model to this path")
    p.add_argument("--tensorboard-log", default=None,
                   help="tensorboard log dir ('' for none; default runs/tensorboard when tensorboard is installed)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.eval_episodes < 1:
        p.error("--eval-episodes must be >= 1")
    if args.timesteps is not None and args.timesteps < 1:
        p.error("--timesteps must be >= 1")
    env = args.env.split(":")[-1]
    if env not in (FRISBEE, ARM):
        p.error(f"--env must be {FRISBEE} or {ARM}, got {args.env!r}")
    args.env = env
    if env == ARM and args.algo == "oracle":
        p.error(
            f"--algo oracle is defined only for {FRISBEE}: the oracle searches release conditions over the "
            f"batched flight simulator, and {ARM} has no such batched search"
        )
    if env == ARM and args.wind != "none":
        p.error(f"--wind applies to {FRISBEE} only")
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
    if args.env == ARM and args.reward is not None:
        kw["reward"] = args.reward
    if args.env == FRISBEE:
        kw["reward"] = args.reward or "distance"
        if args.wind == "random":
            kw["wind"] = "random"
    kw.update(getattr(args, "env_kwargs", None) or {})
    return kw


def make_agent(name: str, args: argparse.Namespace, kwargs: dict[str, Any], progress: bool) -> tuple[Any, float]:
    """The agent for ``name`` and the seconds spent training or preparing it."""
    import gymnasium as gym

    import frisbee_gym  # noqa: F401

    t0 = time.perf_counter()
    if name in ("ppo", "sac"):
        from agents.sb3 import train

        tb = args.tensorboard_log
        if tb is None:  # the default: log only if the optional tensorboard package is there
            import importlib.util

            tb = "runs/tensorboard" if importlib.util.find_spec("tensorboard") is not None else None
        tb = tb or None
        model = train(
            name,
            args.env,
            timesteps=args.timesteps,
            seed=args.seed,
            env_kwargs=kwargs,
            n_envs=args.n_envs,
            tensorboard_log=tb,
            progress=progress,
        )
        if args.save:
            model.save(args.save)
        return model, time.perf_counter() - t0
    if args.env == ARM:
        env = gym.make(ARM, **kwargs)
        if name == "handcrafted":
            from agents.arm import ArmHandcrafted

            return ArmHandcrafted(env), time.perf_counter() - t0
        from agents.baselines import RandomAgent

        return RandomAgent(env, seed=args.seed), time.perf_counter() - t0
    from agents.baselines import HandcraftedThrow, OracleAgent, RandomAgent
    from frisbee_gym.envs.frisbee_throw import ThrowTask

    cfg = ThrowTask(**kwargs)
    if name == "random":
        return RandomAgent(cfg.action_space(), seed=args.seed), 0.0
    if name == "handcrafted":
        return HandcraftedThrow(cfg), 0.0
    # one search per distinct observation: distance mode without wind has one, target mode one per episode
    size = (
        dict(population=256, iterations=10)
        if not cfg.has_target and not cfg.has_wind
        else dict(population=128, iterations=6)
    )
    oracle = OracleAgent(cfg, seed=args.seed, show_progress=progress, **size)
    return oracle, 0.0


RL_EXTRA_HINT = (
    "train.py needs Stable-Baselines3 and torch, the 'rl' extra of frisbee-gym (not part of a plain "
    "install): pip install torch==2.13.0 (the CPU wheel first), then pip install -e \".[rl]\" "
    "(or \".[dev]\", which includes it)"
)


def require_rl_extra() -> None:
    """Exit with the install command when the ``rl`` extra (Stable-Baselines3, torch) is missing."""
    import importlib.util

    missing = [m for m in ("stable_baselines3", "torch") if importlib.util.find_spec(m) is None]
    if missing:
        raise SystemExit(f"{RL_EXTRA_HINT}; missing: {', '.join(missing)}")


def run(argv: list[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    require_rl_extra()
    t_start = time.perf_counter()
    kwargs = env_kwargs(args)
    progress = not args.no_progress and not args.json
    if args.algo is not None:
        names = [args.algo]
    else:
        names = ["random", "handcrafted", "ppo"] + (["oracle"] if args.env == FRISBEE else [])
    from agents.sb3 import evaluate

    rows: dict[str, dict[str, Any]] = {}
    for name in names:
        try:
            agent, seconds = make_agent(name, args, kwargs, progress)
        except ImportError as err:  # an optional package the agent needs
            raise SystemExit(f"cannot build {name} for {args.env}: {err}") from err
        ev = evaluate(agent, args.env, n_episodes=args.eval_episodes, seed=args.eval_seed, env_kwargs=kwargs)
        rows[name] = dict(ev.as_dict(), prepare_seconds=seconds)
    main = args.algo or "ppo"
    out: dict[str, Any] = dict(
        env=args.env,
        algo=main,
        env_kwargs=kwargs,
        seed=args.seed,
        timesteps=effective_timesteps(main, args.env, args.timesteps),
        eval_seed=args.eval_seed,
        mean_reward=rows[main]["mean_reward"],
        std_reward=rows[main]["std_reward"],
        n_episodes=rows[main]["n_episodes"],
        env_means=rows[main]["env_means"],
        rows=rows,
        total_seconds=time.perf_counter() - t_start,
    )
    if args.json:
        print(json.dumps(out))
    else:
        print(format_table(out))
    return out


def effective_timesteps(algo: str, env_id: str, timesteps: int | None) -> int | None:
    """The training budget actually used (the tuned default when --timesteps is not given)."""
    if algo not in ("ppo", "sac"):
        return None
    from agents.sb3 import default_timesteps

    return int(timesteps) if timesteps is not None else default_timesteps(algo, env_id)


def format_table(out: dict[str, Any]) -> str:
    rows = out["rows"]
    oracle = rows.get("oracle", {}).get("mean_reward")
    extra = [
        k for k in ("landing_x", "hit", "miss_distance", "flight_time") if k in next(iter(rows.values()))["env_means"]
    ]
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


def main(argv: list[str] | None = None) -> int:
    run(argv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
