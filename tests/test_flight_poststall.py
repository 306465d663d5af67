"""The aerodynamics at every attitude: the measured range kept, the post-stall model outside it.

The thesis's coefficients hold inside -10..30 deg (Potts & Crowther's sweep). Outside, each preset blends
into a normal-force (flat-plate) model. What must hold there is physics, not a number of ours: C1
continuity, the face-on limits of a circular plate (Hoerner: CD 1.17), the symmetry of a full turn, a
flat fall at the plate's terminal speed, finite flights from any attitude and the mirror symmetry of the
equations.
"""

from __future__ import annotations

import math
from importlib import resources

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from frisbee_gym.physics import (
    FLIGHT_INTEGRATOR,
    MODEL_NAMES,
    Release,
    aero_coefficients,
    aero_loads,
    get_model,
    release_state,
    simulate,
    simulate_batch,
    thesis_to_public,
)
from frisbee_gym.physics.coefficients import (
    ALPHA_HI,
    ALPHA_LO,
    CD90,
    CRR_ALPHA,
    POST_STALL_BLEND_HI,
    POST_STALL_BLEND_LO,
)

KEYS = ("CL", "CD", "CM", "CRoll")
#: Every point where a piece of the model meets another: the blends' two ends, the CRr grid's ends,
#: face-on (+-90 deg, where the full-turn angle passes from the upright to the inverted disc) and +-180.
JOINTS = np.array([
    ALPHA_LO - POST_STALL_BLEND_LO, ALPHA_LO, CRR_ALPHA[0], ALPHA_HI, ALPHA_HI + POST_STALL_BLEND_HI,
    math.pi / 2, -math.pi / 2, math.pi - ALPHA_HI, -math.pi - ALPHA_LO,
])


@pytest.mark.parametrize("model", MODEL_NAMES)
@pytest.mark.parametrize("spin_parameter", [0.0, 0.4, -0.4])
def test_coefficients_are_c1_at_every_joint(model, spin_parameter):
    """Value and slope from the left equal those from the right at every joint (to O(h) = 1e-5).

    A kink (a coefficient held constant past a table end, say) shows as a slope jump of order 0.1-10 per
    rad, far above the O(h) difference of a smooth joint."""
    h = 1e-6
    for a in JOINTS:
        x = np.array([a - 2 * h, a - h, a, a + h, a + 2 * h])
        x = np.clip(x, -math.pi, math.pi)
        c = aero_coefficients(x, model=model, spin_parameter=spin_parameter)
        for k in KEYS:
            v = c[k]
            left = (3 * v[2] - 4 * v[1] + v[0]) / (2 * h)  # one-sided second-order slopes
            right = (-3 * v[2] + 4 * v[3] - v[4]) / (2 * h)
            assert abs(v[3] - v[1]) < 1e-4, (model, k, math.degrees(a))
            assert left == pytest.approx(right, abs=2e-3), (model, k, math.degrees(a))


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_face_on_limits_and_the_inverted_disc(model):
    c = aero_coefficients(np.array([-math.pi / 2, math.pi / 2]), model=model, spin_parameter=0.3)
    assert np.all((c["CD"] >= 1.0) & (c["CD"] <= 1.3))  # circular flat plate, Hoerner 1.17
    np.testing.assert_allclose(c["CD"], CD90, rtol=1e-12)
    np.testing.assert_allclose(c["CL"], 0.0, atol=1e-12)  # no lift face-on ...
    np.testing.assert_allclose(c["CM"], 0.0, atol=1e-12)  # ... and the centre of pressure at the centre
    np.testing.assert_allclose(c["CRoll"], 0.0, atol=1e-12)
    # lift changes sign through +-90 deg (the disc passes to upside down)
    d = np.radians(5.0)
    near = aero_coefficients(np.array([math.pi / 2 - d, math.pi / 2 + d, -math.pi / 2 + d, -math.pi / 2 - d]),
                             model=model)["CL"]
    assert near[0] > 0 > near[1] and near[2] < 0 < near[3]
    # upside down (|alpha| > 90 deg): the same curve with the camber's sign flipped
    a = np.radians(np.linspace(-175.0, 175.0, 71))
    up = aero_coefficients(a, model=model)
    inv = aero_coefficients(np.where(a > 0, math.pi - a, -math.pi - a), model=model)
    np.testing.assert_allclose(inv["CL"], -up["CL"], atol=1e-12)
    np.testing.assert_allclose(inv["CM"], -up["CM"], atol=1e-12)
    np.testing.assert_allclose(inv["CD"], up["CD"], atol=1e-12)
    c0 = aero_coefficients(np.array([0.0, math.pi]), model=model)
    assert c0["CL"][1] == pytest.approx(-c0["CL"][0], abs=1e-12) and c0["CL"][0] > 0  # camber lift, flipped


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_physical_everywhere(model):
    """Drag positive, lift and pitch moment bounded, over the whole turn and any spin."""
    a = np.linspace(-math.pi, math.pi, 3601)
    for s in (0.0, 0.2, -1.0, 5.0):
        c = aero_coefficients(a, model=model, spin_parameter=s)
        assert np.all(c["CD"] > 0.0)
        assert np.all(np.abs(c["CL"]) < 2.0) and np.all(np.abs(c["CM"]) < 0.5)
        assert np.all(np.isfinite(np.stack([c[k] for k in KEYS])))


