"""The maximal throw of ``ArmThrow-v0``: CMA-ES over the excitations, seeded from the hand-crafted throw.

The oracle is an open-loop excitation program from the reference start state (no start noise): the
hand-crafted throw's own excitations (its computed-torque law run once, recorded), plus a correction
per DOF that is piecewise linear over ``knots`` equally spaced times from t0 to the latest release,
clipped to [-1, 1], and a release step. CMA-ES (Hansen 2016, "The CMA Evolution Strategy: A Tutorial",
the (mu/mu_w, lambda) variant with rank-one and rank-mu updates; written here with numpy, seeded) maximises
the landing distance, less a penalty on any joint-range excess; a failing episode scores ``-fail_penalty -
10``. Each generation's population is one batch of the native vector env
(:class:`frisbee_gym.envs.arm_vector.ArmThrowVectorEnv`), so every candidate is an exact env episode.

``python -m agents.arm_oracle [--generations N]`` prints the result; ``python -m agents.arm`` prints it beside
the hand-crafted throw.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from frisbee_gym.envs.arm_task import TORSO_WORK_LIMIT_J
from frisbee_gym.envs.arm_throw import ArmThrowEnv
from frisbee_gym.envs.arm_vector import ArmThrowVectorEnv

#: CMA-ES generations of the default search: 6,000 (192,000 episodes, about 4 min on the 2-core host)
#: reach 78.3 m, and 20,000 only 0.3 m more (docs/arm.md, "The maximal throw": converged to the seed's
#: optimum; another seed's lies 1.9 % higher). 1,500 (74.5 m) were still climbing.
GENERATIONS = 6000
#: the oracle's env: the default env without start noise or effort cost (a throw, not a policy)
ORACLE_ENV = {"start_noise_deg": 0.0, "start_rate_noise": 0.0, "effort_weight": 0.0}
RELEASE_SPAN = 10.0  # one unit of the release gene moves the release by this many control steps


@dataclass(frozen=True)
class ThrowProgram:
    """An open-loop throw: excitations (steps, 6) in [-1, 1] and the step at whose start the disc goes."""

    excitations: np.ndarray
    release_step: int


def handcrafted_program(env_kwargs: dict[str, Any] | None = None) -> ThrowProgram:
    """The hand-crafted throw's excitations, recorded from one noise-free episode, released at t = 0."""
    from agents.arm import ArmHandcrafted

    env = ArmThrowEnv(**{**ORACLE_ENV, **(env_kwargs or {})})
    hc = ArmHandcrafted(env)
    obs, _ = env.reset(seed=0)
    ex = []
    while True:
        a, _ = hc.predict(obs)
        if a[6] > 0:
            break
        ex.append(a[:6].astype(float))
        obs, _, term, _, _ = env.step(a)
        if term:
            raise RuntimeError("the hand-crafted throw failed before its release")
    return ThrowProgram(np.array(ex), len(ex))


class Program:
    """The search space: genes (knots * 6 + 1,) -> a :class:`ThrowProgram` around a base program."""

    def __init__(self, base: ThrowProgram, max_steps: int, knots: int = 10) -> None:
        self.base = base
        self.max_steps = max_steps  # the release must come at a step < max_steps
        self.knots = knots
        self.dim = 6 * knots + 1
        n = max_steps
        pad = np.repeat(base.excitations[-1:], n - len(base.excitations), axis=0)
        self._ex = np.concatenate([base.excitations, pad])[:n]
        s = np.linspace(0.0, knots - 1.0, n)  # each step's place between the knots
        self._lo = np.minimum(np.floor(s).astype(int), knots - 2)
        self._w = s - self._lo

    def decode(self, genes: np.ndarray) -> ThrowProgram:
        g = np.asarray(genes, float)
        k = g[:-1].reshape(6, self.knots)
        delta = (1.0 - self._w) * k[:, self._lo] + self._w * k[:, self._lo + 1]  # (6, steps)
        ex = np.clip(self._ex + delta.T, -1.0, 1.0)
        step = int(np.clip(self.base.release_step + round(RELEASE_SPAN * g[-1]), 1, self.max_steps - 1))
        return ThrowProgram(ex, step)


