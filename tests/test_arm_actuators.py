"""The arm's muscle torque generators (Yeadon, King & Wilson 2006 torque/velocity, first-order activation):
isometric torque, zero torque at omega_max, the eccentric branch, the activation's step response against
an ODE solver, and the energy bookkeeping of the work they do; the hand-crafted throw within 80 %."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from agents.arm import ArmHandcrafted
from frisbee_gym.arm import model as m
from frisbee_gym.arm.actuators import (
    HANDCRAFTED_MAX_ACTIVATION,
    M_FECC,
    M_K,
    M_KE,
    BoxSpec,
    MuscleSpec,
    hill,
    rk4_muscle_into,
    torques,
)
from frisbee_gym.arm.kinematics import Profile
from frisbee_gym.arm.release import hand_to_flight
from frisbee_gym.envs.arm_throw import ArmThrowEnv

SPEC = MuscleSpec()
#: RK4 substeps per 5 ms step in the energy test: the torque/velocity curve has kinks (at v = 0 and at
#: v = 1) where RK4 drops to low order; with 4 substeps the work matches the energy to 2e-5, with 16 to 1e-6
N_SUB = 16


def _still_torso(phi=(-0.7, 0.1, -0.45), ij=(0.0, 0.0, 1.4)) -> Profile:
    from scipy.interpolate import PPoly

    polys = [PPoly(np.array([[v]]), np.array([-10.0, 10.0])) for v in (*phi, *ij)]
    return Profile.from_ppolys(polys)


def _rate_state(rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A joint state whose torque-axis rates are ``rate`` (theta8 = theta9 = 0: B(q) maps u[:3] to itself
    up to its permutation z_H, y_H, x_H = theta7', theta8', theta9')."""
    q = np.zeros(6)
    return q, np.asarray(rate, float)


def test_isometric_torque_at_zero_speed():
    """At zero joint speed each generator gives activation x T0, in its own direction."""
    q, u = _rate_state(np.zeros(6))
    rng = np.random.default_rng(0)
    for _ in range(5):
        act = rng.uniform(0, 1, 12)
        T0 = np.asarray(SPEC.isometric)
        assert np.allclose(torques(SPEC, act, q, u), act[:6] * T0[:, 0] - act[6:] * T0[:, 1], rtol=1e-14)


def test_torque_falls_to_zero_at_omega_max():
    """A fully active generator shortening at omega_max (or faster) gives no torque; just below, a little."""
    wmax = SPEC.omega_max
    for i in range(6):
        for d, col in ((1.0, 0), (-1.0, 1)):
            act = np.zeros(12)
            act[i + 6 * col] = 1.0
            for factor, zero in ((1.0, True), (1.5, True), (0.99, False)):
                rate = np.zeros(6)
                rate[i] = d * factor * wmax[i, col]
                tau = torques(SPEC, act, *_rate_state(rate))[i]
                assert (tau == 0.0) if zero else (0.0 < d * tau < 0.05 * SPEC.isometric[i][col])


def test_concentric_branch_is_hills_hyperbola_through_the_half_speed_point():
    """(F + a)(v + b) = (F0 + a) b with a / F0 = b / vmax = k, and f(1/2) is the published point."""
    mp = SPEC.pack()
    for j in range(12):
        i, col = j % 6, j // 6
        k = mp[M_K + j]
        assert hill(0.5, k, mp[M_FECC + j], mp[M_KE + j]) == pytest.approx(SPEC.f_half_speed[i][col], rel=1e-12)
        for v in (0.1, 0.3, 0.7):
            f = hill(v, k, mp[M_FECC + j], mp[M_KE + j])
            assert (f + k) * (v + k) == pytest.approx((1.0 + k) * k, rel=1e-12)


