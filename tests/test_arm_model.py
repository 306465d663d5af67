"""Physics checks of the throwing arm (Hummel 2003 Ch. 4 / App. C): two formulations, energy, round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frisbee_gym.arm import model as m
from frisbee_gym.arm import newton_euler as ne
from frisbee_gym.arm import params as P
from frisbee_gym.arm.kinematics import TABLE_4_3, Profile, acceleration_start, joint_profile, torso_profile


def _random_state(rng):
    # joint angles over the anatomical box, away from the theta8 = +-90 deg singularity of the Euler angles
    q = rng.uniform(np.radians([-60, -40, -60, 0, 0, -70]), np.radians([140, 80, 90, 150, 180, 80]))
    u = rng.normal(0.0, 6.0, 6)
    tor = np.concatenate([rng.uniform(-1, 1, 3), rng.normal(0, 3, 3), rng.normal(0, 20, 3),
                          rng.normal(0, 1, 3), rng.normal(0, 1, 3), rng.normal(0, 5, 3)])
    tau = rng.normal(0.0, 20.0, 6)
    return q, u, tor, tau


def _still_torso(phi=(-0.7, 0.1, -0.45), ij=(0.0, 0.0, 1.4)) -> Profile:
    from scipy.interpolate import PPoly

    polys = [PPoly(np.array([[v]]), np.array([-10.0, 10.0])) for v in (*phi, *ij)]
    return Profile.from_ppolys(polys)


def test_kane_matches_newton_euler_on_random_states():
    """Generated Kane equations vs the numpy Newton-Euler/virtual-power formulation: same accelerations."""
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(25):
        q, u, tor, tau = _random_state(rng)
        dp = np.array(P.disc_params(tuple(rng.uniform(-0.5, 0.5, 2))))
        a_kane = m.forward_dynamics(q, u, tor, tau, dp)
        M2, F2 = ne.mass_forcing(q, u, tor, tau, dp)
        a_ne = np.linalg.solve(M2, F2)
        worst = max(worst, float(np.max(np.abs(a_kane - a_ne)) / np.max(np.abs(a_ne))))
    assert worst < 1e-8, worst


def test_energy_matches_between_formulations():
    rng = np.random.default_rng(2)
    q, u, tor, _ = _random_state(rng)
    assert np.allclose(m.energy(q, u, tor), ne.energy(q, u, tor), rtol=1e-12)


def test_mass_matrix_symmetric_positive_definite():
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, u, tor, tau = _random_state(rng)
        M, _ = m.mass_forcing(q, u, tor, tau)
        assert np.allclose(M, M.T, rtol=0, atol=1e-14)
        assert np.all(np.linalg.eigvalsh(M) > 0)


def test_shoulder_map_is_the_generated_partial_angular_velocity():
    """Hand-written B(q) (power = tau . B u) = the Kane derivation's relative angular velocity map."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        q, u, tor, _ = _random_state(rng)
        J = m.joint_map(q, u, tor)
        B = np.empty((3, 3))
        m.shoulder_map(q, B)
        assert np.allclose(J[:, :3], B, atol=1e-14)
        assert np.allclose(J[:, 3:], 0.0, atol=1e-14)


def test_work_equals_energy_change_with_the_torso_still():
    """Torso still: joint work = change of kinetic + potential energy over a throw-like motion (1e-6)."""
    prof = _still_torso()
    tor = m.torso_vector(0.0, prof)
    assert np.all(tor[3:9] == 0) and np.all(tor[12:] == 0)
    q0 = np.radians([90.0, 33.0, 30.0, 60.0, 90.0, 10.0])
    y = np.concatenate([q0, np.zeros(6), [0.0]])
    e0 = sum(m.energy(y[:6], y[6:12], tor))
    limits = np.array([40.0, 30.0, 10.0, 12.0, 3.0, 2.0])
    dt = 0.002
    for k in range(150):  # 0.3 s, torques held per step like the env
        t = k * dt
        tau = limits * np.sin(2 * math.pi * np.array([1.5, 2.0, 3.0, 2.5, 4.0, 5.0]) * t + 0.3)
        y = m.rk4(y, t, dt, 4, tau, m.DISC_PARAMS, prof.x, prof.c, prof.n)
    e1 = sum(m.energy(y[:6], y[6:12], tor))
    work = y[12]
    assert abs(work) > 5.0  # a real throw's worth of work, not a trivial pass
    assert abs((e1 - e0) - work) <= 1e-6 * abs(work), (e1 - e0, work)


