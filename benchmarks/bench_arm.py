"""ArmThrow-v0 speed against Gymnasium's Reacher-v5, both measured in this run, on this machine.

    python benchmarks/bench_arm.py [--steps 20000]

Prints env steps/s of
* Reacher-v5 (MuJoCo, the anchor), random actions, resets included;
* ArmThrow-v0 control steps (random torques, no release, resets included);
* ArmThrow-v0 whole episodes (random torques, release at t = 0: the flight to landing included);
* ArmThrow-v0 under uniform random actions, the release channel included (what early training sees:
  half the steps release, so most steps are a reset, a release and a flight) -- issue 10's measure;
* the same with potential-based shaping on (``shaping=True, observe_potential=True``: one flight per
  control step and at each reset) -- issue 11's measure;
and the ratios to the anchor, plus the cost of one evaluation of the arm's equations (mass matrix,
forcing and the 6x6 solve) and of one 5 ms env step's integration.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from tqdm import tqdm


def _rate(env, n: int, policy, label: str) -> float:
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in tqdm(range(n), desc=label, leave=False):
        _, _, term, trunc, _ = env.step(policy())
        if term or trunc:
            env.reset()
    return n / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    args = ap.parse_args()
    rng = np.random.default_rng(0)

    import frisbee_gym  # noqa: F401
    from frisbee_gym.arm import _generated_arm as gen
    from frisbee_gym.arm import model as m

    # warm up (numba loads its cache or compiles)
    arm = gym.make("ArmThrow-v0").unwrapped
    arm.reset(seed=0)
    arm.step(np.r_[np.zeros(6), -1.0])

    reacher = gym.make("Reacher-v5").unwrapped
    reacher.reset(seed=0)
    ra = reacher.action_space
    r_rate = _rate(reacher, args.steps, lambda: rng.uniform(ra.low, ra.high).astype(np.float32), "Reacher-v5")

    def no_release():
        a = rng.uniform(-0.3, 0.3, 7).astype(np.float32)
        a[6] = -1.0
        return a

    c_rate = _rate(arm, args.steps, no_release, "ArmThrow control steps")

    def release_at_zero():
        a = rng.uniform(-0.3, 0.3, 7).astype(np.float32)
        a[6] = 1.0 if arm._t >= -1e-9 else -1.0
        return a

    e_rate = _rate(arm, args.steps, release_at_zero, "ArmThrow whole episodes")
    # drawn like Reacher's actions above (not with Box.sample, whose ~10 us would be charged to the env)
    u_rate = _rate(arm, args.steps, lambda: rng.uniform(-1.0, 1.0, 7).astype(np.float32), "ArmThrow uniform random")
    shaped = gym.make("ArmThrow-v0", shaping=True, observe_potential=True).unwrapped
    s_rate = _rate(shaped, args.steps, lambda: rng.uniform(-1.0, 1.0, 7).astype(np.float32), "ArmThrow shaped")

    q = np.radians([50.0, 33.0, 20.0, 60.0, 80.0, 5.0])
    u = np.full(6, 2.0)
    tor = m.torso_vector(-0.1)
    tau = np.full(6, 5.0)
    M = np.empty((6, 6))
    F = np.empty(6)
    n = 20000
    t0 = time.perf_counter()
    for _ in range(n):
        gen.eval_mf(q, u, tor, tau, m.DISC_PARAMS, M, F)
    t_eval_py = (time.perf_counter() - t0) / n
    y = np.concatenate([q, u, [0.0]])
    p = arm.torso
    t0 = time.perf_counter()
    for _ in range(n // 10):
        m.rk4(y, -0.1, 0.005, arm.n_substeps, tau, m.DISC_PARAMS, p.x, p.c, p.n)
    t_step = (time.perf_counter() - t0) / (n // 10)
    evals = 4 * arm.n_substeps
    print(f"Reacher-v5 (anchor)            {r_rate:10.0f} steps/s   1.00x")
    print(f"ArmThrow-v0 control steps      {c_rate:10.0f} steps/s   {c_rate / r_rate:.2f}x")
    print(f"ArmThrow-v0 whole episodes     {e_rate:10.0f} steps/s   {e_rate / r_rate:.2f}x")
    print(f"ArmThrow-v0 uniform random     {u_rate:10.0f} steps/s   {u_rate / r_rate:.2f}x")
    print(f"  same, shaping + potential    {s_rate:10.0f} steps/s   {s_rate / r_rate:.2f}x")
    print(f"eval_mf called from Python      {t_eval_py * 1e6:8.2f} us (includes numba dispatch)")
    print(f"one 5 ms step: RK4 x {arm.n_substeps} substeps = {evals} evaluations incl. torso and 6x6 "
          f"Cholesky solve: {t_step * 1e6:.1f} us, {t_step / evals * 1e6:.2f} us per evaluation")


if __name__ == "__main__":
    main()
