"""A uniform wind is a change of frame (``identify.imuloop.shift_to_wind``, ``air_frame_start``): an onboard IMU
sees the motion relative to the air only, so a still-air flight and the same flight relative to the air in an
updraft give the same IMU rows, and what tells them apart is the barometer (and the landing). Checked on the
synthetic updraft logs of test_imu_loop, where the truth is planted."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest

from frisbee_gym.identify import imuloop
from frisbee_gym.identify.imufit import FlightResidual
from frisbee_gym.identify.sensorlog import FLATBALL_INS
from frisbee_gym.physics import Air
from tests.test_imu_joint import _truth
from tests.test_imu_loop import UPDRAFT, _logs
from tests.test_imu_robust import perturbed

WIND = ("wind_x", "wind_y", "wind_z")
COLUMNS = ("CNr", "CLo") + WIND


@pytest.fixture(scope="module")
def flights():
    return _logs(UPDRAFT).flights


def _planted(k: int) -> dict[str, float]:
    return {**_truth(k), "wind_x": 0.0, "wind_y": 0.0, "wind_z": UPDRAFT}


def test_the_imu_does_not_see_a_uniform_wind(flights):
    # the planted flight in its updraft against the same flight relative to the air, in still air: the two
    # formulations (the flight core's v - w against a release shifted by -w) give the same IMU rows to the
    # integrator's tolerance, while the barometer reads the updraft's climb, rho g w per second. The check of
    # the pressure takes the barometer without its IIR (coefficient 0), so that the readings are p0 - rho g z
    air = Air()
    spec = replace(FLATBALL_INS, baro_iir=0)
    fr = FlightResidual(flights[0], spec=spec, coefficients=COLUMNS)
    truth = _planted(0)
    t_land = imuloop.landing(fr, truth)[0]
    still = {**imuloop.shift_to_wind(truth, -UPDRAFT, flight_time_s=t_land, air=air), "wind_z": 0.0}
    assert imuloop.landing(fr, still)[0] == pytest.approx(t_land, abs=1e-6)
    a, b = fr.predict(truth)[0][fr.r0:], fr.predict(still)[0][fr.r0:]
    scale = np.nanmax(np.abs(a[:, :6]))
    assert np.nanmax(np.abs(a[:, :6] - b[:, :6])) < 1e-6 * scale
    # the same pressure at the release, then a climb of rho g w per second (readings held 8 rows: a staircase
    # whose slope is the ramp's)
    t = np.arange(len(a)) * truth["period"]
    ok = np.isfinite(a[:, 6])
    slope = np.polyfit(t[ok], a[ok, 6] - b[ok, 6], 1)[0]
    assert slope == pytest.approx(-air.density * air.gravity * UPDRAFT, rel=0.02)
    assert abs(a[0, 6] - b[0, 6]) < 1e-6


def test_the_wind_start_finds_the_planted_updraft_from_the_still_air_flight(flights):
    # from the flight relative to the air (what a still-air fit whose IMU rows are at the noise has), the
    # start's parabola in the vertical wind lands on the planted updraft, within what one throw's barometer
    # determines (its chi^2 rises by 1 at about 0.02 m/s: test_imu_loop's fit gives 0.499 +- 0.018)
    st = imuloop._Settings(spec=FLATBALL_INS, model="hummel-long", disc=None, air=None, max_nfev=10, window_s=0.5,
                           log=None)
    m = imuloop._Model(("CNr", "CLo"), (imuloop.candidates()["wind"],))
    air = Air()
    for k, f in enumerate(flights):
        fr = FlightResidual(f, spec=FLATBALL_INS, coefficients=COLUMNS)
        truth = _planted(k)
        t_land = imuloop.landing(fr, truth)[0]
        still = {**imuloop.shift_to_wind(truth, -UPDRAFT, flight_time_s=t_land, air=air), "wind_z": 0.0}
        start = imuloop.air_frame_start(st, f, m, {n: v for n, v in still.items() if n not in WIND})
        assert start["wind_z"] == pytest.approx(UPDRAFT, abs=0.05), f.name
        assert start["height"] == pytest.approx(truth["height"], abs=0.05 * t_land)
        assert math.hypot(start["speed"] - truth["speed"], start["aoa"] - truth["aoa"]) < 0.1


def test_a_log_whose_held_pressure_rows_differ_is_warned_of(flights):
    # perturbing every row apart (as issue 19's first checks did) makes each row a reading of its own, and
    # the sensor model warns of it; a log perturbed reading by reading (tests/test_imu_robust.py) is not
    rng = np.random.default_rng(0)
    f = flights[0]
    rowwise = replace(f, data=f.data * (1.0 + 1e-9 * rng.standard_normal(f.data.shape)))
    with pytest.warns(UserWarning, match="reads its barometer every 8 rows"):
        FlightResidual(rowwise, spec=FLATBALL_INS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FlightResidual(perturbed(f, rng), spec=FLATBALL_INS)
