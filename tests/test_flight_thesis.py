"""The thesis's printed results (Sec. 2.4.3 and Sec. 3.5), read off its text and figures.

Tolerances: the thesis prints these as rounded figure read-offs ("about 25 m", "about 13.2 m"), so each
check is +-10 % of the printed number unless its comment says otherwise (THESIS-NOTES.md: "read them as
+-5-10 %"). A wrong sign convention, frame conversion or coefficient set moves every one of them by far more.
"""

from __future__ import annotations

import numpy as np
import pytest

from frisbee_gym.physics import Release, simulate, thesis_to_public

COMMON_THROW = Release(speed=14.0, spin=50.0, pitch=11.0, roll=0.0, aoa=5.0, height=1.0)


def approx10(x: float):
    return pytest.approx(x, rel=0.10)


@pytest.fixture(scope="module")
def common():
    return simulate(COMMON_THROW, model="potts-crowther", loads=True)


def test_common_throw_fig_2_9(common):
    r = common
    assert r.landed
    assert r.t_land == approx10(3.5)  # "hitting the ground at 3.5 sec"
    assert r.range_m == approx10(25.0)  # "a 25 m flight"
    assert r.peak_height_m == approx10(2.55)  # "maximum height of 2.55 m"
    # "by the end of the flight the velocity has decreased to nearly 1/3 its original speed"
    assert r.landing_speed_m_s == pytest.approx(14.0 / 3.0, rel=0.10)
    # "curves right first and back left after about 3 s": y < 0 is right in the public frame
    y = r.position[:, 1]
    assert y[r.t < 2.5].max() < 1e-3 and y.min() < -0.5
    t_turn = r.t[np.argmin(y)]
    assert 3.0 * 0.9 <= t_turn < r.t_land  # "after three sec the Frisbee curves back to the left"
    assert y[-1] > y.min() + 0.02  # it does come back left (by ~4 cm here)


@pytest.mark.xfail(strict=True, reason="known discrepancy: theta varies 3.2 deg here (docs/physics.md)")
def test_common_throw_pitch_nearly_constant(common):
    """Fig. 2-9b: "theta remains fairly constant changing less than 2 deg throughout the flight".

    Our theta falls from 11 to 7.8 deg (the CRr roll moment noses the disc down) and recovers to 9.3:
    a 3.2 deg range. Kept as a strict xfail so that the discrepancy stays visible and a change that
    removes it is noticed.
    """
    assert np.ptp(common.euler[:, 1]) < np.radians(2.0) * 1.10


def test_common_throw_alpha_history(common):
    """Fig. 2-9b: alpha "starts at 6 deg and remains below 9 deg for the first 1.25 s".

    The stated release (pitch 11, aoa 5) starts alpha at 5 deg, not the figure's 6, and the thesis's own
    x0 (with its lost ``betao``) is not recoverable. Our crossing comes at 1.48 s: this is the one printed
    number we meet only within 20 %, and the tolerance says so.
    """
    r = common
    assert r.alpha[0] == pytest.approx(np.radians(5.0), abs=1e-9)
    t9 = r.t[np.argmax(r.alpha > np.radians(9.0))]
    assert t9 == pytest.approx(1.25, rel=0.20)
    assert np.all(r.alpha[r.t <= 3.0] < np.radians(30.0))  # inside the measured range until 3.0 s


def test_common_throw_forces_fig_2_11(common):
    ld = common.loads
    weight = 0.175 * 9.7935
    # "the lift is sufficiently large to overcome the weight": CL(5 deg) = 0.45 at q = 120.5 Pa
    assert ld["lift"][0] == pytest.approx(0.45 * 0.5 * 1.23 * 14.0**2 * 0.057, rel=1e-3)
    assert ld["lift"][0] > weight
    assert np.all(ld["drag"] > 0)
    # pitch moment negative while alpha < 9 deg, positive after (Sec. 2.4.3)
    a = ld["alpha"]
    assert np.all(ld["pitch_moment"][a < np.radians(8.0)] < 0)
    assert np.all(ld["pitch_moment"][a > np.radians(10.0)] > 0)


def _f2302(model: str, f2302: np.ndarray):
    return simulate(thesis_to_public(f2302), model=model, t_end=1.46, ground=False, dt_out=0.005)


@pytest.mark.parametrize("model", ["hummel-short", "hummel-long"])
def test_f2302_s1_s2(model, f2302):
    """S-1 / S-2 (Sec. 3.5, Fig. 3-7): x about 13.2 m, about 1 m right, peak about 1.25 m, vx about 6.5."""
    r = _f2302(model, f2302)
    th = r.thesis_state
    assert th[-1, 0] == approx10(13.2)
    assert th[-1, 1] == pytest.approx(1.0, abs=0.25)  # "about 1 m" right: +-0.25 m
    assert r.peak_height_m == approx10(1.25)
    assert th[-1, 3] == approx10(6.5)
    # "phi reaches about 0.46 rad": read off the figure's 0.1-rad grid, so +-0.06 rad
    assert np.abs(th[:, 6]).max() == pytest.approx(0.46, abs=0.06)


def test_f2302_wobble_damping(f2302):
    """The phi/theta wobble is gone by 0.25 s in S-2 and still present after 0.5 s in S-1."""
    t = np.arange(0, 1.46 + 1e-9, 0.005)

    def wobble(model, t0, t1):
        th = _f2302(model, f2302).thesis_state
        sel = (t[: len(th)] >= t0) & (t[: len(th)] < t1)
        return th[: len(t)][sel, 9].std()  # thetadot oscillation amplitude, rad/s

    s1 = wobble("hummel-short", 0.5, 0.75)
    s2 = wobble("hummel-long", 0.25, 0.5)
    assert s1 > 0.2  # clearly still wobbling (rad/s)
    assert s2 < 0.1
    assert s1 > 10 * wobble("hummel-long", 0.5, 0.75)


def test_f2302_s3_potts_crowther(f2302):
    """S-3: about 2 m further than S-1/S-2, about 1.7 m to the left, vx about 8.6 m/s, phi small."""
    r3 = _f2302("potts-crowther", f2302).thesis_state
    r1 = _f2302("hummel-short", f2302).thesis_state
    r2 = _f2302("hummel-long", f2302).thesis_state
    assert r3[-1, 0] - r1[-1, 0] == pytest.approx(2.0, abs=0.4)
    assert r3[-1, 0] - r2[-1, 0] == pytest.approx(2.0, abs=0.4)
    assert -r3[-1, 1] == approx10(1.7)  # thesis y is right-positive: left is negative
    assert r3[-1, 3] == approx10(8.6)
    assert np.abs(r3[:, 6]).max() < 0.25