def test_eccentric_branch_rises_to_its_asymptote_with_the_slope_ratio():
    """Lengthening: f rises monotonically from 1 towards f_ecc (about 1.1-1.4), continuous at v = 0, with
    a slope there SLOPE_RATIO times the concentric slope (Yeadon et al. 2006)."""
    mp = SPEC.pack()
    for j in range(12):
        k, fe, ke = mp[M_K + j], mp[M_FECC + j], mp[M_KE + j]
        assert 1.05 < fe < 1.45
        vs = -np.logspace(-4, 3, 50)
        f = np.array([hill(v, k, fe, ke) for v in vs])
        assert np.all(np.diff(f) > 0) and np.all((f > 1.0) & (f < fe)) and fe - f[-1] < 1e-3 * fe
        h = 1e-6  # second-order one-sided differences on each side of v = 0

        def f_(v, k=k, fe=fe, ke=ke):
            return hill(v, k, fe, ke)

        s_ecc = (3.0 * f_(0.0) - 4.0 * f_(-h) + f_(-2 * h)) / (2 * h)
        s_con = (-3.0 * f_(0.0) + 4.0 * f_(h) - f_(2 * h)) / (2 * h)
        assert hill(-1e-12, k, fe, ke) == pytest.approx(1.0, abs=1e-9)
        assert s_ecc / s_con == pytest.approx(SPEC.slope_ratio, rel=1e-5)


def test_activation_step_response_matches_an_ode_solver():
    """Excitation switched on (then off) in the env: each generator's activation after each control step
    equals a' = (u - a) / tau integrated by an ODE solver (tau_act rising, tau_deact falling)."""
    env = ArmThrowEnv()
    env.reset(seed=0)
    a0 = env.activations
    plan = [np.array([1.0, -1.0, 0.5, -0.3, 0.0, 1.0])] * 6 + [np.zeros(6)] * 6
    got = []
    for e in plan:
        _, _, term, _, _ = env.step(np.r_[e, -1.0])
        assert not term
        got.append(env.activations)
    ex = [np.r_[np.maximum(e, 0), np.maximum(-e, 0)] for e in plan]

    def rhs(_t, a, u):
        tau = np.where(u > a, SPEC.tau_activation, SPEC.tau_deactivation)
        return (u - a) / tau

    a = a0
    for k, u in enumerate(ex):
        # per generator: within a step the sign of u - a never changes, so tau is constant
        sol = solve_ivp(rhs, (0.0, env.dt), a, args=(u,), rtol=1e-12, atol=1e-14, method="DOP853")
        a = sol.y[:, -1]
        assert np.allclose(got[k], a, rtol=0, atol=1e-10), k
    assert np.all(got[5][[0, 5]] > 0.85) and np.all(got[-1][[0, 5]] < 0.6 * got[5][[0, 5]])


def test_work_equals_energy_change_and_the_disc_gets_its_share():
    """Torso still, muscles driven by random bang-bang excitations (a new pattern every 50 ms): the
    generators' work (integrated with the state) equals the change of the arm's kinetic + potential energy
    (1e-6), and the disc's share, the released disc's kinetic energy (rigid grip) plus m g dz, is the
    arm-with-disc's energy less the same arm's with a massless disc."""
    prof = _still_torso()
    tor = m.torso_vector(0.0, prof)
    dp = m.DISC_PARAMS
    dp0 = np.array(dp)
    dp0[0] = 0.0
    dp0[4:] = 0.0
    q0 = np.radians([90.0, 33.0, 30.0, 60.0, 90.0, 10.0])
    y = np.concatenate([q0, np.zeros(6), [0.0]])
    e0 = sum(m.energy(y[:6], y[6:12], tor, dp))
    e0_arm = sum(m.energy(y[:6], y[6:12], tor, dp0))
    hand0 = m.hand_state(y[:6], y[6:12], tor, dp)
    mp = SPEC.pack()
    rng = np.random.default_rng(3)
    act = np.zeros(12)
    scratch = [np.empty((len(prof.n), 3)), np.empty(18), np.empty((6, 6)), np.empty(6), np.empty((3, 3))]
    ks = [np.empty(13) for _ in range(5)]
    dt = 0.005
    for k in range(40):  # 0.2 s
        if k % 10 == 0:  # a new bang-bang pattern every 50 ms
            e = rng.choice([-1.0, 1.0], 6)
        ex = np.r_[np.maximum(e, 0), np.maximum(-e, 0)]
        yc = np.empty(13)
        rk4_muscle_into(y, k * dt, dt, N_SUB, act, ex, mp, dp, prof.x, prof.c, prof.n, *scratch, *ks, yc,
                        np.empty(12), np.empty(6), np.empty(6))
        y = yc
        tau_s = np.where(ex > act, SPEC.tau_activation, SPEC.tau_deactivation)
        act = ex + (act - ex) * np.exp(-dt / tau_s)
    e1 = sum(m.energy(y[:6], y[6:12], tor, dp))
    work = y[12]
    assert abs(work) > 5.0
    assert abs((e1 - e0) - work) <= 1e-6 * abs(work), (e1 - e0, work)
    # the disc's share: released (rigid grip, no stance turn), its energy as the flight core sees it
    hand1 = m.hand_state(y[:6], y[6:12], tor, dp)
    _, s0 = hand_to_flight(hand0)
    _, s1 = hand_to_flight(hand1)
    g, mass = 9.8, dp[0]
    disc = (s1.kinetic_energy - s0.kinetic_energy) + mass * g * (hand1.position[2] - hand0.position[2])
    arm = sum(m.energy(y[:6], y[6:12], tor, dp0)) - e0_arm
    assert disc > 1.0
    assert abs(arm + disc - work) <= 1e-6 * abs(work), (arm, disc, work)


