"""ArmThrow-v0 speed against Gymnasium's Reacher-v5, both measured in this run, on this machine.

    python benchmarks/bench_arm.py [--steps 20000] [--num-envs 256] [--actuator muscle|box] [--parallel]

Prints env steps/s of
* Reacher-v5 (MuJoCo, the anchor), random actions, resets included;
* ArmThrow-v0 control steps (random torques, no release, resets included);
* ArmThrow-v0 whole episodes (random torques, release at t = 0: the flight to landing included);
* ArmThrow-v0 under uniform random actions, the release channel included (what early training sees:
  half the steps release, so most steps are a reset, a release and a flight);
* the same with potential-based shaping on (``shaping=True``: one flight per control step) and
  with the potential observed too (one more flight per reset);
* the native vector env (``gym.make_vec``, ``--num-envs`` sub-envs, one compiled call per step) under the
  same uniform random actions, and under the whole-episode policy, counted in env steps (sub-env
  steps), and its ratio to the single env under each;
all interleaved in rounds (each round steps every env, so a drifting load hits all alike), and the
ratios to the anchor, plus the cost of one evaluation of the arm's equations (mass matrix,
forcing and the 6x6 solve) and of one 5 ms env step's integration.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from tqdm import tqdm


class _VecRunner:
    """The native vector env (NEXT_STEP autoreset); env steps = N per call. ``whole=False``: uniform random
    actions; ``whole=True``: the whole-episode policy (excitations uniform in [-0.3, 0.3], release at the
    first step at or after t = 0, read from the sub-envs' own clocks, ``info["t"]``)."""

    def __init__(self, num_envs: int, rng, whole: bool = False, parallel: bool = False) -> None:
        from frisbee_gym.envs.arm_vector import ArmThrowVectorEnv

        self.env = ArmThrowVectorEnv(num_envs, parallel=parallel)
        self.n, self.rng, self.whole, self.seconds, self.steps = num_envs, rng, whole, 0.0, 0
        self.t = self.env.reset(seed=0)[1]["t"]

    def run(self, n: int) -> float:
        calls = max(1, n // self.n)
        lim = 0.3 if self.whole else 1.0
        acts = self.rng.uniform(-lim, lim, (calls, self.n, 7)).astype(np.float32)  # drawn before the clock
        t0 = time.perf_counter()
        for k in range(calls):
            a = acts[k]
            if self.whole:
                a[:, 6] = np.where(self.t >= -1e-9, 1.0, -1.0)
            self.t = self.env.step(a)[4]["t"]
        dt = time.perf_counter() - t0
        self.seconds += dt
        self.steps += calls * self.n
        return calls * self.n / dt


class _Runner:
    """One env and its policy, stepped in chunks; resets (on termination) are included in the time."""

    def __init__(self, env, policy) -> None:
        self.env, self.policy, self.seconds, self.steps = env, policy, 0.0, 0
        env.reset(seed=0)

    def run(self, n: int) -> float:
        env, policy = self.env, self.policy
        t0 = time.perf_counter()
        for _ in range(n):
            _, _, term, trunc, _ = env.step(policy())
            if term or trunc:
                env.reset()
        dt = time.perf_counter() - t0
        self.seconds += dt
        self.steps += n
        return n / dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000, help="steps per measure (in --rounds chunks)")
    ap.add_argument("--rounds", type=int, default=10, help="interleaved rounds (the load drifts)")
    ap.add_argument("--num-envs", type=int, default=256, help="sub-envs of the native vector env (default 256)")
    ap.add_argument("--actuator", default="muscle", choices=("muscle", "box"), help="ArmThrow-v0's actuator")
    ap.add_argument("--parallel", action="store_true", help="the vector env's kernels over all cores (prange)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)

    import frisbee_gym  # noqa: F401
    from frisbee_gym.arm import _generated_arm as gen
    from frisbee_gym.arm import model as m
    from frisbee_gym.arm.fast_dynamics import eval_mf_fast

    kw = {"actuator": args.actuator}
    arm = gym.make("ArmThrow-v0", **kw).unwrapped
    reacher = gym.make("Reacher-v5").unwrapped
    ra = reacher.action_space

    def no_release():
        a = rng.uniform(-0.3, 0.3, 7).astype(np.float32)
        a[6] = -1.0
        return a

    whole_env = gym.make("ArmThrow-v0", **kw).unwrapped

    def release_at_zero():  # the env's own clock (a public attribute would do as well as info["t"])
        a = rng.uniform(-0.3, 0.3, 7).astype(np.float32)
        a[6] = 1.0 if whole_env._t >= -1e-9 else -1.0
        return a

    def uniform():  # drawn like Reacher's actions (not with Box.sample, whose ~10 us would be charged to the env)
        return rng.uniform(-1.0, 1.0, 7).astype(np.float32)

    runners = {
        "Reacher-v5 (anchor)": _Runner(reacher, lambda: rng.uniform(ra.low, ra.high).astype(np.float32)),
        "ArmThrow-v0 control steps": _Runner(arm, no_release),
        "ArmThrow-v0 whole episodes": _Runner(whole_env, release_at_zero),
        "ArmThrow-v0 uniform random": _Runner(gym.make("ArmThrow-v0", **kw).unwrapped, uniform),
        "  same, shaping": _Runner(gym.make("ArmThrow-v0", shaping=True, **kw).unwrapped, uniform),
        "  same, shaping + potential": _Runner(gym.make("ArmThrow-v0", shaping=True, observe_potential=True,
                                                        **kw).unwrapped, uniform),
        f"  vector env, N = {args.num_envs}": _VecRunner(args.num_envs, rng, parallel=args.parallel),
        f"vector env, N = {args.num_envs}, whole episodes": _VecRunner(args.num_envs, rng, whole=True,
                                                                          parallel=args.parallel),
    }
    for r in runners.values():  # warm up (numba loads its cache or compiles); not timed
        r.run(200 if not isinstance(r, _VecRunner) else 2 * r.n)
        r.seconds = 0.0
        r.steps = 0
    chunk = max(1, args.steps // args.rounds)
    per_round = {k: [] for k in runners}
    for _ in tqdm(range(args.rounds), desc="rounds", leave=False):  # interleaved: each round runs every env
        for k, r in runners.items():
            per_round[k].append(r.run(chunk))
    anchor = runners["Reacher-v5 (anchor)"]
    r_rate = anchor.steps / anchor.seconds
    print(f"actuator {args.actuator}; {args.rounds} interleaved rounds of {chunk} steps each (the vector env: "
          f"{max(1, chunk // args.num_envs)} calls of {args.num_envs}); ratio = total rate / anchor's total rate "
          f"(per-round ratio range in brackets)")
    for k, r in runners.items():
        rate = r.steps / r.seconds
        ratios = np.array(per_round[k]) / np.array(per_round["Reacher-v5 (anchor)"])
        print(f"{k:30s} {rate:10.0f} steps/s   {rate / r_rate:.2f}x   [{ratios.min():.2f}-{ratios.max():.2f}]")
    for single, vec in (("ArmThrow-v0 uniform random", f"  vector env, N = {args.num_envs}"),
                        ("ArmThrow-v0 whole episodes", f"vector env, N = {args.num_envs}, whole episodes")):
        rs, rv = runners[single], runners[vec]
        per = np.array(per_round[vec]) / np.array(per_round[single])
        print(f"vector / single ({single[12:]}): {(rv.steps / rv.seconds) / (rs.steps / rs.seconds):.2f}x "
              f"[{per.min():.2f}-{per.max():.2f}]")

    q = np.radians([50.0, 33.0, 20.0, 60.0, 80.0, 5.0])
    u = np.full(6, 2.0)
    tor = m.torso_vector(-0.1)
    tau = np.full(6, 5.0)
    M = np.empty((6, 6))
    F = np.empty(6)
    n = 20000
    t_eval_py = {}
    for name, fn in (("generated eval_mf", gen.eval_mf), ("eval_mf_fast (the step's)", eval_mf_fast)):
        fn(q, u, tor, tau, m.DISC_PARAMS, M, F)
        t0 = time.perf_counter()
        for _ in range(n):
            fn(q, u, tor, tau, m.DISC_PARAMS, M, F)
        t_eval_py[name] = (time.perf_counter() - t0) / n
    y = np.concatenate([q, u, [0.0]])
    p = arm.torso
    m.rk4(y, -0.1, 0.005, arm.n_substeps, tau, m.DISC_PARAMS, p.x, p.c, p.n)  # compiled or loaded: not timed
    t0 = time.perf_counter()
    for _ in range(n // 10):
        m.rk4(y, -0.1, 0.005, arm.n_substeps, tau, m.DISC_PARAMS, p.x, p.c, p.n)
    t_step = (time.perf_counter() - t0) / (n // 10)
    evals = 4 * arm.n_substeps
    for name, t in t_eval_py.items():
        print(f"{name} called from Python: {t * 1e6:8.2f} us (numba's dispatch from Python included)")
    print(f"one 5 ms step: RK4 x {arm.n_substeps} substeps = {evals} evaluations incl. torso and 6x6 "
          f"Cholesky solve: {t_step * 1e6:.1f} us, {t_step / evals * 1e6:.2f} us per evaluation")


if __name__ == "__main__":
    main()
