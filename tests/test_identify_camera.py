"""The camera measurement model (identify/camera.py): a drone's top view records a disc at height z
where the ray from the camera through it meets the ground. Checked by geometry (the seen point is on
that ray, on the ground), and by a synthetic top view seen through a known camera: declared, the fit
is at the noise and the release height becomes visible; undeclared, the fit is far from the data."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from frisbee_gym.identify.camera import Camera, parse_camera
from frisbee_gym.identify.cli import main
from frisbee_gym.identify.data import flag_outliers, write_flights
from frisbee_gym.identify.fit import fit_flights
from frisbee_gym.identify.synth import THESIS_LIKE, make_flights, top_view

NOISE = 0.002
CAMERA = Camera(height=25.0, x=6.0, y=3.0)  # low and close: parallax of 0.2-1 m on a 1-3 m high flight


def test_the_seen_point_is_where_the_camera_ray_meets_the_ground():
    rng = np.random.default_rng(0)
    p = np.column_stack([rng.uniform(-40, 40, 200), rng.uniform(-40, 40, 200), rng.uniform(0, 20, 200)])
    s = CAMERA.seen(p)
    eye = np.array([CAMERA.x, CAMERA.y, CAMERA.height])
    ground = np.column_stack([s[:, :2], np.zeros(len(s))])
    # collinear: camera, disc and seen ground point
    assert np.abs(np.cross(p - eye, ground - eye)).max() < 1e-9 * np.abs(ground - eye).max() ** 2
    assert np.array_equal(s[:, 2], p[:, 2])  # z passes through
    # on the ground nothing moves; below the camera nothing moves; above the camera nothing is seen
    flat = p.copy()
    flat[:, 2] = 0.0
    assert np.allclose(CAMERA.seen(flat), flat, atol=1e-12)
    below = np.array([[CAMERA.x, CAMERA.y, 7.0]])
    assert np.allclose(CAMERA.seen(below), below)
    assert np.all(np.isnan(CAMERA.seen(np.array([[0.0, 0.0, 30.0]]))[0, :2]))
    # the docstring's figure: 110 m up, 10 m high, 45 m out -> 4.5 m further out
    far = Camera(height=110.0).seen(np.array([[45.0, 0.0, 10.0]]))
    assert far[0, 0] == pytest.approx(49.5)


@pytest.mark.parametrize("spec, words", [
    ("height=-5", "above the ground"), ("x=3", "height=H"), ("h=3", "one of height, x, y"),
    ("height=abc", "not a number"), ("height=10,height=20", "twice"), ("height=nan", "finite"),
])
def test_bad_camera_specs_name_the_problem(spec, words):
    with pytest.raises(ValueError, match=words):
        parse_camera(spec)


def test_camera_spec_parses():
    assert parse_camera(None) is None and parse_camera(" ") is None
    assert parse_camera("height=110,x=76,y=4") == Camera(height=110.0, x=76.0, y=4.0)
    assert parse_camera("height=50") == Camera(height=50.0)


def _seen_top_view(seed: int):
    data, truth = make_flights(THESIS_LIKE[:2], noise_m=NOISE, seed=seed, rate_hz=50, t_max=2.0)
    return flag_outliers(top_view(data, camera=CAMERA)), truth


def test_a_declared_camera_fits_at_the_noise_and_shows_the_height():
    """Initial conditions fitted, coefficients at the truth. With the camera declared, the rms is the
    horizontal noise (sqrt(2) x 2 mm) and the release height is recovered within 3 of its std, which
    is 2 cm: parallax grows with height, so the camera's view shows it. An orthographic top view of the
    same flights leaves the height 4 x or more less certain (measured 0.09-1.5 m on seeds 4-6), and
    the camera's data fitted as if orthographic stay far from the noise (121-133 mm on seeds 4-6)."""
    data, truth = _seen_top_view(4)
    res = fit_flights(data, "hummel-long", fit=(), noise_m=NOISE)
    assert res.rms_m < 1.2 * math.sqrt(2) * NOISE
    height, std = -res.initial_thesis[:, 2], res.initial_std[:, 2]
    assert np.all(np.abs(height - truth.initial[:, 2]) < 3 * std), (height, std, truth.initial[:, 2])
    assert np.all(std < 0.05)
    blind = fit_flights(replace(data, camera=None), "hummel-long", fit=(), noise_m=NOISE)
    assert blind.rms_m > 5 * math.sqrt(2) * NOISE
    ortho_data, _ = make_flights(THESIS_LIKE[:2], noise_m=NOISE, seed=4, rate_hz=50, t_max=2.0)
    ortho = fit_flights(flag_outliers(top_view(ortho_data)), "hummel-long", fit=(), noise_m=NOISE)
    assert np.all(ortho.initial_std[:, 2] > 4 * std)


def test_cli_camera_option_reaches_the_report(tmp_path):
    data, _ = _seen_top_view(5)
    csv = tmp_path / "top.csv"
    write_flights(csv, data.names, [f.t for f in data.flights], [f.position for f in data.flights])
    rep_path = tmp_path / "r.json"
    args = [str(csv), "--quiet", "--fit", "none", "--effects", "none", "--report", str(rep_path)]
    assert main(args + ["--camera", "height=25,x=6,y=3"]) == 0
    rep = json.loads(rep_path.read_text())
    assert rep["camera"] == {"height": 25.0, "x": 6.0, "y": 3.0}
    assert rep["rms_over_noise_level"] < 1.25
    assert main(args + ["--camera", "height=0"]) == 2
    full, _ = make_flights(THESIS_LIKE[:1], noise_m=NOISE, seed=5, rate_hz=50, t_max=1.0)  # x, y and z
    write_flights(csv, full.names, [f.t for f in full.flights], [f.position for f in full.flights])
    assert main(args + ["--camera", "height=25"]) == 2  # a camera's top view has no z before the landing


def test_a_declared_camera_creates_no_effect():
    """The loop on a top view through a drone 60 m up over (12, 0) m, nothing planted, the camera
    declared, the top-view release priors of tests/test_identify_loop.py: nothing is added, the rms is
    the horizontal noise, and all 10 coefficients come back within 3 std of the truth (measured: within
    1.7 std, 2.73 mm). Undeclared, the same data make the loop add `shear` and a generic residual
    (4.32 -> 2.80 mm, a 1.5 m/s tailwind that is not there; docs/identify.md)."""
    from frisbee_gym.identify.priors import parse_priors
    from frisbee_gym.identify.select import identify
    from frisbee_gym.identify.synth import truth_coefficients

    data, truth = make_flights(THESIS_LIKE[:2], noise_m=NOISE, seed=11, n_outliers=2, rate_hz=50, t_max=2.0)
    seen = top_view(data, camera=Camera(height=60.0, x=12.0, y=0.0))
    idn = identify(seen, "hummel-long", priors=parse_priors(None, "height=1.0:0.1,vz=1.5:0.5,spin=50:15"))
    assert idn.effects_added == []
    assert idn.after.rms_m < 1.15 * math.sqrt(2) * NOISE
    for k, v in truth_coefficients(truth).items():
        assert abs(idn.after.coefficients[k] - v) < 3 * idn.after.coefficient_std[k], k
