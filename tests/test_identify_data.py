"""Measured-flight files: validation (clear errors naming line and column), marker geometry, and the
model-free noise and outlier estimates."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frisbee_gym.identify.cli import main
from frisbee_gym.identify.data import DataError, flag_outliers, noise_sigma, read_flights

GOOD = "flight,t,x,y,z\n" + "".join(f"a,{0.01 * i:.2f},{0.1 * i},0,1\n" for i in range(10))


def _write(tmp_path, text, name="f.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_reads_com_tracks_with_missing_samples(tmp_path):
    text = GOOD + "b,0.0,0,0,1\n" + "".join(f"b,{0.01 * i:.2f},nan,nan,nan\n" for i in range(1, 3)) + "".join(
        f"b,{0.01 * i:.2f},{i},0,1\n" for i in range(3, 12))
    fs = read_flights(_write(tmp_path, text))
    assert fs.names == ["a", "b"]
    assert fs.n_samples == 10 + 10
    assert np.isnan(fs.flights[1].position[1]).all()


@pytest.mark.parametrize(
    "text, line, column",
    [
        ("flight,time,x,y,z\n", 1, None),  # unknown header
        (GOOD + "a,0.5,1,zz,1\n", 12, "y"),  # not a number
        (GOOD + "a,0.5,1,2\n", 12, "z"),  # missing field
        (GOOD + "a,0.05,1,1,1\n", 12, "t"),  # repeated time
        (GOOD + "a,0.5,inf,1,1\n", 12, "x"),  # infinite
        (GOOD + "a,nan,1,1,1\n", 12, "t"),  # NaN time
        (GOOD + "c,0.0,1,1,1\n", 12, "x"),  # a flight with too few samples
    ],
)
def test_malformed_files_name_line_and_column(tmp_path, text, line, column):
    with pytest.raises(DataError) as exc:
        read_flights(_write(tmp_path, text))
    assert exc.value.line == line
    assert exc.value.column == column
    assert f"line {line}" in str(exc.value)


def test_cli_malformed_file_exits_2_naming_the_place(tmp_path, capsys):
    p = _write(tmp_path, GOOD + "a,0.5,1,zz,1\n")
    assert main([str(p), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "line 12" in err and "'y'" in err


def test_cli_bad_option_exits_2(tmp_path):
    p = _write(tmp_path, GOOD)
    assert main([str(p), "--fit", "CXX", "--quiet"]) == 2
    assert main([str(p), "--effects", "telepathy", "--quiet"]) == 2


def test_cli_refuses_a_sensor_only_effect_on_tracks(tmp_path, capsys):
    # the wobble's damping is seen by an onboard gyro, not by a track of the centre of mass
    p = _write(tmp_path, GOOD)
    assert main([str(p), "--effects", "damping", "--quiet"]) == 2
    assert "'damping' is seen by sensor logs only" in capsys.readouterr().err


def test_marker_tracks_give_the_centre_of_mass_exactly(tmp_path):
    """Three markers on a circle, 120 deg apart, counter-clockwise from above, plane h above the COM:
    the COM and the normal follow from geometry alone, for any tilt."""
    rng = np.random.default_rng(3)
    h, rad = 0.015, 0.09
    rows = ["flight,t,marker,x,y,z"]
    coms, normals = [], []
    for i in range(12):
        t = 0.005 * i
        com = np.array([10 * t, -0.5 * t, 1.0 + 0.3 * t])
        tilt = rng.normal(0, 0.2, 2)
        n = np.array([math.sin(tilt[0]), math.sin(tilt[1]), 1.0])
        n /= np.linalg.norm(n)
        e1 = np.cross(n, [0.3, 1.0, 0.1])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        g = 0.7 * i  # the disc spins: the markers move round the circle
        for k, lab in enumerate(("m1", "m2", "m3")):
            a = g + 2 * math.pi * k / 3
            m = com + h * n + rad * (math.cos(a) * e1 + math.sin(a) * e2)
            rows.append(f"d,{t:.3f},{lab},{m[0]:.12f},{m[1]:.12f},{m[2]:.12f}")
        coms.append(com)
        normals.append(n)
    fs = read_flights(_write(tmp_path, "\n".join(rows) + "\n"), marker_height=h)
    assert fs.layout == "markers"
    np.testing.assert_allclose(fs.flights[0].position, np.array(coms), atol=1e-9)
    np.testing.assert_allclose(fs.flights[0].normal, np.array(normals), atol=1e-9)


def test_marker_flight_needs_three_markers(tmp_path):
    rows = ["flight,t,marker,x,y,z"] + [f"d,{0.01 * i},{k},{i},{k},1" for i in range(10) for k in (1, 2)]
    with pytest.raises(DataError, match="exactly three"):
        read_flights(_write(tmp_path, "\n".join(rows) + "\n"))


def _smooth_track(n=400, dt=0.005, sigma=0.002, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    p = np.stack([14 * t - 1.5 * t ** 2, 0.3 * t ** 2, 1 + 1.2 * t - 2 * t ** 2 + 0.1 * t ** 3], axis=1)
    return t, p + rng.normal(0, sigma, p.shape)


def test_noise_estimate_from_fourth_differences():
    from frisbee_gym.identify.data import Flight, FlightSet

    for sigma in (0.001, 0.004):
        t, p = _smooth_track(sigma=sigma)
        est = noise_sigma(FlightSet(flights=(Flight("a", t, p),)))
        # 1200 samples: the robust (MAD) estimate has a relative spread of about 3 %
        assert abs(est / sigma - 1) < 0.12


def test_noise_rms_estimate_with_heavy_tails():
    """Student-t noise (3 degrees of freedom, scaled to std s; kurtosis infinite, like video tracking's
    occasional jumps): the rms estimate finds s, the robust one a smaller scale. For Gaussian noise
    the two agree. A fit at the noise has the rms, so that is the yardstick for a fit's rms."""
    from frisbee_gym.identify.data import Flight, FlightSet

    rng = np.random.default_rng(3)
    s, n = 0.004, 20000
    t = np.arange(n) * 0.005
    smooth = np.stack([14 * t - 0.001 * t ** 2, 0.3 * t, 1 + 0.0 * t], axis=1)
    heavy = rng.standard_t(3, size=(n, 3)) * s / math.sqrt(3.0)  # var of t(3) is 3
    fs = FlightSet(flights=(Flight("a", t, smooth + heavy),))
    rms = noise_sigma(fs, robust=False)
    robust = noise_sigma(fs)
    # 60000 fourth differences of t(3) noise: the rms estimate converges slowly (infinite fourth moment);
    # 15 % covers the spread over seeds 0-9 (measured 0.96-1.03)
    assert abs(rms / s - 1) < 0.15
    assert robust < 0.85 * s  # measured 0.77-0.78 s on seeds 0-9
    gauss = FlightSet(flights=(Flight("b", t, smooth + rng.normal(0, s, (n, 3))),))
    assert abs(noise_sigma(gauss, robust=False) / noise_sigma(gauss) - 1) < 0.05


