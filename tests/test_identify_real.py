"""The loop on real measured flights: two disc-golf drives of kegiljarhus/shotshaper (GPL-3.0,
tests/data/SOURCE.md), a top view at 30 Hz with z only at the landing row, a distance driver (dd2:
0.175 kg, 0.211 m, Ia 1.306e-3, Id 6.57e-4 kg m^2), about 90 m in 6 s.

No truth is known here. What is checked is what can be: the joint fit stays physical (inside the
bounds, releases inside theirs) and reaches a stated multiple of the data's own noise; and a throw
held out is fitted on its own first 1.5 s with the other throw's model held, at the noise. How far off
its landing is, and how well the window fixes it, the data do not determine (one top-view drive does
not fix the vertical motion, so the one-throw fit's basin is left to round-off): reported, not
bounded. The release priors are the authors' height (1.5 m, +-0.3 m) and a spin near theirs (130 +- 30 rad/s). Each fit
here takes 1-3 minutes, so the held-out check runs one direction (throw1 predicted from throw6);
docs/identify.md gives both.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from frisbee_gym.identify.data import FlightSet, flag_outliers, noise_level, noise_sigma, read_flights
from frisbee_gym.identify.fit import fit_flights
from frisbee_gym.identify.holdout import predict_flight
from frisbee_gym.identify.params import COEFF_BOUNDS
from frisbee_gym.identify.priors import parse_disc, parse_priors

REAL = Path(__file__).parent / "data" / "shotshaper_throws.csv"
DISC = parse_disc("mass=0.175,diameter=0.211,Ia=1.306e-3,Id=6.57e-4")
PRIORS = parse_priors(None, "height=1.5:0.3,spin=130:30")
#: measured (2026-12-16, continuation in steps of 1.25): 60.3 mm horizontal rms on numpy 1.26 and
#: 59.7 mm on numpy 2.4.6 against a noise level of sqrt(2) x 22.7 mm = 32.1 mm (the rms of the noise,
#: from the data's fourth differences), a factor 1.88 (63.0 mm when the steps stop at 0.8 of the flight;
#: a spline with a knot per second leaves 38-39 mm, one every 0.1-0.25 s 30-34 mm). The bound is the
#: one set before the yardstick changed (2.5 x the robust 28.2 mm = 70.5 mm), unchanged in mm
RMS_FACTOR = 2.2


@pytest.fixture(scope="module")
def throws():
    data = flag_outliers(read_flights(REAL))
    return data, noise_sigma(data, data.outliers)


def _physical(res) -> None:
    for k, (lo, hi) in COEFF_BOUNDS.items():
        assert lo <= res.coefficients[k] <= hi, (k, res.coefficients[k])
    height = -res.initial_thesis[:, 2]
    assert np.all((height >= 0) & (height <= 20))
    assert np.all(np.abs(res.initial_thesis[:, 8:10]) <= 30)


@pytest.mark.slow
def test_joint_fit_stays_inside_the_bounds_and_within_twice_the_noise(throws):
    """Both drives jointly, declared model, from the data alone (continuation over the time
    horizon). The coefficients and releases stay inside their physical bounds, and the horizontal rms
    is within RMS_FACTOR of the noise level (the rms of the noise, about 3 cm): the 10-coefficient
    linear model does not reach the noise of a 6 s, 90 m drive, but it must not be far off. Inside the
    bounds is not a drive: flown forward, this fit's spin dies within 2-4 s and the discs skim at
    0.4-2.2 m (docs/identify.md, real data). A regression guard, not physics: there is no truth here."""
    data, sigma = throws
    res = fit_flights(data, "hummel-long", disc=DISC, priors=PRIORS, spin_guess=130, noise_m=sigma)
    _physical(res)
    assert res.rms_m < RMS_FACTOR * noise_level(data)
    assert res.coefficients["CDo"] < 0.1  # a driver: far less drag than the Ultrastar's 0.18


@pytest.mark.slow
def test_a_held_out_throw_is_predicted_from_the_other(throws, fit_on="throw6", held="throw1"):
    """Fit one throw (coefficients and its release), hold the model, fit only the other throw's release on
    its first 1.5 s, predict its remaining 4.5 s. What the data determine is checked: both fits stay
    inside the bounds (the wobble rate included), the one-throw fit finds a driver's small drag at zero
    lift, and the held-out window is fitted at the noise. Neither the landing error nor the window's
    landing spread is asserted: one top-view drive does not determine the vertical motion that its
    transplanted coefficients compensate for, so the one-throw fit's basin is left to round-off (measured
    2026-12-24: as read, throw6 alone fits at 55.5 mm and throw1 lands 54.7 m off with one window start
    at the best chi^2; perturbed by 1e-9, 43.0 mm, 67.7 m off, three window starts within 4 chi^2 landing
    3.5 m apart), and with the held model goes the window's landscape (docs/identify.md, real data)."""
    data, sigma = throws
    pick = {f.name: (f, o) for f, o in zip(data.flights, data.outliers, strict=True)}
    one = FlightSet(flights=(pick[fit_on][0],), outliers=(pick[fit_on][1],))
    res = fit_flights(one, "hummel-long", disc=DISC, priors=PRIORS, spin_guess=130, noise_m=sigma)
    _physical(res)
    assert res.coefficients["CDo"] < 0.1
    pred = predict_flight(res, FlightSet(flights=(pick[held][0],)), "hummel-long", window_s=1.5, sigma=sigma,
                          disc=DISC, priors=PRIORS, spin_guess=130)[0]
    # measured 37.3 mm (as read) and 35.8 mm (perturbed by 1e-9) against a noise level of 32.1 mm
    assert pred["window_rms_m"] < 1.3 * noise_level(data), pred
    assert np.isfinite(pred["landing_error_m"]), pred
