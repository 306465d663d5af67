"""The onboard IMU and barometer's measurement model, tested by physics: free fall, rest, Euler's equations
against finite differences, hydrostatics, the filters' closed forms, saturation; synthetic logs that give
back their planted offset and period; the real logs' rest against the model's signs."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from frisbee_gym.identify.imu import (
    ImuMount,
    LogTiming,
    angular_acceleration,
    angular_rate,
    at_rest,
    barometer,
    lowpass,
    lowpass_gain,
    noise_correlation,
    predict_rows,
    rest_noise,
    specific_force,
    synthetic_sensor_log,
)
from frisbee_gym.identify.imufit import fit_sensor_flight
from frisbee_gym.identify.sensorlog import FLATBALL_INS, convert_flatball_ins
from frisbee_gym.physics import PARAM_INDEX, Air, Disc, aero_loads, param_matrix, release_states, simulate_batch
from frisbee_gym.physics.frames import pose_to_state, rot_x, rot_y

DATA = Path(__file__).parent / "data" / "flatball-ins"
MOUNT = ImuMount(offset=(0.0195, 0.0068, 0.004), azimuth=0.3)  # about the real board: 20.6 mm off the axis
NOISE = np.array([0.0018] * 3 + [0.0012] * 3 + [0.3])  # the real logs' rest noise (docs/identify.md)


def _fly(release, t, *, air=None):
    y0 = release_states(*np.array(release, dtype=float)[:, None])
    P = param_matrix("hummel-long", Disc(), air or Air())
    if air is not None and air.density == 0:  # the thesis's code form of the spin-down moment, CNr x omega
        P[:, PARAM_INDEX["CNr"]] = 0.0  # (App. B), does not vanish with the air: a vacuum without it
    res = simulate_batch(y0, model="hummel-long", params=P, t_eval=t, t_end=float(t[-1]) + 1e-6, ground=False,
                         rtol=1e-11, atol=1e-11)
    return res.states[0], P


def test_spinning_in_free_fall_reads_only_the_centripetal_term():
    # vacuum: no aerodynamic force or moment; a spin about the symmetry axis stays (torque-free top)
    t = np.linspace(0.0, 0.5, 51)
    states, P = _fly((12.0, 55.0, 10.0, 20.0, 4.0, 30.0), t, air=Air(density=0.0))
    loads = aero_loads(states, params=P, model="hummel-long")
    assert np.abs(loads["force_world"]).max() == 0.0 and np.abs(loads["moment_world"]).max() == 0.0
    wdot = angular_acceleration(states, loads["moment_world"], Disc())
    f = specific_force(states, loads["force_world"], wdot, MOUNT, Disc().mass)
    # closed form: omega^2 r towards the axis, in body axes (-w^2 rx, -w^2 ry, 0), seen in the sensor's axes
    r = np.array(MOUNT.offset)
    expected = (-55.0 ** 2 * np.array([r[0], r[1], 0.0])) @ MOUNT.rotation
    np.testing.assert_allclose(f, np.tile(expected, (len(t), 1)), atol=1e-6)
    assert np.linalg.norm(expected) == pytest.approx(55.0 ** 2 * math.hypot(r[0], r[1]), rel=1e-12)
    # the gyro: the spin on the sensor z, which points to the disc's bottom (clockwise from above > 0)
    np.testing.assert_allclose(angular_rate(states, MOUNT), np.tile([0.0, 0.0, 55.0], (len(t), 1)), atol=1e-8)


@pytest.mark.parametrize("z_up, roll, pitch", [(-1, 0.0, 0.0), (1, 0.0, 0.0), (-1, 0.4, -0.2), (1, -1.0, 0.7)])
def test_a_disc_at_rest_reads_one_g_along_its_up_axis(z_up, roll, pitch):
    mount = ImuMount(offset=MOUNT.offset, azimuth=1.1, z_up=z_up)
    R = rot_x(roll) @ rot_y(pitch)
    s = pose_to_state(np.array([0.0, 0.0, 0.0]), np.zeros(3), R, np.zeros(3))[None]
    g, m = 9.7935, 0.175
    f = specific_force(s, np.array([[0.0, 0.0, m * g]]), np.zeros((1, 3)), mount, m)[0]  # the ground's push
    assert np.linalg.norm(f) == pytest.approx(g, rel=1e-12)
    up_in_sensor = (R.T @ np.array([0.0, 0.0, 1.0])) @ mount.rotation  # world up, sensor axes
    np.testing.assert_allclose(f, g * up_in_sensor, atol=1e-12)
    if roll == pitch == 0.0:  # level: 1 g on z, negative for a board mounted upside down
        np.testing.assert_allclose(f, [0.0, 0.0, z_up * g], atol=1e-12)
        np.testing.assert_allclose(at_rest(mount, gravity=g)[:3], f, atol=1e-12)


def test_the_real_boards_read_as_the_model_says_at_rest():
    # after the backhand (right side up) and the hammer (it lands upside down) the disc lies still
    for name, upside_down in (("2025-08-31-001-rb", False), ("2025-08-31-005-rh", True)):
        rn = rest_noise(convert_flatball_ins(DATA / f"{name}.csv"))
        model = at_rest(ImuMount(z_up=FLATBALL_INS.sensor_z_up), gravity=9.80665, upside_down=upside_down)
        assert np.sign(rn.mean[2]) == np.sign(model[2])
        assert rn.mean[2] == pytest.approx(model[2], rel=0.04)  # within the board's 0.03 g offset
        assert np.linalg.norm(rn.mean[3:6]) < math.radians(0.5)  # the gyro at rest: its bias only


def test_euler_equations_match_finite_differences_of_the_flight():
    # two formulations of omegadot: the model's moment through Euler's equations, and the integrated
    # flight's omega differenced (central, h = 1e-4 s, error ~ h^2 |omega'''| ~ 1e-5 rad/s^2 x 1e3)
    h = 1e-4
    tc = np.linspace(0.05, 1.5, 9)
    t = np.sort(np.concatenate([tc - h, tc, tc + h]))
    states, P = _fly((13.0, 50.0, 12.0, 10.0, 6.0, 1.5), t)
    s = states.reshape(9, 3, 13)
    fd = (s[:, 2, 10:13] - s[:, 0, 10:13]) / (2 * h)
    loads = aero_loads(s[:, 1], params=P, model="hummel-long")
    wdot = angular_acceleration(s[:, 1], loads["moment_world"], Disc())
    assert np.abs(wdot).max() > 5.0  # the wobble makes it large: the test is not of zeros
    np.testing.assert_allclose(wdot, fd, atol=2e-3 * np.abs(wdot).max())


def test_hydrostatic_barometer_one_metre_climb_reads_rho_g():
    t = np.arange(40) * 0.0125
    z = np.where(t < 0.2, 0.0, 1.0)
    p = barometer(t, z, period=0.0125, p0=95000.0, density=1.1, gravity=9.80665, iir=0)
    assert p[0] - p[-1] == pytest.approx(1.1 * 9.80665, rel=1e-12)


def test_barometer_readings_are_held_and_iir_filtered_as_the_firmware_does():
    dt, every, c = 0.0125, 8, 7
    t = np.arange(200) * dt
    z = np.where(t < 0.5, 0.0, -1.0)  # a 1 m step down at 0.5 s: +rho g
    p = barometer(t, z, period=every * dt, p0=0.0, density=1.0, gravity=10.0, iir=c)
    change = np.nonzero(np.diff(p))[0] + 1
    assert set(np.diff(change)) == {every}  # a new value every 8 rows, held in between
    reads = p[change]  # each reading moves 1/8 of the way: step response 1 - (7/8)^k
    k = np.arange(1, len(reads) + 1)
    np.testing.assert_allclose(reads, 10.0 * (1 - (c / (c + 1)) ** k), rtol=1e-12)


def test_lowpass_has_the_first_order_response():
    rate, fc = 104.0, 1.04
    for f in (0.2, 1.04, 9.3):
        n = np.arange(int(40 * rate))
        y = lowpass(np.sin(2 * math.pi * f * n / rate), cutoff_hz=fc, rate_hz=rate, start=0.0)
        tail = y[len(n) // 2:]
        h = lowpass_gain(f, cutoff_hz=fc, rate_hz=rate)
        assert tail.max() == pytest.approx(abs(h), rel=2e-3)
        assert abs(h) == pytest.approx(1 / math.sqrt(1 + (f / fc) ** 2), rel=0.03)  # the analog pole's
    assert abs(lowpass_gain(9.3, cutoff_hz=fc, rate_hz=rate)) < 0.12  # what turns with the spin is cut 9x
    assert abs(lowpass_gain(9.3, cutoff_hz=33.0, rate_hz=rate)) > 0.95  # the gyro's chain passes it


def test_saturation_clips_at_full_scale():
    spec = replace(FLATBALL_INS, gyro_range=40.0, accel_range=30.0)
    y0 = release_states(10.0, 55.0, 8.0, 0.0, 3.0, 1.5)[0]
    out = predict_rows(y0, 60, timing=LogTiming(sample_period=0.0125), mount=MOUNT, spec=spec)
    assert np.nanmax(np.abs(out[:, 3:6])) <= 40.0 + 1e-12
    assert np.abs(out[5:, 5]).min() == pytest.approx(40.0, abs=1e-9)  # the spin, 55 rad/s, reads 40
    assert np.nanmax(np.abs(out[:, 0:3])) <= 30.0 + 1e-12  # the centripetal 65 m/s^2 reads 30


@pytest.fixture(scope="module")
def planted():
    period = 0.0131
    log = synthetic_sensor_log([(10.0, -58.0, 8.0, 5.0, 3.0, 1.2), (12.0, 52.0, 10.0, -8.0, 4.0, 1.0)],
                               mount=MOUNT, spec=FLATBALL_INS, sample_period=period, noise=NOISE, seed=3)
    return log, period


def test_synthetic_logs_give_back_their_planted_offset(planted):
    log, _ = planted
    r_perp = math.hypot(*MOUNT.offset[:2])
    for f in log.flights:
        k = np.arange(f.release_row + 60, f.impact_row - 20)  # after the filter's 0.15 s start, before impact
        ratio = np.linalg.norm(f.data[k, 0:2], axis=1) / f.data[k, 5] ** 2
        # omega^2 r plus the in-plane aerodynamic force, which turns with the spin and is cut 9x by the filter
        assert np.median(ratio) == pytest.approx(r_perp, rel=0.01)


def test_synthetic_logs_give_back_their_planted_period(planted):
    log, period = planted
    y0 = release_states(*np.array([(10.0, -58.0, 8.0, 5.0, 3.0, 1.2), (12.0, 52.0, 10.0, -8.0, 4.0, 1.0)]).T)
    land = simulate_batch(y0, model="hummel-long", t_end=30.0, rtol=1e-9, atol=1e-9).flight_time_s
    for f, t_land in zip(log.flights, land, strict=True):
        rows = f.impact_row - f.release_row
        assert t_land / (rows + 1) < period <= t_land / rows  # the impact is the last row before the landing
        p = f.data[f.release_row:f.impact_row, 6]
        runs = np.diff(np.nonzero(np.diff(p))[0])
        assert np.median(runs) == FLATBALL_INS.baro_every


def test_synthetic_noise_is_the_real_logs_at_rest(planted):
    log, _ = planted
    # the rest rows of a long synthetic log carry the planted per-row noise (the filters' passage included)
    long = synthetic_sensor_log([(10.0, -58.0, 8.0, 5.0, 3.0, 1.2)], mount=MOUNT, spec=FLATBALL_INS,
                                sample_period=0.0125, noise=NOISE, rest_rows=4000, seed=5)
    std = rest_noise(long.flights[0]).std
    np.testing.assert_allclose(std[:6], NOISE[:6], rtol=0.25)
    assert std[6] == pytest.approx(NOISE[6], rel=0.3)
    # and its row-to-row correlation is the accelerometer filter's decay per row, exp(-2 pi 1.04 Hz dt)
    rest = long.flights[0].data[long.flights[0].rest_mask, 0]
    lag1 = np.corrcoef(rest[1:], rest[:-1])[0, 1]
    assert lag1 == pytest.approx(noise_correlation(FLATBALL_INS, 0.0125)[0], abs=0.03)
    assert lag1 == pytest.approx(math.exp(-2 * math.pi * 1.04 * 0.0125), abs=0.03)


def test_the_spin_phase_turns_offset_and_axes_together():
    turned = MOUNT.turned(0.7)
    r = np.array(MOUNT.offset)
    assert np.linalg.norm(turned.offset) == pytest.approx(np.linalg.norm(r))
    # a vector fixed in the board reads the same in the board's axes however the body frame is labelled
    np.testing.assert_allclose(np.array(turned.offset) @ turned.rotation, r @ MOUNT.rotation, atol=1e-15)
    with pytest.raises(ValueError, match="outside a disc"):
        ImuMount(offset=(0.5, 0.0, 0.0))


def test_the_fit_recovers_a_planted_board_and_period_within_3_std():
    # a log made with the fit's own row timing (the IMU read half a sample late, smooth in the period);
    # noise like the real logs' rest; the start 2-10 % off in the release and the period, the phase 0.15 rad.
    # The fit as designed: 12 spin phases tried. One alone is a knife edge: from 0.45 it once reached the
    # minimum and, after a fix to the log's last row (2026-12-24), not; from the true phase 0.3 it does not
    # either. Of the 12, three reach the minimum (from 1.50, 4.12 and 4.64 rad), the others 10^4-10^5 x it.
    mount = ImuMount(offset=(0.0195, 0.0068, 0.0), azimuth=0.3)
    rel = (10.0, -58.0, 8.0, 5.0, 3.0, 1.2)
    log = synthetic_sensor_log([rel], mount=mount, spec=FLATBALL_INS, sample_period=0.0131, noise=NOISE,
                               imu_delay=0.5 / FLATBALL_INS.imu_rate_hz, seed=3)
    guess = dict(speed=10.4, pitch=7.2, roll=3.5, aoa=3.4, height=1.1, r=0.0200, direction=0.05, period=0.0128,
                 phase=0.45)
    fit = fit_sensor_flight(log.flights[0], spec=FLATBALL_INS, guess=guess, n_phases=12, n_periods=1)
    truth = dict(zip(("speed", "spin", "pitch", "roll", "aoa", "height"), rel, strict=True))
    truth.update(wobble_x=0.0, wobble_y=0.0, r=math.hypot(0.0195, 0.0068), phase=0.3, p0=94940.0, period=0.0131,
                 tilt_x=0.0, tilt_y=0.0,
                 direction=math.atan2(0.0068, 0.0195) - 0.3)  # the fit's board: offset direction in its axes
    assert fit.chi2 / fit.dof == pytest.approx(1.0, abs=0.3)  # the whitened residual is the noise
    for name in fit.names:
        assert abs(fit.value(name) - truth[name]) < 3 * fit.sigma(name), name
    assert fit.sigma("r") < 1e-6 and fit.sigma("period") < 1e-6  # 20.65 mm and 13.1 ms to a micro-unit


def test_a_tilted_board_sees_the_spin_in_plane():
    # a sensor turned by (tx, ty) about its own x then y sees a pure spin w along the disc axis as
    # w (Ry(ty)^T Rx(tx)^T e_z) on its axes: in-plane w (-sin ty cos tx, sin tx) for small angles
    t = np.linspace(0.0, 0.3, 7)
    states, _ = _fly((12.0, 55.0, 10.0, 20.0, 4.0, 30.0), t, air=Air(density=0.0))
    tx, ty = 0.004, -0.006
    w = angular_rate(states, ImuMount(z_up=1, tilt=(tx, ty)))
    expected = -55.0 * (rot_y(ty).T @ rot_x(tx).T @ np.array([0.0, 0.0, 1.0]))  # spin > 0: w along -n_up
    np.testing.assert_allclose(w, np.tile(expected, (len(t), 1)), atol=1e-8)
    assert math.hypot(*expected[:2]) == pytest.approx(55.0 * math.hypot(tx, ty), rel=1e-4)


def test_the_sensor_model_measures_the_disc_the_parameter_row_flies():
    # a fit that frees Id (or Ia, or the mass) changes the parameter row: the flight core flies that disc, and
    # the accelerometer's omegadot x r and F / m must be that disc's too, not those of the Disc passed beside
    heavy = Disc(Id=1.32e-3, mass=0.19)
    P = param_matrix("hummel-long", heavy, Air())
    y0 = release_states(11.0, -60.0, 8.0, 5.0, 3.0, 1.0)[0]
    y0[10:13] += 4.0 * np.array([1.0, 0.0, 0.0])  # a wobble, so that omegadot is large
    kw = dict(timing=LogTiming(sample_period=0.0125), mount=MOUNT, spec=FLATBALL_INS, model="hummel-long",
              params=P)
    given = predict_rows(y0, 80, disc=Disc(), **kw)
    flown = predict_rows(y0, 80, disc=heavy, **kw)
    np.testing.assert_array_equal(given, flown)
    # and it matters: the declared disc's own row gives other readings
    other = predict_rows(y0, 80, disc=Disc(), **{**kw, "params": param_matrix("hummel-long", Disc(), Air())})
    assert np.nanmax(np.abs(other[:, 0:3] - flown[:, 0:3])) > 1e-3
