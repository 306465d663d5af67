#!/usr/bin/env python
"""The single-flight path end to end: what one ``simulate`` call, one ``Flyer`` flight and one env step
cost against the compiled kernel they call, and FrisbeeThrow-v0 against Gymnasium's Pendulum-v1.

Each ratio is against an anchor timed in the same run, rounds interleaved (this host's speed drifts):

* ``simulate`` (a Release in, a FlightResult with the 0.01 s trajectory out) against the kernel call
  it makes (``fly_batch_serial`` with the same dense-output grid, arrays allocated once);
* ``Flyer.fly_release`` (what the envs call per step: the landing only) against the kernel flying the
  same release with no dense output;
* ``gym.make("FrisbeeThrow-v0")`` step + reset on uniform random actions against ``Pendulum-v1``.

    python benchmarks/bench_single.py [--rounds 7] [--n 300]
"""

from __future__ import annotations

import argparse
import platform
import time
from typing import Any

import gymnasium as gym
import numpy as np

import frisbee_gym  # noqa: F401
from frisbee_gym.envs.frisbee_throw import COMMON_THROW, ThrowTask
from frisbee_gym.physics import FLIGHT_INTEGRATOR as TOL
from frisbee_gym.physics import Flyer, Release, kernels, param_matrix, release_state, simulate
from frisbee_gym.physics.coefficients import get_model, tables_for
from frisbee_gym.physics.flight import MAX_STEPS

COMMON = Release(speed=14.0, spin=50.0, pitch=11.0, roll=0.0, aoa=5.0, height=1.0)


def _best(fn: Any, n: int) -> float:
    """Seconds per call of ``fn`` over ``n`` calls."""
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def _kernel_call(y0: np.ndarray, grid: np.ndarray) -> Any:
    model = get_model("potts-crowther")
    P = param_matrix(model)
    km = kernels.KernelModel(model.kind_code, *tables_for(model).as_tuple())
    cfg = kernels.Integration(kernels.FORM_QUAT, kernels.METHOD_ARK3, 30.0, True, TOL["rtol"], TOL["atol"], 0.5,
                              MAX_STEPS)
    te = grid[None, :].copy()
    out_states = np.empty((1, te.shape[1], 13))
    out_final = np.empty((1, 13))
    out_summary = np.empty((1, 6))
    Y0 = y0[None, :].copy()

    def call() -> None:
        kernels.fly_batch_serial(Y0, P, km, cfg, te, out_states, out_final, out_summary)

    return call


def main(argv: list[str] | None = None) -> dict[str, Any]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--n", type=int, default=300, help="calls per configuration per round")
    args = p.parse_args(argv)
    y0 = release_state(COMMON)
    grid = np.arange(0.0, 30.0 + 0.005, 0.01)
    flyer = Flyer(**TOL)
    kern_dense = _kernel_call(y0, grid)
    kern_bare = _kernel_call(y0, np.empty(0))
    env = gym.make("FrisbeeThrow-v0")
    env.reset(seed=0)
    pend = gym.make("Pendulum-v1")
    pend.reset(seed=0)
    actions = iter(np.random.default_rng(0).uniform(-1, 1, (10**7, 5)).astype(np.float32))
    zero = np.zeros(1, np.float32)

    def env_step() -> None:
        env.step(next(actions))
        env.reset()

    common_action = env.unwrapped.task.release_to_action(np.array(COMMON_THROW)).astype(np.float32)

    def env_common() -> None:
        env.step(common_action)
        env.reset()

    rows = {
        "kernel, dense grid": kern_dense,
        "simulate (end to end)": lambda: simulate(COMMON, **TOL),
        "kernel, landing only": kern_bare,
        "Flyer.fly_release": lambda: flyer.fly_release(14.0, 50.0, 11.0, 0.0, 5.0),
        "FrisbeeThrow-v0 step+reset, common throw": env_common,
        "FrisbeeThrow-v0 step+reset (random)": env_step,
        "Pendulum-v1 step": lambda: pend.step(zero),
    }
    for fn in rows.values():
        fn()  # compile, warm caches
    best = dict.fromkeys(rows, np.inf)
    for _ in range(args.rounds):
        for k, fn in rows.items():
            best[k] = min(best[k], _best(fn, args.n if "Pendulum" not in k else 20 * args.n))
    print(f"# bench_single on {platform.machine()} {platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M')} "
          f"UTC, best of {args.rounds} interleaved rounds")
    for k, v in best.items():
        print(f"{k:40s} {v * 1e6:9.1f} us")
    ratios = {
        "simulate / its kernel": best["simulate (end to end)"] / best["kernel, dense grid"],
        "Flyer / its kernel": best["Flyer.fly_release"] / best["kernel, landing only"],
        "env step (common throw) / its kernel": best["FrisbeeThrow-v0 step+reset, common throw"]
        / best["kernel, landing only"],
        "FrisbeeThrow-v0 steps/s": 1.0 / best["FrisbeeThrow-v0 step+reset (random)"],
        "FrisbeeThrow-v0 / Pendulum-v1 speed": best["Pendulum-v1 step"] / best["FrisbeeThrow-v0 step+reset (random)"],
    }
    for k, v in ratios.items():
        print(f"{k:40s} {v:9.2f}")
    task = ThrowTask()
    print(f"(random actions fly {task.method} at rtol {task.rtol}; the common throw is the kernel rows' flight)")
    return {"us": {k: v * 1e6 for k, v in best.items()}, "ratios": ratios}


if __name__ == "__main__":
    main()
