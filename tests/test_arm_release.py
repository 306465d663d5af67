"""Release conversion: the hand's state becomes the flight core's initial state (thesis conventions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frisbee_gym.arm import params as P
from frisbee_gym.arm.model import HandState
from frisbee_gym.arm.release import hand_to_flight
from frisbee_gym.physics import Release, release_state, thesis_to_public

_PT = np.array([1.0, -1.0, -1.0])


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _hand_from_thesis(s12, grip=None, stance_deg=0.0):
    """A hand holding the disc in the attitude of the thesis state s12, built from App. A's definitions.

    Thesis axes [d1 d2 c3] = Rx(phi) Ry(theta) Rz(gamma) in N_thesis (x forward, y right, z down);
    omega on the C axes is [phid cos(theta), thetad, phid sin(theta) + gammad].
    """
    A = np.array(P.grip_axes()) if grip is None else grip
    phi, th, phid, thd, gd, gam = s12[6:12]
    Rt = _rx(phi) @ _ry(th) @ _rz(gam)
    Rc = _rx(phi) @ _ry(th)
    w_t = Rc @ np.array([phid * math.cos(th), thd, phid * math.sin(th) + gd])
    d1 = _PT * Rt[:, 0]
    c3 = _PT * Rt[:, 2]
    n = -c3
    d2 = np.cross(n, d1)
    R_disc = np.column_stack([d1, d2, n])
    Rs = _rz(math.radians(-stance_deg))
    R_hand = Rs @ R_disc @ A.T
    return HandState(position=Rs @ (_PT * s12[0:3]), velocity=Rs @ (_PT * s12[3:6]), R=R_hand,
                     omega=Rs @ (_PT * w_t), points=np.zeros((10, 3)))


def test_release_conversion_matches_thesis_to_public_for_any_attitude():
    rng = np.random.default_rng(0)
    for _ in range(20):
        s12 = np.zeros(12)
        s12[2] = -rng.uniform(0.5, 2.0)
        s12[3:6] = rng.normal(0, 8, 3)
        s12[6:8] = rng.uniform(-1.2, 1.2, 2)
        s12[8:11] = rng.normal(0, 10, 3)
        s12[11] = rng.uniform(-3, 3)
        stance = rng.uniform(-90, 90)
        y13, _ = hand_to_flight(_hand_from_thesis(s12, stance_deg=stance), stance_deg=stance)
        expect = thesis_to_public(s12)
        assert np.allclose(y13[[2, 3, 4, 5, 10, 11, 12]], expect[[2, 3, 4, 5, 10, 11, 12]], atol=1e-10)
        # quaternions: equal up to sign
        assert min(np.abs(y13[6:10] - expect[6:10]).max(), np.abs(y13[6:10] + expect[6:10]).max()) < 1e-10


@pytest.mark.parametrize("rel", [Release(14.0, 50.0, 11.0, 0.0, 5.0, 1.0),
                                 Release(12.7, 46.5, 5.0, -10.0, 10.0, 1.2),
                                 Release(10.0, 30.0, -3.0, 20.0, 0.0, 0.9)])
def test_summary_recovers_the_release_and_state_agrees_with_release_state(rel):
    """A hand releasing a contract ``Release`` gives back its speed, spin, pitch, roll, aoa and height."""
    th = math.radians(rel.pitch)
    gam = th - math.radians(rel.aoa)
    s12 = np.zeros(12)
    s12[2] = -rel.height
    s12[3] = rel.speed * math.cos(gam)
    s12[5] = -rel.speed * math.sin(gam)
    s12[6] = math.radians(rel.roll)
    s12[7] = th
    s12[10] = rel.spin
    y13, s = hand_to_flight(_hand_from_thesis(s12))
    assert s.speed == pytest.approx(rel.speed, abs=1e-9)
    assert s.spin == pytest.approx(rel.spin, abs=1e-9)
    assert s.pitch == pytest.approx(rel.pitch, abs=1e-9)
    assert s.roll == pytest.approx(rel.roll, abs=1e-9)
    assert s.aoa == pytest.approx(rel.aoa, abs=1e-9)
    # the thesis's alpha = atan(v.c3 / |v_p|), from the public state: c3 = -(normal up)
    from frisbee_gym.physics import normal_up

    v = y13[3:6]
    c3 = -normal_up(y13)
    vn = v @ c3
    assert s.alpha == pytest.approx(math.degrees(math.atan2(vn, np.linalg.norm(v - vn * c3))), abs=1e-9)
    if rel.roll == 0.0:
        assert s.alpha == pytest.approx(rel.aoa, abs=1e-9)
    assert s.height == pytest.approx(rel.height, abs=1e-12)
    assert s.wobble == pytest.approx(0.0, abs=1e-9)
    ref = release_state(rel)
    assert np.allclose(y13[[2, 3, 4, 5, 10, 11, 12]], ref[[2, 3, 4, 5, 10, 11, 12]], atol=1e-10)
    assert min(np.abs(y13[6:10] - ref[6:10]).max(), np.abs(y13[6:10] + ref[6:10]).max()) < 1e-10
    # kinetic energy: translational m v^2 / 2 and rotational Ia spin^2 / 2 (Sec. 4.4.3's split)
    assert s.kinetic_energy_translational == pytest.approx(0.5 * 0.175 * rel.speed**2)
    assert s.kinetic_energy_rotational == pytest.approx(0.5 * 0.002352 * rel.spin**2)


def test_backhand_spin_is_positive_clockwise_from_above():
    """A level disc (top normal up) turning clockwise seen from above has positive spin."""
    R = np.array(P.grip_axes()).T  # hand axes such that the disc axes are the world axes
    hand = HandState(np.array([0, 0, 1.0]), np.array([10.0, 0, 0]), R, np.array([0, 0, -40.0]),
                     np.zeros((10, 3)))
    _, s = hand_to_flight(hand)
    assert s.spin == pytest.approx(40.0)
    assert s.pitch == pytest.approx(0.0, abs=1e-12) and s.roll == pytest.approx(0.0, abs=1e-12)


def test_stance_turns_the_throw():
    R = np.array(P.grip_axes()).T
    hand = HandState(np.array([0, 0, 1.0]), np.array([0.0, -10.0, 0]), R, np.array([0, 0, -40.0]),
                     np.zeros((10, 3)))
    y, s = hand_to_flight(hand, stance_deg=90.0)
    assert s.direction == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(y[3:6], [10.0, 0, 0], atol=1e-12)


def test_bad_hand_states_are_rejected():
    R = np.eye(3)
    ok = dict(position=np.array([0, 0, 1.0]), velocity=np.array([10.0, 0, 0]), R=R, omega=np.zeros(3),
              points=np.zeros((10, 3)))
    with pytest.raises(ValueError, match="velocity is not finite"):
        hand_to_flight(HandState(**{**ok, "velocity": np.array([np.nan, 0, 0])}))
    with pytest.raises(ValueError, match="below the ground"):
        hand_to_flight(HandState(**{**ok, "position": np.array([0, 0, -0.1])}))
    with pytest.raises(ValueError, match="stance_deg"):
        hand_to_flight(HandState(**ok), stance_deg=float("inf"))


def test_compiled_release_from_the_arm_state_is_hand_to_flight():
    """The env's one-call release (kinematics + conversion + pivot) equals hand_state -> hand_to_flight."""
    from frisbee_gym.arm.kinematics import joint_profile
    from frisbee_gym.arm.model import hand_state, torso_vector
    from frisbee_gym.arm.release import N_SUMMARY, SUMMARY_FIELDS
    from frisbee_gym.arm.step import release_state as arm_release
    from frisbee_gym.arm.variants import arm_setup

    ref = joint_profile()
    rng = np.random.default_rng(3)
    for name in ("rigid-grip", "measured-release"):
        st = arm_setup(name)
        prof = st.torso
        brake = st.model.pivot_brake
        for t in (-0.3, -0.1, 0.0):
            y = np.concatenate([ref(t)[:, 0] + rng.normal(0, 0.05, 6), ref(t)[:, 1] + rng.normal(0, 0.5, 6), [0.0]])
            a = math.radians(st.stance_deg)
            y13 = np.empty(13)
            summ = np.empty(N_SUMMARY)
            code = arm_release(y, t, st.dp, prof.x, prof.c, prof.n, st.grip, math.cos(a), math.sin(a),
                               P.MASS_DISC, P.IA_DISC, P.ID_DISC, st.r_gc, brake, y13, summ)
            assert code == 0
            hand = hand_state(y[:6], y[6:12], torso_vector(t, prof), st.dp)
            y_ref, s_ref = hand_to_flight(hand, stance_deg=st.stance_deg, grip=st.grip, grip_to_centre=st.r_gc,
                                          pivot_brake=brake)
            assert np.allclose(y13, y_ref, rtol=0, atol=1e-12)
            for k, v in zip(SUMMARY_FIELDS, summ, strict=True):
                assert v == pytest.approx(getattr(s_ref, k), abs=1e-10)
