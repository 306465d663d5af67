"""The switchable release geometry of the arm (docs/arm.md, "Closing the loop on the measured
release"): the pivot's mechanics, energy, calibration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frisbee_gym.arm import params as P
from frisbee_gym.arm.release import pivot_release
from frisbee_gym.arm.variants import ARM_MODELS, PIVOT_BRAKE_FIT, ArmModel, arm_setup, reference_release

M, IA = P.MASS_DISC, P.IA_DISC
R = 0.5 * P.DISC_DIAMETER
IG = IA + M * R * R


def test_pivot_with_the_grip_stopped_is_the_sudden_pin_by_hand():
    """Level disc, centre R ahead of G (+x), spinning clockwise w0; G moves at V along -y, the way the
    spin carries the centre. brake = 1 stops G: angular momentum about G, Ia w0 + m R (w0 R + V), is
    shared by I_G = Ia + m R^2, and the disc then turns about the stopped G."""
    w0, V = 20.0, 5.0
    n = np.array([0.0, 0.0, 1.0])
    r = np.array([R, 0.0, 0.0])
    w = np.array([0.0, 0.0, -w0])
    v = np.array([0.0, -V, 0.0]) + np.cross(w, r)  # v_C = v_G + w x r
    pivot_release(v, w, n, r, 1.0, M, IA)
    w1 = (IA * w0 + M * R * (w0 * R + V)) / IG
    assert -w[2] == pytest.approx(w1, rel=1e-14)
    assert -w[2] == pytest.approx(w0 + M * R * V / IG, rel=1e-14)
    assert np.allclose(v, [0.0, -w1 * R, 0.0], rtol=0, atol=1e-12)  # rigid rotation about G at rest
    assert w[0] == 0.0 and w[1] == 0.0


def test_pivot_off_or_without_spin_changes_nothing():
    rng = np.random.default_rng(0)
    v = rng.normal(0, 5, 3)
    w = rng.normal(0, 20, 3)
    n = np.array([0.0, 0.0, 1.0])
    r = np.array([0.0, R, 0.0])
    v0, w0 = v.copy(), w.copy()
    pivot_release(v, w, n, r, 0.0, M, IA)
    assert np.array_equal(v, v0) and np.array_equal(w, w0)
    w[:] = (1.0, -2.0, 0.0)  # wobble only, no spin about n
    w1 = w.copy()
    pivot_release(v, w, n, r, 0.7, M, IA)
    assert np.array_equal(v, v0) and np.array_equal(w, w1)


def test_pivot_energy_and_momentum_bookkeeping():
    """Random tilted discs, any spin sense: the impulse J e at G (J = m Ia dv / I_G) accounts for the
    change of momentum, of angular momentum about the centre, and of kinetic energy
    (dKE = -J (v_G.e + v_G'.e) / 2); the energy never rises and |spin| never falls."""
    rng = np.random.default_rng(1)
    ID = P.ID_DISC
    for _ in range(50):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        a = np.cross(n, rng.normal(size=3))
        r = R * a / np.linalg.norm(a)
        v = rng.normal(0, 8, 3)
        w = rng.normal(0, 25, 3)
        k = rng.uniform(0, 1)
        v1, w1 = v.copy(), w.copy()
        pivot_release(v1, w1, n, r, k, M, IA)
        wn, wn1 = w @ n, w1 @ n
        e = np.sign(wn) * np.cross(n, r) / R
        vg = v - np.cross(w, r)
        dv = k * max(0.0, vg @ e)
        J = M * IA * dv / IG
        assert np.allclose(M * (v1 - v), -J * e, atol=1e-12)
        assert IA * (wn1 - wn) == pytest.approx(J * np.cross(r, e) @ n, abs=1e-12)
        assert np.allclose(w1 - wn1 * n, w - wn * n, atol=1e-12)  # the wobble is untouched

        def ke(v_, w_, n=n):
            s = w_ @ n
            wp = w_ - s * n
            return 0.5 * M * v_ @ v_ + 0.5 * IA * s * s + 0.5 * ID * wp @ wp

        vg1 = v1 - np.cross(w1, r)
        assert vg1 @ e == pytest.approx(vg @ e - dv, abs=1e-10)  # G lost dv along e
        assert ke(v1, w1) - ke(v, w) == pytest.approx(-J * (vg @ e + vg1 @ e) / 2, abs=1e-10)
        assert ke(v1, w1) <= ke(v, w) + 1e-12
        assert abs(wn1) >= abs(wn) - 1e-12


@pytest.mark.parametrize("name", sorted(ARM_MODELS))
def test_named_models_are_calibrated(name):
    """The stored tilt and stance meet the calibration's conditions: the measured release (Table 4-3 at
    t = 0) flies downrange, level, at alpha 7.5 deg; the measured-release model spins at 46.5 rad/s."""
    s = reference_release(arm_setup(name))
    assert s.roll == pytest.approx(0.0, abs=1e-6)
    assert s.alpha == pytest.approx(7.5, abs=1e-6)
    assert s.direction == pytest.approx(0.0, abs=1e-6)
    if ARM_MODELS[name].pivot_brake == PIVOT_BRAKE_FIT:
        assert s.spin == pytest.approx(46.5, abs=1e-6)


def test_measured_release_model_checks_on_what_was_not_fitted():
    """Only the spin was fitted: speed within one std of 12.7 +- 0.92, disc energy within 15 % of 16.8 J."""
    s = reference_release(arm_setup("measured-release"))
    assert abs(s.speed - 12.7) < 0.92
    assert abs(s.kinetic_energy - 16.8) < 0.15 * 16.8
    assert 0.0 <= s.alpha <= 15.0


def test_torso_translation_points_at_the_target():
    from frisbee_gym.arm.model import torso_vector

    st = arm_setup("measured-release")
    tor = torso_vector(0.0, st.torso)
    d = math.radians(-st.stance_deg)
    assert np.allclose(tor[12:14], [math.cos(d), math.sin(d)], atol=1e-12)  # 1.0 m/s along the throw
    old = torso_vector(0.0, arm_setup("rigid-grip").torso)
    assert np.allclose(old[12:15], [1.0, 0.0, 0.0], atol=1e-12)


def test_bad_arm_models_are_rejected():
    with pytest.raises(ValueError, match="pivot_brake"):
        ArmModel(pivot_brake=1.5)
    with pytest.raises(ValueError, match="torso_direction"):
        ArmModel(torso_direction="up")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="arm model"):
        arm_setup("nope")