def run_programs(venv: ArmThrowVectorEnv, programs: list[ThrowProgram]) -> tuple[np.ndarray, list[dict]]:
    """Each program as one sub-env's episode (``len(programs) == venv.num_envs``): scores and release info."""
    n = venv.num_envs
    venv.reset(seed=0)
    score = np.zeros(n)
    limits = np.zeros(n)
    done = np.zeros(n, dtype=bool)
    out: list[dict] = [{} for _ in range(n)]
    a = np.zeros((n, 7))
    for k in range(max(p.release_step for p in programs) + 1):
        for i, p in enumerate(programs):
            if k < p.release_step:
                a[i, :6] = p.excitations[k]
                a[i, 6] = -1.0
            else:
                a[i, 6] = 1.0
        _, _, term, _, info = venv.step(a)
        live = ~done
        limits[live] += info["reward_limits"][live]
        for i in np.flatnonzero(term & live).tolist():
            if info.get("_failure", np.zeros(n, bool))[i]:
                score[i] = -venv.env.fail_penalty - 10.0
            else:
                score[i] = info["range_m"][i] + 10.0 * limits[i]
                out[i] = {key: float(v[i]) for key, v in info.items() if not key.startswith("_")
                          and info["_" + key][i]}
        done |= term
        if done.all():
            break
    return score, out


def cmaes(f, x0: np.ndarray, sigma0: float, *, popsize: int, generations: int, seed: int = 0,
          bounds: float = 1.5, show_progress: bool = False) -> tuple[np.ndarray, float, list[float]]:
    """Maximise ``f`` (a batch of points (lambda, dim) -> scores) with CMA-ES from ``x0``; returns the best
    point seen, its score and the best score per generation. Points are clipped to +-``bounds``;
    ``show_progress``: a tqdm bar over the generations, with the best score so far."""
    rng = np.random.default_rng(seed)
    n = x0.size
    lam = popsize
    mu = lam // 2
    w = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    w /= w.sum()
    mueff = 1.0 / np.sum(w ** 2)
    cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n)
    cs = (mueff + 2) / (n + mueff + 5)
    c1 = 2 / ((n + 1.3) ** 2 + mueff)
    cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
    damps = 1 + 2 * max(0.0, math.sqrt((mueff - 1) / (n + 1)) - 1) + cs
    chin = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
    mean, sigma = x0.astype(float).copy(), float(sigma0)
    C = np.eye(n)
    pc = np.zeros(n)
    ps = np.zeros(n)
    B, D = np.eye(n), np.ones(n)
    best_x, best_f, history = mean.copy(), -math.inf, []
    bar = None
    if show_progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=generations, desc="maximal throw (CMA-ES)", unit="gen", leave=False)
    for g in range(generations):
        z = rng.standard_normal((lam, n))
        y = z @ (B * D).T
        x = np.clip(mean + sigma * y, -bounds, bounds)
        if g == 0:
            x[-1] = mean  # the start point itself is a candidate: the search never reports worse than it
        y = (x - mean) / sigma  # the clipped steps, so that the update sees what was evaluated
        fx = np.asarray(f(x), float)
        order = np.argsort(-fx)
        if fx[order[0]] > best_f:
            best_f, best_x = float(fx[order[0]]), x[order[0]].copy()
        history.append(float(fx[order[0]]))
        if bar is not None:
            bar.update(1)
            bar.set_postfix(best=f"{best_f:.2f}", refresh=False)
        ysel = y[order[:mu]]
        yw = w @ ysel
        mean = mean + sigma * yw
        invsqrt = B @ np.diag(1 / D) @ B.T
        ps = (1 - cs) * ps + math.sqrt(cs * (2 - cs) * mueff) * invsqrt @ yw
        hsig = np.linalg.norm(ps) / math.sqrt(1 - (1 - cs) ** (2 * (g + 1))) / chin < 1.4 + 2 / (n + 1)
        pc = (1 - cc) * pc + hsig * math.sqrt(cc * (2 - cc) * mueff) * yw
        C = ((1 - c1 - cmu) * C + c1 * (np.outer(pc, pc) + (1 - hsig) * cc * (2 - cc) * C)
             + cmu * (ysel.T * w) @ ysel)
        sigma *= math.exp((cs / damps) * (np.linalg.norm(ps) / chin - 1))
        C = np.triu(C) + np.triu(C, 1).T
        D2, B = np.linalg.eigh(C)
        D = np.sqrt(np.maximum(D2, 1e-20))
    if bar is not None:
        bar.close()
    return best_x, best_f, history


