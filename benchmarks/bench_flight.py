"""Flight-core speed against frispy 2.0.2 (PyPI), measured in the same run at matched accuracy.

Both simulators fly the thesis's common throw (14 m/s, 50 rad/s, pitch 11 deg, aoa 5 deg, 1 m) and a
batch of releases scattered around it (row 0 is the common throw itself), with the same linear
short-flight coefficients and long-flight damping in frispy's model. frispy's ground is a terminal
solve_ivp event, so its landing point is interpolated too. Both of frisbee-gym's integrators are timed:
``dp5`` (explicit Dormand-Prince 5(4), the default of ``simulate``) and ``ark3`` (IMEX on the gyroscopic
split, the fast path for loose tolerances).

"Matched accuracy" is the loosest tolerance of a fine grid (TOLS) at which the landing point is within
1 cm of the simulator's own tight-tolerance reference, under two criteria, both printed:

* ``batch`` (the headline): every flight of the set lands within 1 cm, at this tolerance and at the two
  next tighter ones. Our simulators are checked on the whole batch (10,000 flights); frispy, at
  ~20 ms a flight, on its first ``--frispy-sample`` releases, a weaker test that can only favour it.
* ``common``: the common throw alone lands within 1 cm, at this tolerance and every tighter one (one
  flight: the luck of one error's sign and size decides it; see docs/benchmarks.md).

    python benchmarks/bench_flight.py            # ~3 minutes on 2 cores
    python benchmarks/bench_flight.py --quick    # fewer repeats, a smaller batch

Prints a markdown table of times and ratios (docs/benchmarks.md records runs).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time

import numpy as np

from frisbee_gym.physics import Release, release_state, release_states, simulate_batch

TOLS = [1e-1, 7e-2, 5e-2, 3e-2, 2e-2, 1.5e-2, 1e-2, 7e-3, 5e-3, 3e-3, 2e-3, 1.5e-3, 1e-3, 7e-4, 5e-4, 3e-4,
        2e-4, 1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8]
CM = 0.01  # 1 cm
ONE_REPEAT = 200  # calls per timing sample of one flight
COMMON = Release(14.0, 50.0, 11.0, 0.0, 5.0, 1.0)
MODELS = ("hummel-long", "potts-crowther")
METHODS = ("dp5", "ark3")


# ---------------------------------------------------------------------------------------------- frispy
def frispy_flight(y_public: np.ndarray, rtol: float):
    """Landing (x, y) and evaluation count of frispy for one public release state (flat disc frame)."""
    from frispy.disc import Disc
    from frispy.model import Model

    # short-flight linear coefficients with the long-flight damping (Table 3-2), frispy's names
    model = Model(PL0=0.3331, PLa=1.9124, PD0=0.1769, PDa=0.685, PTxwx=-1.25e-2, PTxwz=-0.00171,
                  PTy0=-0.0821, PTya=0.4338, PTywy=-1.44e-2, PTzwz=-3.41e-5, alpha_0=-0.3331 / 1.9124)
    x, y, z, vx, vy, vz, phi, theta, spin = y_public
    disc = Disc(x=x, y=y, z=z, vx=vx, vy=vy, vz=vz, phi=phi, theta=theta, dgamma=spin, model=model,
                area=0.057, air_density=1.23, g=9.7935)

    def ground(t, s):
        return s[2]

    ground.terminal = True
    ground.direction = -1
    _, res = disc.compute_trajectory(flight_time=10.0, n_times=2, events=ground, rtol=rtol, atol=rtol * 1e-2,
                                     t_eval=None)
    s = res.y_events[0][0]
    return np.array([s[0], s[1]]), res.nfev


def frispy_states(speed, spin, pitch, roll, aoa, height) -> np.ndarray:
    """frispy's initial states for our releases: theta = -pitch and dgamma = spin, as its documentation's
    backhand; phi = roll in frispy's own Euler convention. Each simulator is judged against its own
    tight-tolerance reference, so the exact mapping of roll does not affect the matching."""
    fpa = np.radians(pitch - aoa)
    return np.stack([0 * speed, 0 * speed, height + 0 * speed, speed * np.cos(fpa), 0 * speed, speed * np.sin(fpa),
                     np.radians(roll), -np.radians(pitch), spin], axis=1)


# ------------------------------------------------------------------------------------------------ ours
def ours(Y: np.ndarray, model: str, method: str, rtol: float, parallel: bool | None = None):
    b = simulate_batch(Y, model=model, rtol=rtol, atol=rtol / 10, method=method, parallel=parallel)
    return b.final_state[:, :2], b.n_rhs


def loosest_common(err_of) -> float:
    """Loosest tolerance whose landing error, and every tighter one's, is below 1 cm."""
    errs = [err_of(t) for t in TOLS]
    for i in range(len(TOLS)):
        if all(e < CM for e in errs[i:]):
            return TOLS[i]
    return TOLS[-1]


