#!/usr/bin/env python
"""Large release sweeps on a Ray cluster: split a releases CSV into blocks, fly each block as one Ray task.

Needs the ``ray`` extra. Reads the same CSV as ``frisbee-gym simulate --batch`` (header
``speed,spin,pitch,roll,aoa,height``) and writes the same results CSV; each block is one
``simulate_batch`` call in a Ray worker, with the single-core kernel (``parallel=False``), since Ray
already gives each task a core of its own.

    python examples/ray_sweep.py releases.csv --out results.csv               # local Ray, all cores
    python examples/ray_sweep.py --make-releases 1000000 releases.csv          # a random sweep to fly
    RAY_ADDRESS=HEAD_IP:6379 python examples/ray_sweep.py releases.csv --out results.csv --block-size 20000

On a cluster: ``ray start --head`` on one machine, ``ray start --address HEAD_IP:6379`` on each other
(with frisbee-gym installed in the same Python environment), then run this anywhere with
``RAY_ADDRESS`` set. Only the driver reads and writes the CSVs; the blocks travel through Ray's
object store, so the files need not be on the workers. Blocks are flown in any order and reassembled in
file order. The flights are the same as one ``simulate_batch`` call over the whole file (each flight is
integrated on its own, so the split changes nothing).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from frisbee_gym.cli import RELEASE_COLUMNS, RESULT_COLUMNS, read_releases
from frisbee_gym.physics import FLIGHT_INTEGRATOR

# The envs' fast setting (IMEX ark3 at rtol 3e-3: every landing within ~1 cm, docs/benchmarks.md).
FAST = dict(FLIGHT_INTEGRATOR)


def fly_block(releases: np.ndarray, model: str = "potts-crowther", parallel: bool = False,
              **integration: Any) -> np.ndarray:
    """Fly (n, 6) releases (the CSV's columns) with one ``simulate_batch`` call.

    Returns:
        (n, 6) array of ``RESULT_COLUMNS``: landed (0/1), flight time (s), range, lateral, peak height (m),
        landing speed (m/s).
    """
    from frisbee_gym.physics import release_states, simulate_batch

    res = simulate_batch(release_states(*np.asarray(releases, float).T), model=model, parallel=parallel,
                         **(integration or FAST))
    return np.column_stack([res.landed.astype(float), res.flight_time_s, res.range_m, res.lateral_m,
                            res.peak_height_m, res.landing_speed_m_s])


def sweep(releases: np.ndarray, *, block_size: int = 50_000, model: str = "potts-crowther",
          **integration: Any) -> np.ndarray:
    """Fly all ``releases`` as Ray tasks of ``block_size`` rows; results in the input's row order."""
    import ray

    if block_size < 1:
        raise ValueError(f"block_size must be >= 1, got {block_size}")
    releases = np.asarray(releases, float)
    if releases.ndim != 2 or releases.shape[1] != len(RELEASE_COLUMNS):
        raise ValueError(f"releases must be (n, {len(RELEASE_COLUMNS)}) {RELEASE_COLUMNS}, got {releases.shape}")
    if not ray.is_initialized():
        ray.init(include_dashboard=False)  # joins the cluster at RAY_ADDRESS if set, else starts one
    module = sys.modules[fly_block.__module__]
    if module.__name__ != "__main__":  # this file is not on the workers' path: ship the function itself
        ray.cloudpickle.register_pickle_by_value(module)
    task = ray.remote(num_cpus=1)(fly_block)
    n_blocks = max(1, -(-len(releases) // block_size))
    refs = [task.remote(block, model, False, **integration) for block in np.array_split(releases, n_blocks)]
    return np.concatenate(ray.get(refs))


def random_releases(n: int, seed: int = 0) -> np.ndarray:
    """``n`` releases drawn uniformly over the ranges of FrisbeeThrow-v0's action box (a sweep to fly)."""
    rng = np.random.default_rng(seed)
    lo = np.array([8.0, 20.0, -5.0, -30.0, -5.0, 1.0])
    hi = np.array([22.0, 80.0, 25.0, 30.0, 25.0, 1.0])
    return lo + (hi - lo) * rng.random((n, 6))


def write_csv(path: Path, rows: np.ndarray, header: tuple[str, ...]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows([[f"{v:.10g}" for v in row] for row in rows])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("releases", type=Path, help="releases CSV (header speed,spin,pitch,roll,aoa,height)")
    p.add_argument("--out", type=Path, help="results CSV (the columns of frisbee-gym simulate --batch)")
    p.add_argument("--block-size", type=int, default=50_000, help="releases per Ray task")
    p.add_argument("--model", default="potts-crowther")
    p.add_argument("--make-releases", type=int, metavar="N", help="write N random releases to RELEASES and stop")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    if a.make_releases is not None:
        write_csv(a.releases, random_releases(a.make_releases, a.seed), RELEASE_COLUMNS)
        return 0
    if a.out is None:
        p.error("--out RESULTS.csv is needed to fly a sweep")
    rel = read_releases(a.releases)
    t0 = time.perf_counter()
    out = sweep(rel, block_size=a.block_size, model=a.model)
    seconds = time.perf_counter() - t0
    write_csv(a.out, np.column_stack([rel, out]), RELEASE_COLUMNS + RESULT_COLUMNS)
    summary = dict(n=len(rel), landed=int(out[:, 0].sum()), mean_range_m=float(out[:, 2].mean()),
                   flight_seconds=seconds, flights_per_s=len(rel) / seconds, out=str(a.out))
    print(json.dumps(summary) if a.json else
          f"{len(rel)} releases flown in {seconds:.1f} s ({len(rel) / seconds:,.0f} flights/s), "
          f"{summary['landed']} landed, mean range {summary['mean_range_m']:.2f} m -> {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
