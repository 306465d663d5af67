#!/usr/bin/env python
"""Env-steps per second of FrisbeeThrow-v0: single env, Gymnasium's sync vector env, the native one.

Every number is printed with its ratio to the single-env anchor measured in the same run, so runs on
different machines compare. The raw ``simulate_batch`` row (the same random throws flown directly) is
the ceiling the native env can reach; the gap to it is the env's own overhead. Each row flies random
actions in the box, distance mode, no wind; the compile time of the flight core is spent before timing.

    python benchmarks/bench_env.py                 # default sizes
    python benchmarks/bench_env.py --quick         # a few seconds
    python benchmarks/bench_env.py --rtol 1e-7 --atol 1e-8   # other integrator tolerances for all rows
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from tqdm.auto import tqdm

import frisbee_gym  # noqa: F401
from frisbee_gym.envs.frisbee_throw import FrisbeeThrowEnv, ThrowTask


def _rate(fn: Any, steps_per_call: int, min_seconds: float) -> float:
    fn()  # warm-up (compilation, caches)
    calls, t0 = 0, time.perf_counter()
    while True:
        fn()
        calls += 1
        dt = time.perf_counter() - t0
        if dt >= min_seconds:
            return calls * steps_per_call / dt


def main(argv: list[str] | None = None) -> dict[str, Any]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--native-envs", type=int, default=1024)
    p.add_argument("--sync-envs", type=int, default=16)
    p.add_argument("--seconds", type=float, default=3.0, help="timing window per row")
    p.add_argument("--rtol", type=float, default=None)
    p.add_argument("--atol", type=float, default=None)
    p.add_argument("--method", choices=["ark3", "dp5"], default=None)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    if args.quick:
        args.seconds, args.native_envs = 1.0, 256
    kw = {k: v for k, v in (("rtol", args.rtol), ("atol", args.atol), ("method", args.method)) if v is not None}
    rng = np.random.default_rng(0)
    rows: dict[str, float] = {}
    bar = tqdm(total=4, desc="bench_env", leave=False)

    single = gym.make("FrisbeeThrow-v0", **kw)
    single.reset(seed=0)

    def single_step() -> None:
        single.step(rng.uniform(-1, 1, 5).astype(np.float32))
        single.reset()

    rows["single env (gym.make)"] = _rate(single_step, 1, args.seconds)
    bar.update()

    sync = SyncVectorEnv(
        [lambda: FrisbeeThrowEnv(**kw) for _ in range(args.sync_envs)], autoreset_mode=AutoresetMode.SAME_STEP
    )
    sync.reset(seed=0)
    rows[f"sync vector env x{args.sync_envs}"] = _rate(
        lambda: sync.step(rng.uniform(-1, 1, (args.sync_envs, 5)).astype(np.float32)), args.sync_envs, args.seconds
    )
    bar.update()

    n = args.native_envs
    native = gym.make_vec("FrisbeeThrow-v0", num_envs=n, **kw)
    native.reset(seed=0)
    actions = rng.uniform(-1, 1, (n, 5)).astype(np.float32)
    rows[f"native vector env x{n}"] = _rate(lambda: native.step(actions), n, args.seconds)
    bar.update()

    cfg = ThrowTask(**kw)
    release = cfg.action_to_release(actions.astype(np.float64))
    winds = np.zeros((n, 3))
    rows[f"simulate_batch x{n} (ceiling)"] = _rate(lambda: cfg.fly(release, winds), n, args.seconds)
    bar.update()
    bar.close()

    anchor = rows["single env (gym.make)"]
    if args.json:
        print(
            json.dumps(dict(tolerances=kw, steps_per_s=rows, ratio_to_single={k: v / anchor for k, v in rows.items()}))
        )
    else:
        setting = kw or "env defaults (method ark3, rtol 3e-3, atol 3e-4)"
        print(f"FrisbeeThrow-v0 env-steps/s, random actions, integrator {setting}")
        print(f"{'row':<34} {'steps/s':>10} {'x single':>9}")
        for k, v in rows.items():
            print(f"{k:<34} {v:>10.0f} {v / anchor:>9.1f}")
    return rows


if __name__ == "__main__":
    main()