def test_outliers_flagged_exactly():
    from frisbee_gym.identify.data import Flight, FlightSet

    t, p = _smooth_track(seed=5)
    idx = [37, 38, 200, 350]  # two neighbours as well
    p[idx] += np.array([[0.3, 0, 0], [0, -0.2, 0], [0, 0, 0.05], [0.1, 0.1, 0.1]])
    fs = flag_outliers(FlightSet(flights=(Flight("a", t, p),)))
    assert sorted(np.nonzero(fs.outliers[0])[0].tolist()) == idx


def test_partial_rows_are_observed_coordinates(tmp_path):
    """A top view: x, y only, and a landing row x, y, 0. Each axis is observed on its own; the noise
    comes from the axes that are seen, a lone landing z adds nothing to it."""
    t, p = _smooth_track(n=200, sigma=0.003, seed=2)
    rows = ["flight,t,x,y,z"] + [f"a,{ti:.4f},{x:.6f},{y:.6f}," for ti, (x, y, _) in zip(t, p, strict=True)]
    rows[-1] = rows[-1] + "0"
    fs = read_flights(_write(tmp_path, "\n".join(rows) + "\n"))
    f = fs.flights[0]
    assert fs.n_samples == 200 and fs.n_coordinates == 2 * 200 + 1
    assert f.observed_axes[:, 2].sum() == 1 and f.position[-1, 2] == 0.0
    assert abs(noise_sigma(fs) / 0.003 - 1) < 0.12


def test_real_throws_read_with_their_landing_rows():
    """tests/data/shotshaper_throws.csv (SOURCE.md): two top-view drives, z only at the landing."""
    from pathlib import Path

    fs = flag_outliers(read_flights(Path(__file__).parent / "data" / "shotshaper_throws.csv"))
    assert fs.names == ["throw1", "throw6"]
    for f, x_land in zip(fs.flights, (89.77, 87.37), strict=True):
        assert np.all(np.isfinite(f.position[:, :2]))
        assert np.isfinite(f.position[:, 2]).sum() == 1 and f.position[-1, 2] == 0.0
        assert f.position[-1, 0] == x_land
    # throw6's repeated frames at the release (0.300, 0.400, 0.500 s lie one frame ahead) are flagged
    assert np.allclose(fs.flights[1].t[fs.outliers[1]], [0.3, 0.4, 0.5])
    assert not fs.outliers[0].any()
    assert 0.01 < noise_sigma(fs, fs.outliers) < 0.03  # positions rounded to 1 cm, video tracking


def test_disc_and_prior_options():
    from frisbee_gym.identify.priors import parse_disc, parse_priors

    d = parse_disc("mass=0.175,diameter=0.211,Ia=1.306e-3,Id=6.57e-4")
    assert abs(d.diameter - 0.211) < 1e-12 and d.Ia == 1.306e-3
    pr = parse_priors("hummel-long:0.5", "height=1.5:0.3,spin=130:30")
    assert pr.coefficients["CLa"] == (1.9124, 0.5 * 1.9124) and pr.release["spin"] == (130.0, 30.0)
    for bad in ("mass=-1", "diameter=0.2,area=0.03", "colour=red", "mass"):
        with pytest.raises(ValueError):
            parse_disc(bad)
    for bad in (("nosuch", None), ("hummel-long:x", None), (None, "height=1.5"), (None, "speed=1:1"),
                (None, "height=1.5:0")):
        with pytest.raises(ValueError):
            parse_priors(*bad)


def test_cli_bad_disc_or_prior_exits_2(tmp_path):
    p = _write(tmp_path, GOOD)
    assert main([str(p), "--disc", "mass=0", "--quiet"]) == 2
    assert main([str(p), "--prior-release", "height=x:1", "--quiet"]) == 2
    assert main([str(p), "--holdout-window", "-1", "--quiet"]) == 2
