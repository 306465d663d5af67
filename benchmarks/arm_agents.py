"""ArmThrow-v0 agents from scratch: PPO and SAC over seeds, against the hand-crafted and the maximal throw.

    PYTHONPATH=. python benchmarks/arm_agents.py [--algos ppo sac] [--seeds 0 1 2] [--timesteps N]
        [--eval-episodes 20] [--oracle-generations G] [--save-dir runs/arm_agents] [--json OUT.json]

Each run is ``agents.sb3.train`` with train.py's defaults for ArmThrow-v0 (the env keyword arguments of
``frisbee_gym.hyperparams.TRAIN_ENV_KWARGS``, the tuned budget, the held release at the start and the
release curriculum), so it is ``python train.py --env ArmThrow-v0 --algo A --seed S``. Each trained policy
is then evaluated deterministically on the seeded episodes 10000, 10001, ... in the same env, as the
hand-crafted throw is. The maximal throw (``agents.arm_oracle``, CMA-ES) is searched in the same run, so
the percentages are of this run's oracle. Per run it prints the mean landing distance, that as a
percentage of the maximal and of the hand-crafted throw, and the means of the release's time into the
episode, speed, spin, spin parameter S = r w / v, joint work, the peak joint powers (the largest over
the episodes), failures and the limit penalty. Models are saved to ``--save-dir`` for
``python -m agents.arm_frames``.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np


def summarise(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Means over the episodes' records (``agents.arm.throw_record``), peaks as the largest."""
    from frisbee_gym.arm.params import DISC_DIAMETER

    def mean(key: str) -> float:
        vals = [r["info"].get(key, np.nan) for r in records]
        return float(np.nanmean(vals)) if np.isfinite(vals).any() else float("nan")

    speed, spin = mean("release_speed"), mean("release_spin")
    return {
        "distance_m": float(np.mean([r["info"].get("range_m", 0.0) for r in records])),
        "release_t_s": mean("release_t"),
        "release_after_s_min": float(np.nanmin([r["release_after_s"] for r in records])),
        "release_speed": speed, "release_spin": spin,
        "spin_parameter": 0.5 * DISC_DIAMETER * spin / speed,
        "release_alpha": mean("release_alpha"), "work_j": mean("work"),
        "peak_power_w": np.max([r["peak_power"] for r in records], axis=0).round(0).tolist(),
        "peak_total_power_w": float(max(r["peak_total_power"] for r in records)),
        "failures": int(sum("failure" in r["info"] for r in records)),
        "limit_penalty": float(sum(r["limit_penalty"] for r in records)),
    }


def evaluate_policy(policy_for, episodes: int, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """``policy_for(env)`` evaluated on the seeded episodes 10000.. in ``ArmThrow-v0(**env_kwargs)``."""
    import gymnasium as gym

    from agents.arm import throw_record
    from frisbee_gym.envs import ARM_THROW_ID

    env = gym.make(ARM_THROW_ID, **env_kwargs)
    policy = policy_for(env)
    out = summarise([throw_record(env, policy, 10_000 + i) for i in range(episodes)])
    env.close()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algos", nargs="+", default=["ppo", "sac"], choices=("ppo", "sac"))
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--timesteps", type=int, default=None, help="training budget (default: the tuned one)")
    ap.add_argument("--eval-episodes", type=int, default=20)
    ap.add_argument("--oracle-generations", type=int, default=None,
                    help="CMA-ES generations (default: agents.arm_oracle.GENERATIONS; 0: none)")
    ap.add_argument("--save-dir", default="runs/arm_agents")
    ap.add_argument("--json", default=None, help="also write the results to this JSON file")
    args = ap.parse_args()

    import pathlib

    import frisbee_gym  # noqa: F401
    from agents.arm import ArmHandcrafted
    from agents.arm_oracle import GENERATIONS, maximal_throw
    from agents.sb3 import train
    from frisbee_gym.envs import ARM_THROW_ID
    from frisbee_gym.hyperparams import train_env_kwargs

    kw = train_env_kwargs(ARM_THROW_ID)
    results: dict[str, Any] = {"env_kwargs": kw}
    generations = GENERATIONS if args.oracle_generations is None else args.oracle_generations
    if generations:
        orc = maximal_throw(generations=generations, show_progress=True)
        results["maximal"] = {"distance_m": float(orc["oracle"]["info"]["range_m"]), "seconds": orc["seconds"]}
        print(f"maximal throw: {results['maximal']['distance_m']:.2f} m ({orc['seconds']:.0f} s)", flush=True)
    hand = evaluate_policy(ArmHandcrafted, args.eval_episodes, kw)
    results["handcrafted"] = hand
    print(f"hand-crafted: {hand['distance_m']:.2f} m", flush=True)
    pathlib.Path(args.save_dir).mkdir(parents=True, exist_ok=True)
    runs = []
    for algo in args.algos:
        for seed in args.seeds:
            t0 = time.perf_counter()
            model = train(algo, ARM_THROW_ID, timesteps=args.timesteps, seed=seed, env_kwargs=kw, progress=False)
            seconds = time.perf_counter() - t0
            path = f"{args.save_dir}/{algo}_s{seed}.zip"
            model.save(path)
            row = {"algo": algo, "seed": seed, "train_s": seconds, "model": path,
                   **evaluate_policy(lambda env, m=model: m, args.eval_episodes, kw)}
            runs.append(row)
            print(json.dumps(row), flush=True)
    results["runs"] = runs
    print(table(results))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(results, indent=1))


def table(results: dict[str, Any]) -> str:
    """The runs as a Markdown table, the hand-crafted throw first."""
    best = results.get("maximal", {}).get("distance_m", float("nan"))
    hand = results["handcrafted"]["distance_m"]
    head = ("| agent | distance (m) | % of maximal | % of hand-crafted | release after t0 (s), min | speed (m/s) | "
            "spin (rad/s) | S | work (J) | peak power per DOF (W) | failures | limit penalty | train (s) |")
    lines = [head, "|" + "---|" * 13]
    rows = [("hand-crafted", results["handcrafted"], float("nan"))]
    rows += [(f"{r['algo'].upper()} seed {r['seed']}", r, r["train_s"]) for r in results["runs"]]
    for name, r, secs in rows:
        lines.append(
            f"| {name} | {r['distance_m']:.2f} | {100 * r['distance_m'] / best:.0f} "
            f"| {100 * r['distance_m'] / hand:.0f} "
            f"| {r['release_after_s_min']:.3f} | {r['release_speed']:.2f} | {r['release_spin']:+.1f} "
            f"| {r['spin_parameter']:.2f} | {r['work_j']:.1f} | {', '.join(f'{p:.0f}' for p in r['peak_power_w'])} "
            f"| {r['failures']} | {r['limit_penalty']:.3f} | {secs:.0f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
