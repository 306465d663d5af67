"""The maximal-throw search (agents.arm_oracle): its CMA-ES finds a known optimum, its batch evaluation is the
single env's episode, and it never reports a throw shorter than the hand-crafted one it starts from."""

from __future__ import annotations

import numpy as np
import pytest

from agents.arm_oracle import ORACLE_ENV, Program, cmaes, handcrafted_program, maximal_throw, replay, run_programs
from frisbee_gym.envs.arm_vector import ArmThrowVectorEnv


def test_cmaes_finds_the_maximum_of_a_rotated_ellipsoid():
    rng = np.random.default_rng(0)
    n = 8
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    H = Q @ np.diag(np.logspace(0, 2, n)) @ Q.T  # condition number 100
    x_star = rng.uniform(-0.5, 0.5, n)

    def f(X):
        d = X - x_star
        return -np.einsum("ij,jk,ik->i", d, H, d)

    x, fx, hist = cmaes(f, np.zeros(n), 0.3, popsize=12, generations=250, seed=1)
    assert np.max(np.abs(x - x_star)) < 1e-3 and fx > -1e-5
    assert np.all(np.diff(np.maximum.accumulate(hist)) >= 0)


def test_batch_scores_are_the_single_envs_distances():
    base = handcrafted_program()
    venv = ArmThrowVectorEnv(3, **ORACLE_ENV)
    space = Program(base, venv.env.max_steps)
    rng = np.random.default_rng(2)
    progs = [space.decode(np.zeros(space.dim))] + [space.decode(rng.normal(0, 0.05, space.dim)) for _ in range(2)]
    scores, infos = run_programs(venv, progs)
    for p, s, info in zip(progs, scores, infos, strict=True):
        single = replay(p)["info"]
        if "failure" in single:
            assert s < 0
        else:
            assert info["range_m"] == single["range_m"] and s <= single["range_m"]
    assert scores[0] == pytest.approx(replay(base)["info"]["range_m"], abs=1e-12)  # no joint-range excess


def test_the_search_never_reports_less_than_its_start():
    res = maximal_throw(generations=2, popsize=6, seed=0)
    assert res["score"] >= res["handcrafted"]["info"]["range_m"] - 1e-9
    assert res["oracle"]["info"]["range_m"] >= res["score"] - 1e-9
