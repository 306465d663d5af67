"""Benchmark of the estimator (Sec. 3.3.3-3.3.4): three flights at 200 Hz, all 10 coefficients + each flight's
initial conditions (11 free of 12: gamma is unobservable from COM tracks), from guessed initial
conditions to convergence.

Anchors measured in the same run:
* one batched simulation of the three flights (the cost of one residual evaluation);
* the thesis's way of building one Jacobian, 10 + 12n separate simulations (Sec. 3.3.3), against
  our one batched call.

Usage: ``python benchmarks/bench_identify.py [--repeat 3] [--flights 3] [--rate 200]``

``--real``: instead, the joint fit of the two measured shotshaper drives (tests/data, top view, 30 Hz,
6 s) from the data alone (continuation over the time horizon) with the declared model, then
with the ``shear`` effect from that solution, against an anchor of one batched simulation of the two throws;
target <= 5 minutes each.

``--sensor``: instead, the joint fit of the three instrumented-Ultrastar logs (tests/data/flatball-ins: a
backhand, a forehand and a hammer) as ``frisbee-gym identify`` runs it with the declared model (each log's
own fit from its start, spread over ``--workers`` processes, then the joint fit with the coefficients
shared, ``CLo,CNr``), against an anchor of one prediction of the three logs' rows; target <= 5 minutes
(issue 20).

``--seeds 12,31,32,33,34``: instead, the whole loop (:func:`frisbee_gym.identify.select.identify`) on the
test suite's wind and control sets (tests/test_identify_robust.py) for each noise seed, and how often each
effect is chosen, with the wall time of each run.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import numpy as np

from frisbee_gym.identify.fit import fit_flights
from frisbee_gym.identify.params import COEFFICIENT_NAMES
from frisbee_gym.identify.problem import Problem
from frisbee_gym.identify.synth import THESIS_LIKE, make_flights, truth_coefficients
from frisbee_gym.physics import public_to_thesis, simulate_batch, thesis_to_public

REAL = Path(__file__).resolve().parents[1] / "tests" / "data" / "shotshaper_throws.csv"
DRIVER = "mass=0.175,diameter=0.211,Ia=1.306e-3,Id=6.57e-4"  # dd2 (shotshaper/discs/dd2.yaml)
RELEASE = "height=1.5:0.3,spin=130:30"


def real() -> None:
    """The two real throws, fitted jointly (see the module docstring)."""
    from frisbee_gym.identify.data import flag_outliers, noise_level, noise_sigma, read_flights
    from frisbee_gym.identify.effects import SHEAR
    from frisbee_gym.identify.initial import guess_initial
    from frisbee_gym.identify.priors import parse_disc, parse_priors

    disc, pri = parse_disc(DRIVER), parse_priors(None, RELEASE)
    data = flag_outliers(read_flights(REAL))
    sigma = noise_sigma(data, data.outliers)
    level = noise_level(data)  # the horizontal rms of pure noise (and the landing rows' z)
    print(f"shotshaper throw1 + throw6: {data.n_samples} samples (x, y; z at the landing), noise {1e3 * sigma:.1f} "
          f"mm per axis (robust), horizontal noise level {1e3 * level:.1f} mm (rms); cpu count {os.cpu_count()}, "
          f"load average {os.getloadavg()[0]:.1f}")
    fit_flights(data, "hummel-long", disc=disc, priors=pri, spin_guess=130, max_nfev=2, noise_m=sigma)  # warm up
    prob = Problem(data, "hummel-long", fit=COEFFICIENT_NAMES, disc=disc,
                   initial_thesis=guess_initial(data, disc=disc, spin=130.0, height=1.5))
    t0 = time.perf_counter()
    for _ in range(3):
        prob.positions(np.full(prob.n_u, 1e-9 * (_ + 1)))
    t_sim = (time.perf_counter() - t0) / 3
    print(f"anchor: one batched simulation of the 2 throws  {1e3 * t_sim:8.1f} ms")
    base = None
    for label, effects in (("declared model", ()), ("+ shear (warm)", (SHEAR,))):
        t0 = time.perf_counter()
        # the declared model from the data alone; shear from its solution, as identify's warm refit does
        warm = {} if base is None else {"initial_thesis": base.initial_thesis, "coef_start": base.coefficients}
        res = fit_flights(data, "hummel-long", effects=effects, disc=disc, priors=pri, spin_guess=130, noise_m=sigma,
                          **warm)
        wall = time.perf_counter() - t0
        base = base or res
        print(f"joint fit, {label:<15} {wall:7.1f} s = {wall / t_sim:7.0f} x anchor ({res.nfev} evaluations); "
              f"horizontal rms {1e3 * res.rms_m:.1f} mm = {res.rms_m / level:.2f} x the noise level; {res.message}; "
              f"target <= 300 s: "
              f"{'met' if wall <= 300 else 'NOT met'}")


def sensor(workers: int | None) -> None:
    """The three real sensor logs, fitted jointly (see the module docstring); ``workers`` processes for the
    starts of the logs' own fits (None: one per core)."""
    from frisbee_gym.identify.imucli import DEFAULT_FIT, log_starts
    from frisbee_gym.identify.imujoint import fit_sensor_flights
    from frisbee_gym.identify.imuloop import identify_sensor_logs
    from frisbee_gym.identify.params import parse_fit
    from frisbee_gym.identify.sensorlog import import_logs

    raw = sorted((REAL.parent / "flatball-ins").glob("2025-08-31-00*.csv"))
    slog = import_logs(raw)
    rows = sum(f.impact_row - f.release_row for f in slog.flights)
    print(f"flatball-ins {', '.join(f.name for f in slog.flights)}: {rows} rows in flight; cpu count "
          f"{os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
    coefficients = parse_fit(DEFAULT_FIT)
    kw = dict(model="hummel-long", disc=None, air=None)
    t0 = time.perf_counter()
    starts = log_starts(slog.flights, slog.sensor, coefficients=coefficients, workers=workers, **kw)
    t_own = time.perf_counter() - t0
    # the anchor: one joint prediction of every row (a fit capped at one evaluation, from the starts)
    fit_sensor_flights(slog.flights, spec=slog.sensor, starts=starts, coefficients=coefficients, max_nfev=1,
                       horizon_rows=(), **kw)  # warm up
    t_one = math.inf
    for _ in range(3):  # best of three: one call is a fraction of a second, which a load spike can double
        t0 = time.perf_counter()
        fit_sensor_flights(slog.flights, spec=slog.sensor, starts=starts, coefficients=coefficients, max_nfev=1,
                           horizon_rows=(), **kw)
        t_one = min(t_one, time.perf_counter() - t0)
    t0 = time.perf_counter()
    fit = fit_sensor_flights(slog.flights, spec=slog.sensor, starts=starts, coefficients=coefficients, **kw)
    t_joint = time.perf_counter() - t0
    t0 = time.perf_counter()
    identify_sensor_logs(slog.flights, spec=slog.sensor, starts=starts, coefficients=coefficients, effects=(), **kw)
    t_loop = time.perf_counter() - t0
    total = t_own + t_joint
    print(f"anchor: one evaluation of the three logs (a fit capped at 1, best of 3)   {t_one:8.2f} s")
    print(f"each log's own fit from its start (three, {workers or 'default'} workers)         {t_own:8.1f} s = "
          f"{t_own / t_one:6.0f} x anchor")
    print(f"the joint fit ({fit.nfev} evaluations, chi2/dof {float(fit.chi2.sum()) / fit.dof:.4g})      "
          f"{t_joint:8.1f} s = {t_joint / t_one:6.0f} x anchor")
    print(f"the loop's declared stage (two paths, leave-one-log-out)      {t_loop:8.1f} s = "
          f"{t_loop / t_one:6.0f} x anchor")
    print(f"own fits + joint fit {total:.0f} s; target <= 300 s: {'met' if total <= 300 else 'NOT met'}")


def seeds(seed_list: list[int]) -> None:
    """How often the loop chooses each effect over noise draws (see the module docstring)."""
    from collections import Counter

    from frisbee_gym.identify.select import identify

    print(f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
    for name, wind in (("wind (2, -1.5, 0) m/s", (2.0, -1.5, 0.0)), ("control", (0.0, 0.0, 0.0))):
        counts: Counter = Counter()
        for seed in seed_list:
            data, _ = make_flights(THESIS_LIKE[:2], noise_m=0.002, seed=seed, n_outliers=3, rate_hz=100, t_max=2.0,
                                   gap_fraction=0.2, wind=wind)
            t0 = time.perf_counter()
            idn = identify(data, "hummel-long")
            counts.update(idn.effects_added or ["(nothing)"])
            est = idn.after.effects.get("wind")
            w = "" if est is None else "  wind " + ", ".join(f"{est.params[k]:+.2f} +- {est.std[k]:.2f}"
                                                            for k in ("wx", "wy", "wz"))
            print(f"{name:>22}  seed {seed:3d}: {', '.join(idn.effects_added) or 'nothing':<20} "
                  f"rms {1e3 * idn.before.rms_m:5.2f} -> {1e3 * idn.after.rms_m:5.2f} mm  "
                  f"{time.perf_counter() - t0:6.1f} s{w}")
        print(f"{name:>22}: chosen over {len(seed_list)} seeds: {dict(counts)}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--flights", type=int, default=3)
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--real", action="store_true", help="the two measured shotshaper drives instead")
    ap.add_argument("--sensor", action="store_true", help="the three instrumented-Ultrastar logs instead")
    ap.add_argument("--workers", type=int, default=None,
                    help="--sensor: processes for the starts of the logs' own fits (default one per core)")
    ap.add_argument("--seeds", help="comma list of noise seeds: the loop's choices on the wind and control sets")
    args = ap.parse_args()
    if args.seeds:
        seeds([int(x) for x in args.seeds.split(",")])
        return
    if args.real:
        real()
        return
    if args.sensor:
        sensor(args.workers)
        return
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
