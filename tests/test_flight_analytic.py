"""Analytic solutions of Ch. 2, each to <= 0.1 % (most to far better).

Every case switches parts of the model off through the parameter row, so the closed-form answer is
exact for the equations being integrated; the tolerance is then the integrator's, not the physics'.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from frisbee_gym.physics import (
    PARAM_INDEX,
    AeroModel,
    Air,
    Release,
    aero_loads,
    param_matrix,
    release_state,
    simulate,
    simulate_batch,
)
from frisbee_gym.physics.frames import normal_up, quat_to_matrix, rot_x

G = 9.7935
M = 0.175
IA = 0.002352
ID = 0.001219
AREA = 0.057
RHO = 1.23


def zero_model(**coefs) -> AeroModel:
    base = dict(CLo=0.0, CLa=1e-12, CDo=0.0, CDa=0.0, CMo=0.0, CMa=0.0, CRr=0.0, CMq=0.0, CRp=0.0, CNr=0.0)
    base.update(coefs)
    return AeroModel(name="test", kind="linear", **base)


def test_vacuum_parabola_and_interpolated_landing():
    """Aero off: x = vx t, z = h + vz t - g t^2/2; landing time from the quadratic, not the last step."""
    rel = Release(speed=14.0, spin=50.0, pitch=11.0, roll=0.0, aoa=5.0, height=1.0)
    r = simulate(rel, model=zero_model(), air=Air(density=0.0))
    y0 = release_state(rel)
    vx, vz, h = y0[3], y0[5], y0[2]
    t_land = (vz + math.sqrt(vz * vz + 2 * G * h)) / G
    assert r.landed
    assert r.t_land == pytest.approx(t_land, rel=1e-9)
    assert r.range_m == pytest.approx(vx * t_land, rel=1e-9)
    assert r.peak_height_m == pytest.approx(h + vz * vz / (2 * G), rel=1e-9)
    t = r.t
    np.testing.assert_allclose(r.position[:, 2], h + vz * t - 0.5 * G * t * t, atol=1e-9)
    np.testing.assert_allclose(r.position[:, 1], 0.0, atol=1e-12)
    assert r.position[-1, 2] == 0.0


def _torque_free_state(spin: float, tilt_rate: float) -> np.ndarray:
    y0 = release_state(Release(speed=0.0, spin=spin, pitch=0.0, roll=0.0, aoa=0.0, height=100.0))
    y0[10] += tilt_rate  # a transverse angular velocity (about x) sets the disc wobbling
    return y0


def test_torque_free_wobble_frequency_is_ia_over_id_times_spin():
    """Sec. 2.3.2: with no moments, the axis cones around H at |H|/Id ~= (Ia/Id) * spin (1.93x)."""
    spin = 50.0
    y0 = _torque_free_state(spin, tilt_rate=1.0)
    r = simulate(y0, model=zero_model(), air=Air(density=0.0), ground=False, t_end=2.0, dt_out=1e-4,
                 rtol=1e-11, atol=1e-12)
    theta = r.euler[:, 1]
    x = theta - theta.mean()
    idx = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = r.t[idx] - x[idx] * (r.t[idx + 1] - r.t[idx]) / (x[idx + 1] - x[idx])
    freq = 2 * math.pi * (len(tc) - 1) / (tc[-1] - tc[0])
    w = y0[10:13]
    c3 = -normal_up(y0)
    H = ID * (w - np.dot(w, c3) * c3) + IA * np.dot(w, c3) * c3
    assert freq == pytest.approx(np.linalg.norm(H) / ID, rel=1e-3)
    assert freq == pytest.approx(IA / ID * spin, rel=2e-3)  # the thesis's "roughly twice" (1.93x)
    # spin about the symmetry axis is constant (Euler's third equation, Ia wz' = 0)
    spin_t = -np.einsum("ij,ij->i", r.omega, normal_up(r.state))
    np.testing.assert_allclose(spin_t, spin, rtol=1e-9)


#: both integrators on the exact solutions; ark3 treats the nutation term implicitly, so the torque-free
#: cone checks its closed-form implicit solve (ark3 is 3rd order: rtol 1e-10 is its tight setting here)
METHODS = [("dp5", 1e-11), ("ark3", 1e-10)]


@pytest.mark.parametrize("method,rtol", METHODS)
def test_torque_free_axis_cones_exactly_about_angular_momentum(method, rtol):
    """Exact torque-free solution: c3(t) = Rot(H, |H| t / Id) c3(0), and H is conserved."""
    y0 = _torque_free_state(40.0, tilt_rate=3.0)
    r = simulate(y0, model=zero_model(), air=Air(density=0.0), ground=False, t_end=1.0, dt_out=0.01,
                 rtol=rtol, atol=rtol / 10, method=method)
    w0 = y0[10:13]
    n0 = normal_up(y0)
    H = ID * (w0 - np.dot(w0, n0) * n0) + IA * np.dot(w0, n0) * n0
    rate = np.linalg.norm(H) / ID
    k = H / np.linalg.norm(H)
    for t, y in zip(r.t, r.state, strict=True):
        a = rate * t
        expected = n0 * math.cos(a) + np.cross(k, n0) * math.sin(a) + k * np.dot(k, n0) * (1 - math.cos(a))
        np.testing.assert_allclose(normal_up(y), expected, atol=1e-7 if method == "ark3" else 1e-8)
        n = normal_up(y)
        w = y[10:13]
        Ht = ID * (w - np.dot(w, n) * n) + IA * np.dot(w, n) * n
        np.testing.assert_allclose(Ht, H, atol=1e-10)


@pytest.mark.parametrize("method,rtol", METHODS)
def test_precession_rate_is_moment_over_ia_spin(method, rtol):
    """Sec. 2.3.2, M = Ia * psi_dot * spin: a constant pitch moment turns the axis steadily.

    Only CMo acts; no lift, no drag, g ~ 0, so the disc flies straight at constant speed and the pitch
    moment keeps its size while the axis rolls about the velocity. Starting on the steady-precession
    solution (omega = spin + Omega), the axis must rotate about x at exactly Omega = M / (Ia spin);
    with a wrong sign or size the disc would nutate instead and the test fails.
    """
    v, spin, cmo = 12.0, 60.0, -0.05
    d = 2 * math.sqrt(AREA / math.pi)
    moment = 0.5 * RHO * v * v * AREA * d * cmo  # about ulat (thesis right = public -y)
    omega_p = abs(moment) / (IA * spin)
    model = zero_model(CMo=cmo)
    P = param_matrix(model, air=Air(gravity=1e-9))
    y0 = release_state(Release(speed=v, spin=spin, pitch=0.0, roll=0.0, aoa=0.0, height=100.0))
    # Omega = H x M / |H|^2 with H = Ia*spin*c3, M = moment * ulat
    c3 = -normal_up(y0)
    ulat = np.cross(c3, np.array([1.0, 0.0, 0.0]))
    Hs = IA * spin * c3
    Om = np.cross(Hs, moment * ulat) / np.dot(Hs, Hs)
    assert np.linalg.norm(Om) == pytest.approx(omega_p, rel=1e-12)
    y0[10:13] += Om
    r = simulate(y0, model=model, params=P, ground=False, t_end=1.0, dt_out=0.01, rtol=rtol, atol=rtol / 10,
                 method=method)
    roll = np.arctan2(-normal_up(r.state)[:, 1], normal_up(r.state)[:, 2])  # > 0: right edge down
    np.testing.assert_allclose(roll, omega_p * r.t, rtol=1e-4, atol=1e-7)
    # the thesis's rule: a negative pitch moment rolls the disc to the right (Sec. 2.3.2)
    assert roll[-1] > 0
    for y, t in zip(r.state[::10], r.t[::10], strict=True):
        np.testing.assert_allclose(quat_to_matrix(y[6:10])[:, 2], rot_x(omega_p * t) @ [0, 0, 1], atol=1e-6)


@pytest.mark.parametrize("method,rtol", METHODS)
def test_damped_nutation_decays_at_qad_c_over_id(method, rtol):
    """The damping moments on a wobble (Sec. 2.3.3, code form ``qad (CRp w_roll, CMq w_lat)``): with
    CMq = CRp = c and nothing else acting, the transverse moment is ``qad c w_perp``, so Euler's equations
    in body axes are linear, ``Id zeta' = (i (Ia - Id) w3 + qad c) zeta`` for ``zeta = w_x + i w_y``:
    the wobble turns at ``(Ia/Id - 1) w3`` in the disc's axes and decays at exactly ``qad |c| / Id``.

    No lift, no drag, g ~ 0: the disc flies straight at constant speed and the spin w3 stays constant. The
    wobble is small (a 0.5-deg cone), so the angle of attack stays in the measured range. This is the rate
    the sensor logs' nutation is read against (docs/identify.md, "The wobble is a nutation").
    """
    v, spin, c = 12.0, 60.0, -0.01
    d = 2 * math.sqrt(AREA / math.pi)
    qad = 0.5 * RHO * v * v * AREA * d
    model = zero_model(CMq=c, CRp=c)
    P = param_matrix(model, air=Air(gravity=1e-9))
    y0 = release_state(Release(speed=v, spin=spin, pitch=0.0, roll=0.0, aoa=0.0, height=100.0))
    y0[10:13] += quat_to_matrix(y0[6:10]) @ np.array([1.0, 0.0, 0.0])
    r = simulate(y0, model=model, params=P, ground=False, t_end=0.5, dt_out=0.005, rtol=rtol, atol=rtol / 10,
                 method=method)
    wb = np.einsum("nji,nj->ni", np.array([quat_to_matrix(q) for q in r.state[:, 6:10]]), r.omega)
    w3 = wb[0, 2]
    np.testing.assert_allclose(wb[:, 2], w3, rtol=1e-9)
    zeta = wb[:, 0] + 1j * wb[:, 1]
    expected = zeta[0] * np.exp((1j * (IA - ID) / ID * w3 + qad * c / ID) * r.t)
    np.testing.assert_allclose(zeta, expected, rtol=0, atol=1e-6 * abs(zeta[0]))


def test_spin_down_is_exponential():
    """Code form: Ia d(spin)/dt = CNr * spin, so spin(t) = spin0 exp(CNr t / Ia)."""
    cnr = -1e-3
    y0 = release_state(Release(speed=0.0, spin=50.0, pitch=0.0, roll=0.0, aoa=0.0, height=100.0))
    r = simulate(y0, model=zero_model(CNr=cnr), air=Air(density=0.0), ground=False, t_end=2.0,
                 rtol=1e-11, atol=1e-12)
    spin_t = -np.einsum("ij,ij->i", r.omega, normal_up(r.state))
    np.testing.assert_allclose(spin_t, 50.0 * np.exp(cnr * r.t / IA), rtol=1e-8)


def test_level_flight_speed_eq_2_14():
    """Eq. 2.14: v = sqrt(2 m g / (rho A CL(alpha))) keeps the disc level (no drag, no moments).

    The speed that keeps the disc at constant height after 0.2 s is found by bisection over a batch
    and compared with the formula to 0.1 %.
    """
    clo, cla, alpha = 0.2, 2.96, math.radians(4.0)
    model = zero_model(CLo=clo, CLa=cla)
    v_level = math.sqrt(2 * M * G / (RHO * AREA * (clo + cla * alpha)))
    assert math.sqrt(2 * M * G / (RHO * AREA * clo)) == pytest.approx(16.0, rel=0.03)  # "16 m/s" in the text
    factors = np.linspace(0.98, 1.02, 81)
    Y0 = np.stack([
        release_state(Release(speed=v_level * f, spin=50.0, pitch=4.0, roll=0.0, aoa=4.0, height=5.0))
        for f in factors
    ])
    b = simulate_batch(Y0, model=model, t_eval=[0.2], ground=False, t_end=0.2, rtol=1e-10, atol=1e-11)
    dz = b.states[:, 0, 2] - 5.0
    i = int(np.nonzero(np.diff(np.sign(dz)))[0][0])
    f0 = factors[i] - dz[i] * (factors[i + 1] - factors[i]) / (dz[i + 1] - dz[i])
    assert f0 == pytest.approx(1.0, abs=1e-3)


def test_steady_glide_eq_2_15():
    """Eq. 2.15 at alpha = 9 deg: tan(beta) = CD/CL and L^2 + D^2 = (m g)^2 give a steady glide.

    With CL = 0.67 and CD = 0.24 beta = 19.7 deg. (Sec. 2.4.2 prints "CD = .024", a typo for 0.24:
    0.024 would give beta = 2.1 deg, not the printed -19.3 deg.)
    Released on that glide the velocity must stay constant; released 1 % faster it must not.
    """
    cl, cd, alpha = 0.67, 0.24, math.radians(9.0)
    cla = 2.0
    model = zero_model(CLo=cl - cla * alpha, CLa=cla, CDo=cd)
    beta = math.atan(cd / cl)
    assert math.degrees(beta) == pytest.approx(19.7, abs=0.1)  # the thesis prints 19.3
    v = math.sqrt(2 * M * G / (RHO * AREA * math.hypot(cl, cd)))
    pitch = math.degrees(-beta + alpha)  # flight-path angle = pitch - aoa
    for f, should_be_steady in ((1.0, True), (1.01, False)):
        y0 = release_state(Release(speed=v * f, spin=50.0, pitch=pitch, roll=0.0, aoa=9.0, height=50.0))
        r = simulate(y0, model=model, ground=False, t_end=1.0, rtol=1e-10, atol=1e-11)
        speed = np.linalg.norm(r.velocity, axis=1)
        steady = np.max(np.abs(speed / speed[0] - 1)) < 1e-4
        assert steady == should_be_steady
    path = np.degrees(np.arctan2(r.velocity[:, 2], r.velocity[:, 0]))
    assert path[0] == pytest.approx(-math.degrees(beta), abs=1e-9)


def test_extra_side_force_pushes_left_for_positive_coefficient():
    """The documented sign of the extra side axis e_S: +y (left) for a level flight along +x."""
    model = zero_model(CLo=0.3, CLa=2.0, CDo=0.1).replace(x_S_1=0.05)
    y0 = release_state(Release(speed=14.0, spin=50.0, pitch=5.0, roll=0.0, aoa=5.0, height=1.5))
    r = simulate(y0, model=model, t_end=0.3, ground=False)
    assert r.position[-1, 1] > 0
    assert PARAM_INDEX["x_S_1"] > PARAM_INDEX["wind_z"]


def test_log_law_wind_profile():
    """Air.wind_z0 > 0: the horizontal wind is the log law u*/kappa ln(1 + h/z0), equal to Air.wind at
    wind_zref, zero at the ground, uniform in its vertical part. A disc at rest and level feels a
    drag 1/2 rho A CD(0) u(h)^2 along the wind, so the drag ratio between heights is (u2/u1)^2."""
    model = zero_model(CDo=0.3)
    air = Air(wind=(4.8, 0.0, 0.0), wind_z0=0.1, wind_zref=1.5)
    heights = np.array([0.0, 0.5, 1.5, 6.0])
    states = np.zeros((len(heights), 13))
    states[:, 2] = heights
    states[:, 6] = 1.0  # level, at rest
    fx = aero_loads(states, model=model, air=air)["force_world"][:, 0]
    u = 4.8 * np.log1p(heights / 0.1) / np.log1p(1.5 / 0.1)
    np.testing.assert_allclose(fx, 0.5 * RHO * AREA * 0.3 * u**2, rtol=1e-12, atol=1e-15)
    uniform = aero_loads(states, model=model, air=Air(wind=(4.8, 0.0, 0.0)))["force_world"][:, 0]
    assert fx[2] == pytest.approx(uniform[2], rel=1e-12)  # at wind_zref the two agree
    assert fx[0] == 0.0
    with pytest.raises(ValueError, match="wind_z0"):
        Air(wind_z0=-0.1)
