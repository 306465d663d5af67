#!/usr/bin/env python
"""RLlib env-runner sampling speed on FrisbeeThrow-v0: one env, N single envs (RLlib's default), the native batch.

Needs the ``ray`` extra. Each row builds RLlib's PPO config from ``examples/rllib_ppo.py`` with no
remote env runners, so the local env runner samples in this process (its policy forward passes
included, as in training), and times ``env_runner.sample(num_timesteps=...)``, the rows in turn for
``--rounds`` rounds, keeping each row's best (a burst of load on a shared host then hits all rows). It also counts the
simulator calls (``simulate_batch``) per sampled env step, to show which env each runner got. Ratios
are against the one-env row of the same run.

    python benchmarks/bench_rllib.py                 # N = 64, 4096 timesteps per row and round, 3 rounds
    python benchmarks/bench_rllib.py --quick
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))


class Row:
    """One configuration: its algorithm (with the local env runner) and a simulator-call counter."""

    def __init__(self, mode: str, num_envs: int) -> None:
        import rllib_ppo

        config = rllib_ppo.build_config(rllib_ppo.FRISBEE, num_env_runners=0, num_envs_per_env_runner=num_envs)
        if mode == "sync":  # RLlib's default: gym.make_vec(..., vectorization_mode="sync") of single envs
            config = config.env_runners(gym_env_vectorize_mode="sync")
            config.env_config = {}
        self.mode, self.num_envs = mode, num_envs
        self.algo = config.build_algo()
        self.runner = self.algo.env_runner
        self.env = type(self.runner.env.unwrapped).__name__
        self.best = float("inf")
        self.calls_per_step = float("nan")

    def sample(self, timesteps: int) -> None:
        """Time one ``sample(num_timesteps=...)``; keep the best rate and the simulator calls per step."""
        from frisbee_gym.envs import frisbee_throw

        calls = [0]
        real = frisbee_throw.simulate_batch

        def counting(*args: Any, **kwargs: Any) -> Any:
            calls[0] += 1
            return real(*args, **kwargs)

        frisbee_throw.simulate_batch = counting
        try:
            t0 = time.perf_counter()
            episodes = self.runner.sample(num_timesteps=timesteps, random_actions=False)
            dt = time.perf_counter() - t0
        finally:
            frisbee_throw.simulate_batch = real
        steps = sum(len(e) for e in episodes)
        self.best = min(self.best, dt / steps)
        self.calls_per_step = calls[0] / steps

    def record(self) -> dict[str, Any]:
        return dict(mode=self.mode, num_envs=self.num_envs, env=self.env, steps_per_s=1.0 / self.best,
                    simulator_calls_per_step=self.calls_per_step)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--num-envs", type=int, default=64)
    p.add_argument("--timesteps", type=int, default=4096)
    p.add_argument("--rounds", type=int, default=3, help="rounds of all rows in turn; the best one counts")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    t = 1024 if args.quick else args.timesteps
    configs = [Row("sync", 1), Row("sync", args.num_envs), Row("native", args.num_envs)]
    for c in configs:
        c.sample(max(256, t // 8))  # warm-up: compiled kernels, torch, RLlib's connectors
    for _ in range(1 if args.quick else args.rounds):  # rows in turn each round; best round per row
        for c in configs:
            c.sample(t)
    rows = [c.record() for c in configs]
    for c in configs:
        c.algo.stop()
    ray.shutdown()
    anchor = rows[0]["steps_per_s"]
    for r in rows:
        r["ratio"] = r["steps_per_s"] / anchor
    if args.json:
        print(json.dumps(rows))
        return 0
    print(f"{'row':<28} {'env the runner got':<24} {'steps/s':>9} {'ratio':>6} {'sim calls/step':>15}")
    for r in rows:
        name = f"{r['mode']}, {r['num_envs']} env(s)"
        print(f"{name:<28} {r['env']:<24} {r['steps_per_s']:>9.0f} {r['ratio']:>6.2f} "
              f"{r['simulator_calls_per_step']:>15.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
