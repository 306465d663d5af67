"""Flight-core speed against frispy 2.0.2 (PyPI), measured in the same run at matched accuracy.

Both simulators fly the thesis's common throw (14 m/s, 50 rad/s, pitch 11 deg, aoa 5 deg, 1 m) with
the same linear short-flight coefficients and long-flight damping. "Matched accuracy": each one runs
at the loosest tolerance whose landing point is within 1 cm of its own tight-tolerance (rtol 1e-12)
reference. frispy's ground is a terminal solve_ivp event, so its landing point is interpolated too.
Both of frisbee-gym's integrators are timed: ``dp5`` (explicit Dormand-Prince 5(4), the default of
``simulate``) and ``ark3`` (IMEX on the gyroscopic split, the fast path for loose tolerances).

    python benchmarks/bench_flight.py            # ~1-2 minutes on 2 cores
    python benchmarks/bench_flight.py --quick    # fewer repeats

Prints a markdown table of times and ratios (docs/benchmarks.md records one run).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time

import numpy as np

from frisbee_gym.physics import Release, release_state, release_states, simulate_batch

TOLS = [3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 1e-8]
COMMON = Release(14.0, 50.0, 11.0, 0.0, 5.0, 1.0)


def frispy_flight(rtol: float, atol: float):
    from frispy.disc import Disc
    from frispy.model import Model

    v, fpa = 14.0, math.radians(6.0)
    # short-flight linear coefficients with the long-flight damping (Table 3-2), frispy's names
    model = Model(PL0=0.3331, PLa=1.9124, PD0=0.1769, PDa=0.685, PTxwx=-1.25e-2, PTxwz=-0.00171,
                  PTy0=-0.0821, PTya=0.4338, PTywy=-1.44e-2, PTzwz=-3.41e-5, alpha_0=-0.3331 / 1.9124)
    disc = Disc(z=1.0, vx=v * math.cos(fpa), vz=v * math.sin(fpa), phi=0.0, theta=math.radians(-11.0),
                dgamma=50.0, model=model, area=0.057, air_density=1.23, g=9.7935)

    def ground(t, y):
        return y[2]

    ground.terminal = True
    ground.direction = -1
    _, res = disc.compute_trajectory(flight_time=10.0, n_times=2, events=ground, rtol=rtol, atol=atol,
                                     t_eval=None)
    y = res.y_events[0][0]
    return np.array([y[0], y[1]]), res.nfev


COMMON_STATE = release_state(COMMON)[None]


def ours_flight(rtol: float, model: str, method: str):
    b = simulate_batch(COMMON_STATE, model=model, rtol=rtol, atol=rtol / 10, parallel=False, method=method)
    return b.final_state[0, :2], int(b.n_rhs[0])


def loosest(fn, ref: np.ndarray) -> float:
    ok = [t for t in TOLS if np.linalg.norm(fn(t)[0] - ref) < 0.01]
    # the loosest tolerance such that it and every tighter one are within 1 cm
    for i, t in enumerate(TOLS):
        if all(np.linalg.norm(fn(u)[0] - ref) < 0.01 for u in TOLS[i:]):
            return t
    return ok[-1] if ok else TOLS[-1]


def timeit(fn, repeat: int) -> float:
    fn()
    best = []
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(repeat):
            fn()
        best.append((time.perf_counter() - t) / repeat)
    return min(best)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--n-batch", type=int, default=10_000)
    a = ap.parse_args()
    rep = 1 if a.quick else 3
    t0 = time.perf_counter()
    simulate_batch(release_state(COMMON)[None])  # compile or load the cached kernels
    simulate_batch(np.repeat(release_state(COMMON)[None], 16, 0))
    first_call = time.perf_counter() - t0

    ref_f = frispy_flight(1e-12, 1e-12)[0]
    tol_f = loosest(lambda t: frispy_flight(t, t * 1e-2), ref_f)
    t_f = timeit(lambda: frispy_flight(tol_f, tol_f * 1e-2), 2 * rep)
    nfev_f = frispy_flight(tol_f, tol_f * 1e-2)[1]
    err_f = np.linalg.norm(frispy_flight(tol_f, tol_f * 1e-2)[0] - ref_f)

    rng = np.random.default_rng(0)
    n = a.n_batch
    Y = release_states(14.0 + rng.normal(0, 0.5, n), 50.0 + rng.normal(0, 2, n), 11.0 + rng.normal(0, 1, n),
                       rng.normal(0, 2, n), 5.0 + rng.normal(0, 1, n), 1.0)
    out = {}
    for model, method in (("hummel-long", "dp5"), ("potts-crowther", "dp5"), ("hummel-long", "ark3"),
                          ("potts-crowther", "ark3")):
        ref = ours_flight(1e-12, model, "dp5")[0]
        tol = loosest(lambda t, m=model, k=method: ours_flight(t, m, k), ref)
        err = np.linalg.norm(ours_flight(tol, model, method)[0] - ref)
        t1 = timeit(lambda m=model, t=tol, k=method: ours_flight(t, m, k), 200 * rep)
        tb = timeit(lambda m=model, t=tol, k=method: simulate_batch(Y, model=m, rtol=t, atol=t / 10,
                                                                           method=k), rep)
        out[f"{model} {method}"] = dict(tol=tol, err=err, t1=t1, tb=tb, nfev=ours_flight(tol, model, method)[1])

    print(f"machine: {platform.machine()} {platform.processor() or ''}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numba threads {os.environ.get('NUMBA_NUM_THREADS', 'default')}")
    print(f"first call in this process (load or compile kernels): {first_call:.1f} s\n")
    print("| simulator | tolerance (rtol) | landing error vs own 1e-12 ref | RHS evals | one flight | "
          f"{a.n_batch:,} flights in one batch | flights/s | speed-up vs frispy (1 / batch) |")
    print("|---|---|---|---|---|---|---|---|")
    print(f"| frispy 2.0.2 (solve_ivp RK45) | {tol_f:g} | {err_f * 1000:.2f} mm | {nfev_f} | {t_f * 1e3:.2f} ms | "
          f"{t_f * a.n_batch:.1f} s (serial est.) | {1 / t_f:,.0f} | 1x / 1x |")
    for name, r in out.items():
        print(f"| frisbee-gym {name} | {r['tol']:g} | {r['err'] * 1000:.2f} mm | {r['nfev']} | "
              f"{r['t1'] * 1e6:.0f} us | {r['tb']:.3f} s | {a.n_batch / r['tb']:,.0f} | "
              f"{t_f / r['t1']:.0f}x / {t_f * a.n_batch / r['tb']:.0f}x |")
    print()
    for method in ("dp5", "ark3"):
        hl, pc = out[f"hummel-long {method}"], out[f"potts-crowther {method}"]
        print(f"{method}: potts-crowther / hummel-long batch time, each at its own 1 cm tolerance: "
              f"{pc['tb'] / hl['tb']:.2f}x (one flight: {pc['t1'] / hl['t1']:.2f}x)")
        # the same integrator settings for both (potts-crowther's tolerance): the tables' own cost
        t_same = timeit(lambda k=method, t=pc["tol"]: simulate_batch(Y, model="hummel-long", rtol=t, atol=t / 10,
                                                                     method=k), rep)
        print(f"{method}: the same at equal settings (rtol {pc['tol']:g} for both): {pc['tb'] / t_same:.2f}x")
    print(f"total benchmark time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