def loosest_batch(max_err_of) -> float:
    """Loosest tolerance at which the worst landing error of the set is below 1 cm, at it and at the two
    next tighter tolerances (scanned from the loose end; the worst error falls ~monotonically)."""
    errs: dict[float, float] = {}
    for i, t in enumerate(TOLS):
        window = TOLS[i: i + 3]
        for u in window:
            if u not in errs:
                errs[u] = max_err_of(u)
        if all(errs[u] < CM for u in window):
            return t
    return TOLS[-1]


def interleaved(fns: dict, rounds: int) -> dict:
    """Best time of each zero-argument function over ``rounds`` round-robin passes: every function runs
    once per pass, so a burst of load on this shared host hits all of them alike, and the minimum
    discards it."""
    for fn in fns.values():
        fn()  # warm-up
    best = {k: math.inf for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            t = time.perf_counter()
            fn()
            best[k] = min(best[k], time.perf_counter() - t)
    return best


def repeat(fn, k: int):
    def run():
        for _ in range(k):
            fn()
    return run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 timing rounds instead of 9, a 2,000-flight batch")
    ap.add_argument("--n-batch", type=int, default=None, help="flights in the batch (default 10,000)")
    ap.add_argument("--frispy-sample", type=int, default=30, help="batch releases frispy's 'batch' criterion uses")
    a = ap.parse_args()
    rounds = 3 if a.quick else 9
    n = a.n_batch or (2_000 if a.quick else 10_000)
    t0 = time.perf_counter()
    simulate_batch(release_state(COMMON)[None])  # compile or load the cached kernels
    simulate_batch(np.repeat(release_state(COMMON)[None], 16, 0))
    first_call = time.perf_counter() - t0

    rng = np.random.default_rng(0)
    rel = [14.0 + rng.normal(0, 0.5, n), 50.0 + rng.normal(0, 2, n), 11.0 + rng.normal(0, 1, n),
           rng.normal(0, 2, n), 5.0 + rng.normal(0, 1, n), np.ones(n)]
    for col, v in zip(rel, (COMMON.speed, COMMON.spin, COMMON.pitch, COMMON.roll, COMMON.aoa, COMMON.height),
                      strict=True):
        col[0] = v  # row 0: the common throw
    Y = release_states(*rel)
    Y1 = Y[:1]
    Y1K = np.repeat(Y1, 1000, axis=0)

    rows: dict[tuple[str, str], dict] = {}
    # -- frispy: reference, both criteria, timing
    F = frispy_states(*rel)
    ns = min(a.frispy_sample, n)
    ref_f = np.array([frispy_flight(F[i], 1e-12)[0] for i in range(ns)])
    cache_f: dict[float, np.ndarray] = {}

    def frispy_errs(t: float, k: int) -> np.ndarray:
        if t not in cache_f or len(cache_f[t]) < k:
            cache_f[t] = np.array([np.linalg.norm(frispy_flight(F[i], t)[0] - ref_f[i]) for i in range(k)])
        return cache_f[t][:k]

    for crit, tol in (("batch", loosest_batch(lambda t: frispy_errs(t, ns).max())),
                      ("common", loosest_common(lambda t: frispy_errs(t, 1)[0]))):
        e = frispy_errs(tol, ns)
        rows[("frispy 2.0.2 (solve_ivp RK45)", crit)] = dict(
            tol=tol, err1=e[0], emax=e.max(), ep99=np.quantile(e, 0.99), nfev=frispy_flight(F[0], tol)[1], est=True)
    timers: dict = {}

    # -- ours: references (dp5, rtol 1e-10 for the batch, 1e-12 for the common throw)
    for model in MODELS:
        ref_b = ours(Y, model, "dp5", 1e-10)[0]
        ref_1 = ours(Y1, model, "dp5", 1e-12)[0][0]
        cache: dict[tuple[str, float], tuple[np.ndarray, np.ndarray]] = {}

        def batch_run(method: str, t: float, m=model, r=ref_b, c=cache) -> tuple[np.ndarray, np.ndarray]:
            """Landing errors and evaluation counts of the batch at rtol t (each run once)."""
            if (method, t) not in c:
                land, nrhs = ours(Y, m, method, t)
                c[(method, t)] = (np.linalg.norm(land - r, axis=1), nrhs)
            return c[(method, t)]

        for method in METHODS:
            tol_b = loosest_batch(lambda t, k=method: batch_run(k, t)[0].max())
            tol_1 = loosest_common(lambda t, k=method, m=model, r=ref_1: np.linalg.norm(ours(Y1, m, k, t)[0][0] - r))
            for crit, tol in (("batch", tol_b), ("common", tol_1)):
                e, nrhs = batch_run(method, tol)
                land1, nrhs1 = ours(Y1, model, method, tol)
                name = f"frisbee-gym {model} {method}"
                rows[(name, crit)] = dict(
                    tol=tol, err1=np.linalg.norm(land1[0] - ref_1), emax=e.max(), ep99=np.quantile(e, 0.99),
                    nfev=int(nrhs1[0]), est=False, nfev_b=float(nrhs.mean()))
                timers[(name, crit, "t1")] = repeat(lambda m=model, t=tol, k=method: ours(Y1, m, k, t, parallel=False),
                                                    ONE_REPEAT)
                # the compiled kernel alone: the common throw 1,000 times in one serial call
                timers[(name, crit, "tk")] = lambda m=model, t=tol, k=method: ours(Y1K, m, k, t, parallel=False)
                timers[(name, crit, "tb")] = lambda m=model, t=tol, k=method: ours(Y, m, k, t)
    # equal settings: hummel-long at potts-crowther's batch tolerance
    for method in METHODS:
        tol = rows[(f"frisbee-gym potts-crowther {method}", "batch")]["tol"]
        timers[("same", method, "tb")] = lambda k=method, t=tol: ours(Y, "hummel-long", k, t)
    for (name, crit), r in rows.items():
        if r["est"]:
            timers[(name, crit, "t1")] = lambda t=r["tol"]: frispy_flight(F[0], t)
    best = interleaved(timers, rounds)
    for (name, crit), r in rows.items():
        if r["est"]:
            r["t1"] = best[(name, crit, "t1")]
            r["tb"] = r["t1"] * n
        else:
            r["t1"] = best[(name, crit, "t1")] / ONE_REPEAT
            r["tk"] = best[(name, crit, "tk")] / len(Y1K)
            r["tb"] = best[(name, crit, "tb")]
    t_frispy = {crit: rows[("frispy 2.0.2 (solve_ivp RK45)", crit)]["t1"] for crit in ("batch", "common")}

    print(f"machine: {platform.machine()} {platform.processor() or ''}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numba threads {os.environ.get('NUMBA_NUM_THREADS', 'default')}, "
          f"load average {os.getloadavg()[0]:.1f}")
    print(f"first call in this process (load or compile kernels): {first_call:.1f} s")
    print(f"batch: {n:,} releases around the common throw; frispy's batch criterion on the first {ns}\n")
    print("| simulator | 1 cm criterion | rtol | common-throw error | batch: worst / 99th pct error | "
          "RHS evals (common / batch mean) | one flight | batch | flights/s | vs frispy (one / batch) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (name, crit), r in rows.items():
        tf = t_frispy[crit]
        batch = f"{r['tb']:.1f} s (serial est.)" if r["est"] else f"{r['tb']:.3f} s"
        ev = f"{r['nfev']}" + ("" if r["est"] else f" / {r['nfev_b']:.0f}")
        one = f"{r['t1'] * 1e3:.2f} ms" if r["est"] else f"{r['t1'] * 1e6:.0f} us"
        print(f"| {name} | {crit} | {r['tol']:g} | {r['err1'] * 1e3:.2f} mm | {r['emax'] * 1e3:.2f} / "
              f"{r['ep99'] * 1e3:.2f} mm | {ev} | {one} | {batch} | {n / r['tb']:,.0f} | "
              f"{tf / r['t1']:.0f}x / {tf * n / r['tb']:.0f}x |")
    print()
    for method in METHODS:
        hl, pc = (rows[(f"frisbee-gym {m} {method}", "batch")] for m in MODELS)
        print(f"{method}, batch criterion: potts-crowther / hummel-long = {pc['tb'] / hl['tb']:.2f}x batch, "
              f"{pc['t1'] / hl['t1']:.2f}x one flight, {pc['tk'] / hl['tk']:.2f}x one flight's kernel time "
              f"({pc['tk'] * 1e6:.0f} / {hl['tk'] * 1e6:.0f} us; rtol {pc['tol']:g} / {hl['tol']:g})")
        hl, pc = (rows[(f"frisbee-gym {m} {method}", "common")] for m in MODELS)
        # at these tolerances the batch is not at matched accuracy (see its worst error), so only the
        # common throw's own times compare
        print(f"{method}, common criterion: potts-crowther / hummel-long = {pc['t1'] / hl['t1']:.2f}x one flight, "
              f"{pc['tk'] / hl['tk']:.2f}x one flight's kernel time ({pc['tk'] * 1e6:.0f} / {hl['tk'] * 1e6:.0f} us; "
              f"rtol {pc['tol']:g} / {hl['tol']:g}; batch worst errors {pc['emax'] * 1e3:.0f} / "
              f"{hl['emax'] * 1e3:.0f} mm, so its batch times do not compare)")
        pc = rows[(f"frisbee-gym potts-crowther {method}", "batch")]
        t_same = best[("same", method, "tb")]
        print(f"{method}, equal settings (rtol {pc['tol']:g} for both): {pc['tb'] / t_same:.2f}x batch")
    print(f"timing: best of {rounds} interleaved rounds (one flight: {ONE_REPEAT} calls a sample)")
    print(f"total benchmark time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
