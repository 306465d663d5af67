#!/usr/bin/env python
"""Throughput of a release sweep as Ray tasks (examples/ray_sweep.py) against one process's simulate_batch.

Needs the ``ray`` extra. Flies the same random releases (FrisbeeThrow-v0's action box, P&C model,
ark3 at rtol 3e-3) three ways and prints flights/s with the ratio to the one-process multi-core batch
of the same run: ``simulate_batch`` in this process on all cores (numba ``prange``), the same on one
core, and Ray tasks of ``--block-size`` rows on a local Ray of ``--cpus`` workers (one core each). The
Ray row is timed after a warm-up sweep that loads the compiled kernels in every worker (its time is
printed too). The rows run in turn for ``--rounds`` rounds; each row's best round counts. It also
checks that the Ray results equal the one-process batch's.

    python benchmarks/bench_ray_sweep.py                  # 200,000 releases, 2 CPUs
    python benchmarks/bench_ray_sweep.py --n 20000 --block-size 2500
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))


def main(argv: list[str] | None = None) -> int:
    import ray
    import ray_sweep

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=200_000)
    p.add_argument("--block-size", type=int, default=25_000)
    p.add_argument("--cpus", type=int, default=2)
    p.add_argument("--rounds", type=int, default=3, help="rounds of all rows in turn; the best one counts")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    rel = ray_sweep.random_releases(a.n)
    ray_sweep.fly_block(rel[:64], parallel=True)  # compile / load both kernels before timing
    ray_sweep.fly_block(rel[:64], parallel=False)
    t0 = time.perf_counter()
    ray.init(num_cpus=a.cpus, include_dashboard=False, log_to_driver=False)
    t_init = time.perf_counter() - t0
    t0 = time.perf_counter()
    ray_sweep.sweep(rel[: a.cpus * 256], block_size=256)  # warm-up: every worker loads the kernel
    t_first = time.perf_counter() - t0
    ray_name = f"Ray tasks, {a.cpus} workers"
    runs = {
        "one process, all cores": lambda: ray_sweep.fly_block(rel, parallel=True),
        "one process, one core": lambda: ray_sweep.fly_block(rel, parallel=False),
        ray_name: lambda: ray_sweep.sweep(rel, block_size=a.block_size),
    }
    rows = dict.fromkeys(runs, float("inf"))
    outputs = {}
    for _ in range(a.rounds):  # the rows in turn each round; each row's best round counts
        for name, run in runs.items():
            t0 = time.perf_counter()
            outputs[name] = run()
            rows[name] = min(rows[name], time.perf_counter() - t0)
    ray.shutdown()
    ref, out = outputs["one process, all cores"], outputs[ray_name]
    diff = float(np.nanmax(np.abs(out - ref)))
    anchor = a.n / rows["one process, all cores"]
    result = dict(n=a.n, block_size=a.block_size, ray_init_s=t_init, ray_warmup_s=t_first, max_abs_diff=diff,
                  rows={k: dict(seconds=v, flights_per_s=a.n / v, ratio=a.n / v / anchor) for k, v in rows.items()})
    if a.json:
        print(json.dumps(result))
        return 0
    print(f"{a.n} releases, blocks of {a.block_size}; ray.init {t_init:.1f} s, warm-up sweep {t_first:.1f} s")
    for k, v in result["rows"].items():
        print(f"{k:<26} {v['seconds']:7.2f} s {v['flights_per_s']:>10,.0f} flights/s  ratio {v['ratio']:.2f}")
    print(f"max |Ray - one process| over all result columns: {diff:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