def test_tables_unchanged_inside_the_measured_range():
    """Inside -10..30 deg the kernels' CL, CD, CM are scipy's not-a-knot CubicSpline of each data file
    (MATLAB interp1 'spline', App. A), built independently, to rounding; the linear presets are eqs. 3.1,
    3.2 and 3.4 in the code's form."""
    x = np.linspace(ALPHA_LO, ALPHA_HI, 2001)
    c = aero_coefficients(x, model="potts-crowther")
    for name in ("CL", "CD", "CM"):
        text = resources.files("frisbee_gym").joinpath("data", f"potts_crowther_{name}.txt").read_text()
        raw = np.loadtxt(text.splitlines(), comments="#")
        want = CubicSpline(raw[:, 0], raw[:, 1], bc_type="not-a-knot")(x)
        np.testing.assert_allclose(c[name], want, rtol=0, atol=1e-12)
    assert np.all(c["blend"] == 0.0)
    m = get_model("hummel-short")
    c = aero_coefficients(x, model=m)
    a0 = -m.CLo / m.CLa
    np.testing.assert_allclose(c["CL"], m.CLo + m.CLa * x, atol=1e-13)
    np.testing.assert_allclose(c["CD"], m.CDo + m.CDa * (x - a0) ** 2, atol=1e-13)
    np.testing.assert_allclose(c["CM"], m.CMo + m.CMa * x, atol=1e-13)


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_thesis_flights_never_leave_the_measured_range(model, f2302):
    """f2302 (S-1..S-3) and the common throw up to 3.0 s stay inside -10..30 deg, so the post-stall model
    never acts on them and they are the thesis's flights (the coefficients there are checked above)."""
    r = simulate(thesis_to_public(f2302), model=model, t_end=1.46, ground=False, dt_out=0.005, loads=True)
    assert ALPHA_LO < r.alpha.min() and r.alpha.max() < ALPHA_HI
    common = Release(speed=14.0, spin=50.0, pitch=11.0, roll=0.0, aoa=5.0, height=1.0)
    r = simulate(common, model=model, t_end=3.0, ground=False, dt_out=0.01)
    assert ALPHA_LO < r.alpha.min() and r.alpha.max() < ALPHA_HI


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_flat_fall_reaches_the_plates_terminal_speed(model):
    """Dropped flat from rest with no spin, the disc falls face-on (alpha = 90 deg) and reaches
    sqrt(2 m g / (rho A CD(90))) (to 0.5 %; the integrator does far better)."""
    y0 = release_state(Release(speed=0.0, spin=0.0, pitch=0.0, roll=0.0, aoa=0.0, height=400.0))
    r = simulate(y0, model=model, ground=False, t_end=25.0, loads=True)
    v_t = math.sqrt(2 * 0.175 * 9.7935 / (1.23 * 0.057 * CD90))
    assert -r.velocity[-1, 2] == pytest.approx(v_t, rel=0.005)
    assert r.alpha[-1] == pytest.approx(math.pi / 2, abs=1e-9)
    np.testing.assert_allclose(r.position[:, :2], 0.0, atol=1e-9)


