#!/usr/bin/env python
"""ns per right-hand-side evaluation of the flight kernels, for comparing two versions of the code.

1,000 thesis-range releases (speed 10-20 m/s, spin 30-70 rad/s, pitch 0-15 deg, roll -10..10 deg, aoa
0-10 deg) in one serial ``simulate_batch`` call per model and method (ark3 at rtol 1e-2, dp5 at 1e-4),
best of three; the compile is spent first. To compare two checkouts A and B, run them as alternating
processes in the same minutes (this host's speed drifts):

    for r in 1 2 3; do for t in A B; do (cd $t && PYTHONPATH=$PWD python benchmarks/bench_eval_cost.py); done; done
"""

from __future__ import annotations

import time

import numpy as np

from frisbee_gym.physics import release_states, simulate_batch


def main() -> dict[str, float]:
    rng = np.random.default_rng(0)
    n = 1000
    Y = release_states(rng.uniform(10, 20, n), rng.uniform(30, 70, n), rng.uniform(0, 15, n),
                       rng.uniform(-10, 10, n), rng.uniform(0, 10, n))
    out = {}
    for model in ("potts-crowther", "hummel-long"):
        for method, tol in (("ark3", 1e-2), ("dp5", 1e-4)):
            simulate_batch(Y[:2], model=model, method=method, rtol=tol, atol=tol / 10, parallel=False)
            best = np.inf
            for _ in range(3):
                t0 = time.perf_counter()
                b = simulate_batch(Y, model=model, method=method, rtol=tol, atol=tol / 10, parallel=False)
                best = min(best, (time.perf_counter() - t0) / b.n_rhs.sum())
            out[f"{model} {method}"] = best * 1e9
    print(" ".join(f"{k}={v:.1f}" for k, v in out.items()) + "  (ns per evaluation)")
    return out


if __name__ == "__main__":
    main()
