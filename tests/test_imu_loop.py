"""The identification loop on sensor logs (``identify.imuloop``): an undeclared effect planted in synthetic
logs is named, judged on throws the fit has not seen, and nothing is added where nothing was planted.

The logs are test_imu_joint's two synthetic backhands (CNr = 2 x Hummel's, CLo = 0.22, the real logs' rest
noise), flown through still air (the control) or through an updraft of 0.5 m/s (a thermal: the disc sinks
0.5 m/s slower against the ground, so the barometer and the landing row see it). Each throw starts from its
own fit (``imucli.log_starts``, what ``frisbee-gym identify`` runs), which sees the flight relative to the
air. A horizontal wind is not planted: in the air's frame the flight is the same, and neither the IMU nor
the barometer sees the ground speed (docs/identify.md, "Instrumented disc").
"""

from __future__ import annotations

import pytest

from frisbee_gym.identify.imu import synthetic_sensor_log
from frisbee_gym.identify.imucli import log_starts
from frisbee_gym.identify.imuloop import LOFO_MARGIN, identify_sensor_logs
from frisbee_gym.identify.select import TIE_MARGIN
from frisbee_gym.identify.sensorlog import FLATBALL_INS
from frisbee_gym.physics import Air
from tests.test_imu_joint import MOUNT, NOISE, PERIOD, PLANTED, RELEASES, _truth

UPDRAFT = 0.5  # m/s
#: From the planted releases over the ground (these tests' starts until 2026-12-25) the declared fit's basin
#: differed from host to host (chi^2/dof 1.776 where they were written, 1.579e4 on an AVX-512 EPYC); from
#: the throws' own fits it is 1.776 on every variant tried (tests/test_imu_robust.py).


def _logs(wind_z: float):
    return synthetic_sensor_log(RELEASES, mount=MOUNT, spec=FLATBALL_INS, sample_period=PERIOD, noise=NOISE,
                                model=PLANTED, imu_delay=0.5 / FLATBALL_INS.imu_rate_hz, seed=3,
                                air=Air(wind=(0.0, 0.0, wind_z)))


def _starts():
    out = []
    for k in range(len(RELEASES)):
        t = _truth(k)
        out.append({**t, "speed": t["speed"] * 1.002, "pitch": t["pitch"] + 0.1, "height": t["height"] + 0.02,
                    "period": PERIOD * 1.0002, "phase": 0.31, "r": t["r"] * 1.002, "CNr": PLANTED.CNr * 1.05,
                    "CLo": PLANTED.CLo * 0.95})
    return out


def _loop(wind_z: float):
    flights = _logs(wind_z).flights
    # one process: the test workers already use the cores (the starts do not depend on it, test_imu_starts)
    starts = log_starts(flights, FLATBALL_INS, coefficients=("CNr", "CLo"), model="hummel-long", disc=None,
                        air=None, workers=1)
    return identify_sensor_logs(flights, spec=FLATBALL_INS, starts=starts, coefficients=("CNr", "CLo"),
                                max_nfev=100)


@pytest.fixture(scope="module")
def updraft():
    return _loop(UPDRAFT)


def test_an_undeclared_updraft_is_named_and_predicts_the_throws_left_out(updraft):
    idn = updraft
    assert idn.effects_added == ["wind"]
    first = idn.rounds[0]
    assert first.leader == "wind" and first.added
    # the EBIC drop is far beyond the tie margin (measured +690 as read, +691 and +693 perturbed by 1e-9,
    # against 6), and the other candidates lose (shear -30, spin_lift -15, magnus -7)
    assert first.drops["wind"] > 100
    assert all(d < 0 for n, d in first.drops.items() if n != "wind")
    # leave-one-flight-out decides beside the EBIC: each throw predicted from its first 0.5 s by a model
    # fitted on the other alone, the held-out rows' chi^2 summed over both (measured 1.46e8 -> 6.46e7)
    assert first.lofo_after < (1.0 - LOFO_MARGIN) * first.lofo_before
    # a second round adds nothing: the rest is noise
    assert not idn.rounds[1].added
    assert idn.after.chi2.sum() / idn.after.dof < idn.before.chi2.sum() / idn.before.dof


def test_the_fitted_updraft_is_the_planted_one(updraft):
    # the updraft is determined where its throw's fit is in the truth's basin (s2: 0.498 +- 0.018 m/s as read)
    fit = updraft.after
    s2 = fit.values("s2")["wind_z"], fit.std("s2")["wind_z"]
    assert abs(s2[0] - UPDRAFT) < 3 * s2[1]