@pytest.mark.parametrize("spin", [0.0, 40.0, -40.0])
def test_edge_on_drop_stays_finite(spin):
    """A disc dropped edge-on (rolled 90 deg): the air meets it along its plane, alpha = 0 at first; it
    must fly on, finite, and land."""
    y0 = release_state(Release(speed=0.0, spin=spin, pitch=0.0, roll=90.0, aoa=0.0, height=3.0))
    for method in ("dp5", "ark3"):
        r = simulate(y0, model="potts-crowther", method=method)
        assert r.landed and np.all(np.isfinite(r.state))


def _random_states(n: int, rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    y = np.zeros((n, 13))
    y[:, 2] = rng.uniform(0.5, 3.0, n)
    y[:, 3:6] = rng.normal(size=(n, 3)) * rng.uniform(0.0, 30.0, (n, 1)) / math.sqrt(3)
    y[:, 6:10] = q
    y[:, 10:13] = rng.normal(size=(n, 3)) * rng.uniform(0.0, 100.0, (n, 1)) / math.sqrt(3)
    return y


def test_fuzzed_releases_over_all_attitudes_stay_finite():
    """10^5 releases with random attitude (uniform on the rotations), velocity and angular velocity:
    every flight is finite and lands."""
    rng = np.random.default_rng(7)
    y0 = _random_states(100_000, rng)
    for model in ("potts-crowther", "hummel-long"):
        b = simulate_batch(y0, model=model, t_end=20.0, **FLIGHT_INTEGRATOR)  # the envs' setting
        assert np.all(np.isfinite(b.final_state)) and np.all(np.isfinite(b.range_m))
        assert np.all(b.landed)


def _mirror(y: np.ndarray) -> np.ndarray:
    """Reflection y -> -y: positions and velocities flip y; the attitude R -> M R M (quaternion
    (w, -x, y, -z)); angular velocity, a pseudo-vector, -> -M w, which flips the spin."""
    m = y.copy()
    m[..., [1, 4]] *= -1
    m[..., [7, 9]] *= -1
    m[..., [10, 12]] *= -1
    return m


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_mirror_symmetry(model):
    """spin -> -spin with y -> -y gives the mirrored flight (the equations have the symmetry; a sign
    error in a roll term, a side force or the frames breaks it), at random attitudes too."""
    rng = np.random.default_rng(3)
    y0 = _random_states(64, rng)
    y0[:, 3] += 12.0  # mostly flying downrange, any attitude
    t = np.linspace(0.0, 1.5, 31)
    a = simulate_batch(y0, model=model, t_end=1.5, ground=False, t_eval=t)
    b = simulate_batch(_mirror(y0), model=model, t_end=1.5, ground=False, t_eval=t)
    np.testing.assert_allclose(_mirror(a.states), b.states, atol=1e-6, rtol=1e-6)
    la = aero_loads(y0, model=model)
    lb = aero_loads(_mirror(y0), model=model)
    np.testing.assert_allclose(la["alpha"], lb["alpha"], atol=1e-14)
    np.testing.assert_allclose(la["spin_parameter"], -lb["spin_parameter"], atol=1e-14)


def test_bad_alpha_is_refused():
    with pytest.raises(ValueError, match="alpha"):
        aero_coefficients(np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match="alpha"):
        aero_coefficients(4.0)
