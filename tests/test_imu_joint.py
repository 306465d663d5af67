"""The joint fit of several sensor logs (``identify.imujoint``): shared coefficients and board, each throw its
own release, checked where the truth is planted."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frisbee_gym.identify.imu import ImuMount, LogTiming, predict_rows, synthetic_sensor_log
from frisbee_gym.identify.imujoint import fit_sensor_flights, release_table
from frisbee_gym.identify.sensorlog import FLATBALL_INS
from frisbee_gym.physics import get_model, param_matrix, release_states

NOISE = np.array([0.0018] * 3 + [0.0012] * 3 + [0.3])  # the real logs' rest noise (docs/identify.md)
MOUNT = ImuMount(offset=(0.0195, 0.0068, 0.0), azimuth=0.3)
RELEASES = [(10.0, -58.0, 8.0, 5.0, 3.0, 1.2), (11.0, -62.0, 6.0, -4.0, 2.0, 1.0)]
HUMMEL = get_model("hummel-long")
#: planted far from Hummel's long-flight values: twice the spin-down (the logs show 2.0-2.2 x) and a third
#: less lift at zero angle of attack
PLANTED = HUMMEL.replace(CNr=2 * HUMMEL.CNr, CLo=0.22)
PERIOD = 0.0131


def _log():
    return synthetic_sensor_log(RELEASES, mount=MOUNT, spec=FLATBALL_INS, sample_period=PERIOD, noise=NOISE,
                                model=PLANTED, imu_delay=0.5 / FLATBALL_INS.imu_rate_hz, seed=3)


def _truth(k: int) -> dict[str, float]:
    t = dict(zip(("speed", "spin", "pitch", "roll", "aoa", "height"), RELEASES[k], strict=True))
    # the fit's board: radius and offset direction in the board's axes, the board turned by the phase
    t.update(wobble_x=0.0, wobble_y=0.0, r=math.hypot(0.0195, 0.0068), direction=math.atan2(0.0068, 0.0195) - 0.3,
             tilt_x=0.0, tilt_y=0.0, phase=0.3, p0=94940.0, period=PERIOD, CNr=PLANTED.CNr, CLo=PLANTED.CLo)
    return t


def test_the_joint_fit_recovers_shared_coefficients_and_board_within_3_std():
    # each flight starts in its basin (as from its own fit), the shared coefficients 5 % off, the board 0.2 %;
    # the joint fit must bring both flights to the noise with one CNr, one CLo and one board
    starts = []
    for k in range(len(RELEASES)):
        t = _truth(k)
        starts.append({**t, "speed": t["speed"] * 1.002, "pitch": t["pitch"] + 0.1, "height": t["height"] + 0.02,
                       "period": PERIOD * 1.0002, "phase": 0.31, "r": t["r"] * 1.002, "CNr": PLANTED.CNr * 1.05,
                       "CLo": PLANTED.CLo * 0.95})
    fit = fit_sensor_flights(_log().flights, spec=FLATBALL_INS, starts=starts, coefficients=("CNr", "CLo"),
                             max_nfev=100, horizon_rows=())
    assert fit.chi2.sum() / fit.dof == pytest.approx(1.0, abs=0.4)  # the whitened residual is the noise
    truth = _truth(0)
    for name, v, s in zip(fit.shared_names, fit.shared, fit.shared_std, strict=True):
        assert abs(v - truth[name]) < 3 * s, name
    for k, flight in enumerate(fit.flights):
        got, std, t = fit.values(flight), fit.std(flight), _truth(k)
        for name in fit.own_names:
            assert abs(got[name] - t[name]) < 3 * std[name], (flight, name)
    # one CNr for both flights, determined to about 1e-4 of itself (measured: std 0.98e-4 x |CNr|)
    assert fit.shared_std[fit.shared_names.index("CNr")] < 2e-4 * abs(PLANTED.CNr)
    table = release_table(fit)
    assert set(table) == {"s1", "s2"}
    assert table["s2"]["release"]["speed"] == pytest.approx(11.0, abs=3 * table["s2"]["release_std"]["speed"])


def test_bad_starts_are_named():
    flights = _log().flights
    with pytest.raises(ValueError, match="2 flights but 1 starts"):
        fit_sensor_flights(flights, spec=FLATBALL_INS, starts=[_truth(0)])
    partial = {k: v for k, v in _truth(1).items() if k != "p0"}
    with pytest.raises(ValueError, match="flight 's2' lacks p0"):
        fit_sensor_flights(flights, spec=FLATBALL_INS, starts=[_truth(0), partial])
    with pytest.raises(ValueError, match="at least one flight"):
        fit_sensor_flights([], spec=FLATBALL_INS, starts=[])


def test_a_row_does_not_depend_on_how_many_rows_are_predicted():
    # the last row interpolates the IMU between two samples, as every other row does (it once held the sample
    # before it when it was the last row asked for: 0.04 m/s^2 and 0.07 rad/s off at the impact row)
    y0 = release_states(*np.array(RELEASES[0]))[0]
    tim = LogTiming(sample_period=PERIOD, release_row=5, imu_delay=0.5 / FLATBALL_INS.imu_rate_hz)
    kw = dict(timing=tim, mount=MOUNT, spec=FLATBALL_INS, model=PLANTED, params=param_matrix(PLANTED), p0=94940.0)
    long = predict_rows(y0, 141, **kw)
    for n in (60, 101, 140):
        np.testing.assert_allclose(predict_rows(y0, n, **kw)[5:], long[5:n], rtol=0, atol=1e-9)


def test_priors_make_it_a_map_fit_and_say_what_the_logs_determine():
    # Hummel-like priors of a stated width: CLo's prior centred 0.03 off the planted value with std 0.05. The
    # logs determine CLo to 2e-4, so the MAP estimate stays at the data's value and its posterior std is a
    # few thousandths of the prior's; a prior on a parameter they barely see (the release height: the
    # landing term fixes it to about 0.1 m) keeps a ratio near the data's share
    starts = [{**_truth(k), "CNr": PLANTED.CNr * 1.02, "CLo": PLANTED.CLo * 0.98} for k in range(len(RELEASES))]
    priors = {"CLo": (PLANTED.CLo + 0.03, 0.05), "height": (1.1, 1.0)}
    fit = fit_sensor_flights(_log().flights, spec=FLATBALL_INS, starts=starts, coefficients=("CNr", "CLo"),
                             max_nfev=60, horizon_rows=(), priors=priors)
    clo = fit.shared[fit.shared_names.index("CLo")]
    assert clo == pytest.approx(PLANTED.CLo, abs=3 * fit.shared_std[fit.shared_names.index("CLo")] + 1e-3)
    assert fit.prior_ratio["CLo"] < 0.05
    assert set(fit.prior_ratio) == {"CLo", "s1:height", "s2:height"}
    assert all(0 < fit.prior_ratio[f"{f}:height"] < 1 for f in ("s1", "s2"))
    with pytest.raises(ValueError, match="prior CLo"):
        fit_sensor_flights(_log().flights, spec=FLATBALL_INS, starts=starts, coefficients=("CLo",),
                           priors={"CLo": (0.2, 0.0)})