def test_the_report_says_what_the_logs_cannot_determine(updraft):
    from frisbee_gym.identify.imureport import sensor_report

    rep = sensor_report(updraft, _logs(UPDRAFT).flights, model="hummel-long")
    # a horizontal wind leaves the flight in the air's frame unchanged: no onboard sensor sees it
    assert {"wind_x", "wind_y"} <= set(rep["undetermined"]["wind"])
    assert "wind_z" not in rep["undetermined"]["wind"]
    for name in ("s1", "s2"):
        rec = rep["flights"][name]
        assert set(rec["release"]) == {"speed", "spin", "pitch", "roll", "aoa", "height"}
        assert set(rec["release_std"]) == set(rec["release"])
        # the fitted flight lands where the log shows the impact (the landing term: half a row, 6.5 ms)
        assert rec["flight_time_s"] == pytest.approx(rec["flight_time_log_s"], abs=0.02)
        assert set(rep["rms_before"][name]) == {"ax", "ay", "az", "gx", "gy", "gz", "p"}
    assert set(rep["coefficients"]) == {"CNr", "CLo"}
    assert rep["coefficients"]["CLo"]["hummel-long"] == pytest.approx(0.3331)


def test_nothing_is_added_on_the_control_set():
    idn = _loop(0.0)
    assert idn.effects_added == []
    assert idn.rounds[0].leader is None
    assert max(idn.rounds[0].drops.values()) < TIE_MARGIN
    assert idn.after is idn.before
    # the declared model is the truth here: a throw left out, its release fitted on its first 0.5 s (the
    # ground's pressure from its rest rows), lands within 0.02 s of its log's impact (measured 3 and 7 ms;
    # half a row is 6.5 ms)
    for h in idn.held_out_before:
        assert h.flight_time_s == pytest.approx(h.flight_time_log_s, abs=0.02), h.flight


def test_bad_arguments_are_named():
    flights = _logs(0.0).flights
    with pytest.raises(ValueError, match="unknown effect 'residual'"):
        identify_sensor_logs(flights, spec=FLATBALL_INS, starts=_starts(), effects=("residual",))
    with pytest.raises(ValueError, match="window_s must be positive"):
        identify_sensor_logs(flights, spec=FLATBALL_INS, starts=_starts(), window_s=0.0)


def test_identify_runs_on_a_sensor_log_from_the_log_alone(tmp_path):
    # the command line on a converted log: the throw's start from its log alone (imufit.guess_start, then its
    # own fit), the declared model, and a held-out throw predicted from its first 0.5 s. The logs are flown
    # with Hummel's coefficients, which the command then holds (--fit none), so the fit is the release's
    # and the board's only
    import json
    from dataclasses import replace

    from frisbee_gym.identify.cli import main
    from frisbee_gym.identify.sensorlog import write_sensor_log

    log = synthetic_sensor_log(RELEASES, mount=MOUNT, spec=FLATBALL_INS, sample_period=PERIOD, noise=NOISE,
                               model="hummel-long", imu_delay=0.5 / FLATBALL_INS.imu_rate_hz, seed=4)
    write_sensor_log(tmp_path / "fit.csv", replace(log, flights=log.flights[:1]))
    write_sensor_log(tmp_path / "held.csv", replace(log, flights=log.flights[1:]))
    out = tmp_path / "r.json"
    argv = [str(tmp_path / "fit.csv"), "--fit", "none", "--effects", "none", "--holdout", str(tmp_path / "held.csv"),
            "--report", str(out), "--quiet"]
    assert main(argv) == 0
    rep = json.loads(out.read_text())
    assert rep["kind"] == "sensor-log" and rep["effects_added"] == [] and rep["fitted"] == []
    assert rep["chi2_dof_after"] < 1.5  # the fit from the log alone reaches the noise
    rel = rep["flights"]["s1"]["release"]
    assert rel["speed"] == pytest.approx(RELEASES[0][0], abs=0.1)
    h = rep["holdout"]["s2"]
    assert set(h) >= {"rms_before", "rms_after", "flight_time_error_before_s", "flight_time_error_after_s"}
    assert set(h["rms_before"]) == {"ax", "ay", "az", "gx", "gy", "gz", "p"}
    # the model is the truth here, so what is left of the held-out error is the window's: its five barometer
    # readings at 0.15 Pa fix the height to a few cm against the ground's pressure from the rest rows
    # (measured: 0.024 s; with p0 free, 0.97 s: a barometer sees only changes of height)
    assert abs(h["flight_time_error_before_s"]) < 0.1
    assert all(h["rms_before"][c] < 3 * n for c, n in zip(("ax", "ay", "az", "gx", "gy", "gz", "p"), NOISE,
                                                             strict=True))


def test_identify_names_a_bad_sensor_log(tmp_path, capsys):
    from frisbee_gym.identify.cli import main

    bad = tmp_path / "bad.csv"
    bad.write_text("# frisbee-gym sensor log 1\nflight,t,ax,ay,az,gx,gy,gz,p\ns1,,1,2,x,4,5,6,7\n")
    assert main([str(bad), "--quiet"]) == 2
    assert "line 3, column 'az'" in capsys.readouterr().err
    nosensor = tmp_path / "nosensor.csv"
    nosensor.write_text("# frisbee-gym sensor log 1\nflight,t,ax,ay,az,gx,gy,gz,p\ns1,,1,2,3,4,5,6,7\n")
    assert main([str(nosensor), "--quiet"]) == 2
    assert "declares no sensor" in capsys.readouterr().err
    assert main([str(nosensor), "--effects", "residual", "--quiet"]) == 2
    assert "'residual' is not fitted on sensor logs" in capsys.readouterr().err