class _ProgramPolicy:
    """A program as a policy (``predict``): its excitations step by step, the release at its step."""

    def __init__(self, program: ThrowProgram) -> None:
        self.program, self.k = program, 0

    def predict(self, obs: Any, deterministic: bool = True) -> tuple[np.ndarray, None]:
        k, p = self.k, self.program
        self.k += 1
        return (np.r_[np.zeros(6), 1.0] if k >= p.release_step else np.r_[p.excitations[k], -1.0]), None


def replay(program: ThrowProgram, env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """One program in a single env (seed 0): :func:`agents.arm.throw_record`'s release info, joint powers
    (W) and the torso's work on the arm by the last control step (J), and the release time."""
    from agents.arm import throw_record

    env = ArmThrowEnv(**{**ORACLE_ENV, **(env_kwargs or {})})
    rec = throw_record(env, _ProgramPolicy(program), seed=0)
    return {**rec, "release_t": rec["info"].get("release_t", float("nan"))}


def maximal_throw(*, generations: int = GENERATIONS, popsize: int = 32, knots: int = 10, sigma0: float = 0.05,
                  seed: int = 0, env_kwargs: dict[str, Any] | None = None, show_progress: bool = False
                  ) -> dict[str, Any]:
    """Run the search; returns the best program, its score, history, release info and joint powers
    (``show_progress``: a bar over the generations)."""
    t0 = time.perf_counter()
    kw = {**ORACLE_ENV, **(env_kwargs or {})}
    base = handcrafted_program(env_kwargs)
    venv = ArmThrowVectorEnv(popsize, **kw)
    space = Program(base, venv.env.max_steps, knots)
    evaluations = [0]

    def f(X: np.ndarray) -> np.ndarray:
        evaluations[0] += len(X)
        return run_programs(venv, [space.decode(x) for x in X])[0]

    x, fx, hist = cmaes(f, np.zeros(space.dim), sigma0, popsize=popsize, generations=generations, seed=seed,
                        show_progress=show_progress)
    best = space.decode(x)
    rep = replay(best, env_kwargs)
    hc = replay(base, env_kwargs)
    return {"program": best, "score": fx, "history": hist, "evaluations": evaluations[0],
            "seconds": time.perf_counter() - t0, "oracle": rep, "handcrafted": hc}


def main() -> None:
    """``python -m agents.arm_oracle [--generations N] [--popsize N] [--seed S]``: the maximal throw."""
    import argparse

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("--generations", type=int, default=GENERATIONS)
    ap.add_argument("--popsize", type=int, default=32)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    res = maximal_throw(generations=args.generations, popsize=args.popsize, seed=args.seed, show_progress=True)
    print_comparison(res)


def print_comparison(res: dict[str, Any]) -> None:
    """The maximal throw beside the hand-crafted one (noise-free start), and the thesis's radar maximum."""
    rows = [("landing distance (m)", "range_m", "-"), ("release speed (m/s)", "release_speed", "max 22.4 (radar)"),
            ("release spin (rad/s)", "release_spin", "46.5 +- 3.7 (57 % effort)"),
            ("angle of attack alpha (deg)", "release_alpha", "0 - 15"), ("release t (s)", "release_t", "0"),
            ("joint work at release (J)", "work", "35")]
    o, h = res["oracle"], res["handcrafted"]
    print(f"maximal throw: CMA-ES, {res['evaluations']} episodes, {res['seconds']:.0f} s")
    print(f"{'quantity':30s} {'hand-crafted':>13s} {'maximal':>10s}   thesis")
    for name, key, ref in rows:
        print(f"{name:30s} {h['info'].get(key, float('nan')):13.2f} {o['info'].get(key, float('nan')):10.2f}   {ref}")
    names = ("horiz. adduction", "adduction", "ext. rotation", "elbow flexion", "pronation", "wrist flexion")
    for k, n in enumerate(names):
        print(f"peak power {n:20s} {h['peak_power'][k]:13.0f} {o['peak_power'][k]:10.0f}   "
              f"{'312 W (horiz. abduction)' if k == 0 else '-'}")
    print(f"{'peak total joint power (W)':30s} {h['peak_total_power']:13.0f} {o['peak_total_power']:10.0f}")
    print(f"{'torso work at release (J)':30s} {h['torso_work']:13.1f} {o['torso_work']:10.1f}   "
          f"limit {TORSO_WORK_LIMIT_J:g}")


if __name__ == "__main__":
    main()
