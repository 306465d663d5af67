"""Priors in the one-log fit (``imufit.fit_sensor_flight(priors=...)``), checked against the linear-Gaussian
update.

Near a minimum the fit is linear in its parameters, so a Gaussian prior ``N(m, sigma_p^2)`` on one parameter
moves its estimate and shrinks its std by amounts known in closed form from the fit without the prior
(estimate ``theta``, std ``sigma_d = sqrt(s C)``, where ``C`` is the Gauss-Newton variance and ``s`` the
fit's chi^2/dof, by which ``std`` is scaled). With ``m = theta + sigma_d`` and ``sigma_p = sigma_d``
(Sherman-Morrison on the one prior row):

* the MAP estimate moves by ``sigma_d / (1 + s)``;
* the posterior std over the prior std is ``sqrt(s' / (1 + s))``, ``s'`` the MAP fit's chi^2/dof.

The fit with the prior starts at that minimum and fits every row at once, the row period given (a
clock), so that it is the local update the formulas describe. Measured (2026-12-25): speed, pitch and
spin agree with both to 3e-4 relative. The height is left out:
its std (0.11 m, the barometer sees changes of height and the landing term its end) spans a range where the
misfit is not quadratic, and there the update is not the linear one (moved 0.25 sigma_d, ratio 0.45).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from frisbee_gym.identify.imu import ImuMount, synthetic_sensor_log
from frisbee_gym.identify.imufit import fit_sensor_flight
from frisbee_gym.identify.sensorlog import FLATBALL_INS

NOISE = np.array([0.0018] * 3 + [0.0012] * 3 + [0.3])  # the real logs' rest noise (tests/test_imu_model.py)
#: the synthetic backhand of tests/test_imu_model.py, its start at a phase from which the fit reaches the minimum
GUESS = dict(speed=10.4, pitch=7.2, roll=3.5, aoa=3.4, height=1.1, r=0.0200, direction=0.05, period=0.0128,
             phase=1.497)
PERIOD = 0.0131  # the log's row period, given as a clock would: the fits below are local ones


@pytest.fixture(scope="module")
def flight():
    mount = ImuMount(offset=(0.0195, 0.0068, 0.0), azimuth=0.3)
    log = synthetic_sensor_log([(10.0, -58.0, 8.0, 5.0, 3.0, 1.2)], mount=mount, spec=FLATBALL_INS,
                               sample_period=PERIOD, noise=NOISE, imu_delay=0.5 / FLATBALL_INS.imu_rate_hz, seed=3)
    return log.flights[0]


def _fit(flight, priors=None, guess=GUESS, n_phases=1, horizon_rows=(40, 80, 160)):
    return fit_sensor_flight(flight, spec=FLATBALL_INS, guess=guess, period=PERIOD, n_phases=n_phases,
                             priors=priors, horizon_rows=horizon_rows)


@pytest.fixture(scope="module")
def plain(flight):
    return _fit(flight, n_phases=12)  # the designed multi-start: one phase alone is a knife edge


@pytest.mark.parametrize("name", ["speed", "pitch", "spin"])
def test_a_prior_updates_as_the_linear_gaussian_model_says(flight, plain, name):
    theta, sd = plain.value(name), plain.sigma(name)
    s = plain.chi2 / plain.dof
    assert s == pytest.approx(1.0, abs=0.3)  # at the noise: the fit is at its minimum
    # from the minimum without the prior, on every row at once (the update is a statement about that
    # minimum): from GUESS with one phase and the period free, a change in the last bits of the prior's rows
    # sent the fit 65 std away, and a continuation over the first 40 rows lets the prior pull it elsewhere
    fit = _fit(flight, {name: (theta + sd, sd)}, guess=dict(zip(plain.names, plain.values, strict=True)),
               horizon_rows=())
    assert (fit.value(name) - theta) / sd == pytest.approx(1.0 / (1.0 + s), rel=0.01)
    assert fit.prior_ratio[name] == pytest.approx(math.sqrt(fit.chi2 / fit.dof / (1.0 + s)), rel=0.01)
    assert fit.prior_ratio[name] == pytest.approx(fit.sigma(name) / sd)
    assert set(fit.prior_ratio) == {name}


def test_without_priors_there_is_no_ratio(plain):
    assert plain.prior_ratio == {}


@pytest.mark.parametrize(("priors", "message"), [
    ({"velocity": (10.0, 1.0)}, "not a parameter of this fit"),
    ({"speed": (10.0, 0.0)}, "std > 0"),
    ({"speed": (math.nan, 1.0)}, "must be finite"),
    ({"speed": 10.0}, "expected \\(mean, std\\)"),
])
def test_a_bad_prior_is_named(flight, priors, message):
    with pytest.raises(ValueError, match=message):
        _fit(flight, priors)


def test_the_loops_starts_take_the_priors(flight, monkeypatch):
    """``log_starts`` (the throws' own fits that start ``frisbee-gym identify`` on logs) hands the priors to
    each own fit, so that the starts are MAP fits under the priors the joint fit uses."""
    from frisbee_gym.identify import imucli

    seen = []

    def fake(f, **kw):
        seen.append(kw["priors"])
        return _fit(f, kw["priors"])

    monkeypatch.setattr(imucli, "fit_sensor_flight", fake)
    priors = {"spin": (-58.0, 0.5)}
    starts = imucli.log_starts([flight], FLATBALL_INS, coefficients=(), model="hummel-long", disc=None, air=None,
                               workers=1, priors=priors)
    assert seen == [priors]
    assert set(starts[0]) >= {"speed", "spin", "height"}