def test_inverse_dynamics_is_the_inverse_of_forward_dynamics():
    rng = np.random.default_rng(5)
    for _ in range(10):
        q, u, tor, tau = _random_state(rng)
        a = m.forward_dynamics(q, u, tor, tau)
        assert np.allclose(m.inverse_dynamics(q, u, a, tor), tau, rtol=1e-9, atol=1e-9)


def test_inverse_dynamics_torques_reproduce_the_prescribed_motion():
    """Feed-forward torques of the measured throw, integrated forward, track it (no feedback at all)."""
    prof = torso_profile()
    ref = joint_profile()
    t0 = acceleration_start()
    dt = 0.0005
    n = int(round(-t0 / dt))
    r = ref(t0)
    y = np.concatenate([r[:, 0], r[:, 1], [0.0]])
    err = 0.0
    for k in range(n):
        t = t0 + k * dt
        tm = t + 0.5 * dt
        rm = ref(tm)
        tau = m.inverse_dynamics(rm[:, 0], rm[:, 1], rm[:, 2], m.torso_vector(tm, prof))
        y = m.rk4(y, t, dt, 1, tau, m.DISC_PARAMS, prof.x, prof.c, prof.n)
        err = max(err, float(np.max(np.abs(y[:6] - ref(t + dt)[:, 0]))))
    assert err < math.radians(0.5), math.degrees(err)


def test_torso_profile_meets_table_4_3():
    prof = torso_profile()
    t_a = acceleration_start()
    assert -0.45 < t_a < -0.3
    for k, name in enumerate(("phi1", "phi2", "phi3")):
        mx, mn, rel, rate, peak, t_peak = TABLE_4_3[name]
        assert math.degrees(prof(0.0)[k, 0]) == pytest.approx(rel, abs=1e-9)
        assert math.degrees(prof(0.0)[k, 1]) == pytest.approx(rate, abs=1e-9)
        assert math.degrees(prof(t_peak)[k, 1]) == pytest.approx(peak, abs=1e-9)
        ts = np.linspace(t_a, 0.8, 2000)
        vals = np.degrees([prof(t)[k, 0] for t in ts])
        rates = np.degrees([prof(t)[k, 1] for t in ts])
        assert mn - 0.5 <= vals.min() and vals.max() <= mx + 0.5  # the table is printed to 1 deg
        assert np.max(np.abs(rates)) == pytest.approx(abs(peak), rel=1e-3)
    assert math.degrees(prof(t_a)[0, 0]) == pytest.approx(TABLE_4_3["phi1"][0], abs=1e-9)
    assert math.degrees(prof(0.8)[0, 0]) == pytest.approx(TABLE_4_3["phi1"][1], abs=1e-9)


def test_torso_angular_velocity_from_euler_rates_matches_finite_differences():
    """tor[3:9] (torso angular velocity / acceleration on its own axes) against differentiated DCMs."""
    prof = torso_profile()

    def R(t):
        a, b, c = m.torso_vector(t, prof)[0:3]
        from frisbee_gym.arm.newton_euler import rotation

        ex, ey, ez = np.eye(3)
        return rotation(ez, a) @ rotation(ey, b) @ rotation(ex, c)

    for t in (-0.3, -0.1, -0.02):
        h = 1e-6
        W = R(t).T @ (R(t + h) - R(t - h)) / (2 * h)
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        assert np.allclose(w, m.torso_vector(t, prof)[3:6], atol=1e-7)
        wd = (m.torso_vector(t + h, prof)[3:6] - m.torso_vector(t - h, prof)[3:6]) / (2 * h)
        assert np.allclose(wd, m.torso_vector(t, prof)[6:9], atol=1e-5)


def test_reference_joint_profile_meets_table_4_3_at_release():
    r = joint_profile()(0.0)
    for k, name in enumerate(("theta7", "theta8", "theta9", "theta10", "theta11", "theta12")):
        _, _, rel, rate, _, _ = TABLE_4_3[name]
        assert math.degrees(r[k, 0]) == pytest.approx(rel, abs=1e-9)
        assert math.degrees(r[k, 1]) == pytest.approx(rate, abs=1e-9)


def test_bad_input_is_rejected():
    tor = m.torso_vector(0.0)
    with pytest.raises(ValueError, match="q contains non-finite"):
        m.forward_dynamics(np.full(6, np.nan), np.zeros(6), tor, np.zeros(6))
    with pytest.raises(ValueError, match="shape"):
        m.mass_forcing(np.zeros(5), np.zeros(6), tor)
    with pytest.raises(ValueError, match="t1 > t0"):
        m.simulate_arm(np.zeros(12), 0.0, -1.0, np.zeros(6))
