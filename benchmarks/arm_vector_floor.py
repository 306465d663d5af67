"""Where the native ArmThrow-v0 vector env's step time goes, against the single env (issue 21's 10x target).

Usage: ``python benchmarks/arm_vector_floor.py [--rounds 3]``. Under uniform random actions (the release
channel included), each round runs the single env (20,000 steps), then the vector env at N = 256 serial
and with ``parallel=True``, in env steps/s. A last, profiled, serial run of the vector env then shows how
much of a step goes to the releases' flights (``fly_batch_serial``), to the control steps' kernel
(``_control_steps``) and to the resets. Recorded in docs/benchmarks.md ("ArmThrow-v0").
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time

import gymnasium as gym
import numpy as np

import frisbee_gym  # noqa: F401  (registers the envs)
from frisbee_gym.envs.arm_vector import ArmThrowVectorEnv

N_ENVS = 256
CALLS = 200
WARM = 10


def single(steps: int = 20000) -> float:
    """The single env's env steps/s under uniform random actions (reset on each episode's end)."""
    env = gym.make("ArmThrow-v0").unwrapped
    env.reset(seed=0)
    acts = np.random.default_rng(1).uniform(-1, 1, (steps, 7)).astype(np.float32)
    t0 = time.perf_counter()
    for a in acts:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def vector(*, parallel: bool, profile: bool = False) -> float:
    """The vector env's env steps/s (N_ENVS per call); ``profile``: print where the time went."""
    env = ArmThrowVectorEnv(N_ENVS, parallel=parallel)
    env.reset(seed=0)
    acts = np.random.default_rng(2).uniform(-1, 1, (CALLS, N_ENVS, 7)).astype(np.float32)
    for a in acts[:WARM]:
        env.step(a)
    prof = cProfile.Profile() if profile else None
    if prof:
        prof.enable()
    t0 = time.perf_counter()
    for a in acts[WARM:]:
        env.step(a)
    wall = time.perf_counter() - t0
    if prof:
        prof.disable()
        out = io.StringIO()
        pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(8)
        print(out.getvalue())
    return (CALLS - WARM) * N_ENVS / wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    single(2000)  # warm: compile and load
    vector(parallel=False)
    for r in range(args.rounds):
        s = single()
        v = vector(parallel=False)
        vp = vector(parallel=True)
        print(f"round {r}: single {s:,.0f}/s, vector {v:,.0f}/s ({v / s:.2f}x), "
              f"vector parallel {vp:,.0f}/s ({vp / s:.2f}x)")
    vector(parallel=False, profile=True)


if __name__ == "__main__":
    main()