def test_handcrafted_throw_needs_at_most_80_percent_activation():
    """The measured motion (Table 4-3) tracked under the default generators: no generator above 80 %, no
    excitation at its bound, and the release of the measured throws (12.7 +- 0.92 m/s, 46.5 +- 3.7 rad/s)."""
    env = ArmThrowEnv()
    hc = ArmHandcrafted(env)
    obs, _ = env.reset(seed=0)
    peak = np.zeros(12)
    for _ in range(env.max_steps + 1):
        a, _ = hc.predict(obs)
        if a[6] <= 0:
            assert np.all(np.abs(a[:6]) < 1.0)
        obs, _, term, _, info = env.step(a)
        peak = np.maximum(peak, env.activations)
        if term:
            break
    assert info.get("released") and "failure" not in info
    assert peak.max() <= HANDCRAFTED_MAX_ACTIVATION
    assert abs(info["release_speed"] - 12.7) < 0.92 and abs(info["release_spin"] - 46.5) < 3.7
    assert info["landing_x"] > 15.0


def test_no_bang_bang_delivers_a_flick_in_55_ms():
    """Issue 21: with the torque box a bang-bang excitation does about 200 J of joint work in the first
    55 ms; with the generators no constant bang-bang pattern does more than 40 J (a learned flick had 89-129
    J at release then; the hand-crafted throw does 48 J in its 0.37 s)."""
    best = {}
    for act in ("box", "muscle"):
        env = ArmThrowEnv(actuator=act)
        most = 0.0
        for signs in itertools.product((-1.0, 1.0), repeat=6):
            env.reset(seed=0)
            for _ in range(11):
                _, _, term, _, info = env.step(np.r_[signs, -1.0])
                if term:
                    break
            most = max(most, info["work"])
        best[act] = most
    assert best["box"] > 150.0 and best["muscle"] < 40.0, best


def test_bad_specs_are_refused():
    with pytest.raises(ValueError, match="isometric"):
        MuscleSpec(isometric=((1.0, 2.0),))
    with pytest.raises(ValueError, match="f_half_speed"):
        MuscleSpec(f_half_speed=((0.6, 0.2),) * 6)
    with pytest.raises(ValueError, match="f_eccentric"):
        MuscleSpec(f_eccentric=((0.9, 1.2),) * 6)
    with pytest.raises(ValueError, match="tau_activation"):
        MuscleSpec(tau_activation=0.0)
    with pytest.raises(ValueError, match="torque_limits"):
        BoxSpec(torque_limits=(1.0, -2.0, 3.0, 4.0, 5.0, 6.0))
    with pytest.raises(ValueError, match="actuator"):
        ArmThrowEnv(actuator="spring")
