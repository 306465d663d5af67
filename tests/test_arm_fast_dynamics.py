"""Two formulations of the arm's equations of motion that must agree: the hand-written TMT code of
frisbee_gym.arm.fast_dynamics (what the integrators call) and the generated Kane code
(frisbee_gym.arm.model.mass_forcing): the mass matrix M and the forcing F of M u' = F."""

from __future__ import annotations

import numpy as np

from frisbee_gym.arm import params as P
from frisbee_gym.arm.fast_dynamics import eval_mf_fast, eval_mf_fast_into, scratch
from frisbee_gym.arm.model import DISC_PARAMS, mass_forcing, torso_vector

_Q_LO = np.radians([-60.0, -40.0, -60.0, 0.0, 0.0, -70.0])  # away from theta8 = +-90 deg
_Q_HI = np.radians([140.0, 80.0, 90.0, 150.0, 180.0, 80.0])


def _random_state(rng):
    q = rng.uniform(_Q_LO, _Q_HI)
    u = rng.uniform(-30.0, 30.0, 6)
    tor = torso_vector(rng.uniform(-0.4, 0.1))
    tau = rng.uniform(-50.0, 50.0, 6)
    return q, u, tor, tau


def _both(q, u, tor, tau, dp):
    M0, F0 = mass_forcing(q, u, tor, tau, dp)
    M1, F1 = np.full((6, 6), np.nan), np.full(6, np.nan)  # every entry must be written
    eval_mf_fast(q, u, tor, tau, dp, M1, F1)
    return M0, F0, M1, F1


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(a)))


def test_fast_matches_generated_kane_on_random_states():
    """At 300 random states (torso motion, joint rates to 30 rad/s, torques to 50 N m) M and F agree to
    1e-11 of their largest entries, and M is symmetric positive definite (a mass matrix)."""
    rng = np.random.default_rng(12)
    worst_m = worst_f = 0.0
    for _ in range(300):
        q, u, tor, tau = _random_state(rng)
        M0, F0, M1, F1 = _both(q, u, tor, tau, DISC_PARAMS)
        worst_m = max(worst_m, _rel(M0, M1))
        worst_f = max(worst_f, _rel(F0, F1))
        assert np.array_equal(M1, M1.T)
        np.linalg.cholesky(M1)  # raises unless positive definite
        assert np.min(np.linalg.eigvalsh(M1)) > 0.0
    assert worst_m < 1e-11, worst_m
    assert worst_f < 1e-11, worst_f


def test_fast_matches_generated_kane_with_other_grips_and_discs():
    """The disc merged into the hand (composite inertia) for other grips, masses, and no disc at all."""
    rng = np.random.default_rng(13)
    for k in range(40):
        q, u, tor, tau = _random_state(rng)
        mass = 0.0 if k == 0 else rng.uniform(0.1, 0.3)
        dp = np.array(P.disc_params(tuple(rng.uniform(-0.5, 0.5, 2)), tuple(rng.uniform(-0.05, 0.05, 3)),
                                    mass=mass))
        M0, F0, M1, F1 = _both(q, u, tor, tau, dp)
        assert _rel(M0, M1) < 1e-11
        assert _rel(F0, F1) < 1e-11


def test_scratch_variant_is_the_same_function():
    """The caller-owned scratch gives the same numbers bit for bit, and no entry is read before written."""
    rng = np.random.default_rng(14)
    S = scratch()
    S[:] = np.nan  # nothing may be read before it is written
    for _ in range(5):
        q, u, tor, tau = _random_state(rng)
        M1, F1 = np.empty((6, 6)), np.empty(6)
        M2, F2 = np.empty((6, 6)), np.empty(6)
        eval_mf_fast(q, u, tor, tau, DISC_PARAMS, M1, F1)
        eval_mf_fast_into(q, u, tor, tau, DISC_PARAMS, M2, F2, S)
        assert np.array_equal(M1, M2) and np.array_equal(F1, F2)
