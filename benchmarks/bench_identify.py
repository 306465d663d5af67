"""Benchmark of the estimator (Sec. 3.3.3-3.3.4): three flights at 200 Hz, all 10 coefficients + each flight's
initial conditions (11 free of 12: gamma is unobservable from COM tracks), from guessed initial
conditions to convergence.

Anchors measured in the same run:
* one batched simulation of the three flights (the cost of one residual evaluation);
* the thesis's way of building one Jacobian, 10 + 12n separate simulations (Sec. 3.3.3), against
  our one batched call.

Usage: ``python benchmarks/bench_identify.py [--repeat 3] [--flights 3] [--rate 200]``
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from frisbee_gym.identify.fit import COEFFICIENT_NAMES, Problem, fit_flights
from frisbee_gym.identify.synth import THESIS_LIKE, make_flights, truth_coefficients
from frisbee_gym.physics import public_to_thesis, simulate_batch, thesis_to_public


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--flights", type=int, default=3)
    ap.add_argument("--rate", type=float, default=200.0)
    args = ap.parse_args()
    data, truth = make_flights(THESIS_LIKE[: args.flights], noise_m=0.002, seed=1, rate_hz=args.rate)
    n = sum(len(f.t) for f in data.flights)
    print(f"{args.flights} flights, {n} samples at {args.rate:g} Hz, 2 mm noise; cpu count {os.cpu_count()}, "
          f"load average {os.getloadavg()[0]:.1f}")
    # warm up (numba compilation, caches)
    fit_flights(data, "hummel-long", fit=COEFFICIENT_NAMES, max_nfev=3)

    prob = Problem(data, "hummel-long", fit=COEFFICIENT_NAMES, initial_thesis=public_to_thesis(truth.initial))
    u = np.zeros(prob.n_u)
    params, s12 = prob.unpack(u)
    t0 = time.perf_counter()
    for _ in range(args.repeat):
        simulate_batch(thesis_to_public(s12), model=prob.model, params=params, t_eval=prob.teval,
                       t_end=prob.t_end, ground=False, rtol=prob.rtol, atol=prob.atol)
    t_sim = (time.perf_counter() - t0) / args.repeat
    t0 = time.perf_counter()
    prob.jacobian(u + 1e-9)
    t_jac = time.perf_counter() - t0
    rows = prob.n_global * prob.n_flights + prob.n_ic * prob.n_flights
    t0 = time.perf_counter()
    for i in range(rows):
        k = i % prob.n_flights
        simulate_batch(thesis_to_public(s12[k:k + 1]), model=prob.model, params=params[k:k + 1],
                       t_eval=prob.teval[k], t_end=prob.t_end, ground=False, rtol=prob.rtol, atol=prob.atol)
    t_sep = time.perf_counter() - t0

    times, results = [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        res = fit_flights(data, "hummel-long", fit=COEFFICIENT_NAMES)
        times.append(time.perf_counter() - t0)
        results.append(res)
    res = results[-1]
    tc = truth_coefficients(truth)
    worst = max(abs(res.coefficients[k] - v) / max(res.coefficient_std[k], 1e-300) for k, v in tc.items())
    best = min(times)
    print(f"anchor: one batched simulation of the {args.flights} flights      {1e3 * t_sim:8.1f} ms")
    print(f"one Jacobian ({rows} perturbed flights) in one batched call {1e3 * t_jac:8.1f} ms "
          f"= {t_jac / t_sim:5.1f} x anchor")
    print(f"the same as {rows} separate simulations                  {1e3 * t_sep:8.1f} ms "
          f"= {t_sep / t_sim:5.1f} x anchor ({t_sep / t_jac:.2f} x the batched call)")
    print(f"fit to convergence: best of {args.repeat} {best:6.2f} s = {best / t_sim:6.0f} x anchor "
          f"({res.nfev} evaluations, {res.njev} Jacobians, {res.message})")
    print(f"rms {1e3 * res.rms_m:.2f} mm (noise level {1e3 * math.sqrt(3) * 0.002:.2f} mm); worst coefficient "
          f"error {worst:.1f} std; target <= 5 s: {'met' if best <= 5 else 'NOT met'}")


if __name__ == "__main__":
    main()
