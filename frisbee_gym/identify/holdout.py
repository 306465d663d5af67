"""Held-out prediction: the real test of a fitted model and of the effects it added.

For each held-out flight the model is held (the declared model's best fit "before", the final model
with its effects "after"); only that flight's initial conditions are fitted, on its first
``window_s`` seconds (with the release priors, if any: a short top-view window leaves the height and
attitude almost free). The rest of the flight is then predicted. Reported per flight and per model:

* ``rms_*_m``: sqrt(mean over the predicted samples of the squared error over their observed
  coordinates) (a top view: horizontal; the landing row adds its z);
* ``landing_error_*_m``: the horizontal distance between the model's touchdown point (centre of mass
  at z = 0) and the measured landing, the flight's last observed sample.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from frisbee_gym.physics import PARAM_INDEX, simulate_batch, thesis_to_public

from .data import FlightSet, flag_outliers
from .fit import fit_flights
from .initial import VZ_STARTS, with_vertical_speed
from .params import COEFFICIENT_NAMES
from .priors import Priors
from .problem import Problem
from .result import FitResult

#: The parameter-matrix columns a held model fixes: coefficients, disc, air, wind (and its profile), extra force.
HELD_COLUMNS = (*COEFFICIENT_NAMES, "mass", "Ia", "Id", "area", "diameter", "rho", "g",
                "wind_x", "wind_y", "wind_z", "wind_z0", "wind_zref",
                *(n for n in PARAM_INDEX if n.startswith("x_")))


def held_values(res: FitResult) -> dict[str, float]:
    """The fitted model of ``res`` as parameter-matrix values (every flight shares them)."""
    return {c: float(res.params[0, PARAM_INDEX[c]]) for c in HELD_COLUMNS}


#: Window fits whose MAP chi^2 lies within this of the best one's fit the window equally well; the spread of
#: their landings is what the window leaves undetermined.
EQUIVALENT_CHI2 = 4.0


def _window_fits(one: FlightSet, model, vals: dict[str, float], *, window_s: float, sigma: float, disc, air,
                 priors: Priors | None, spin_guess: float) -> list:
    """The held-out flight's initial conditions fitted on its window, from the staged start and from that
    start's solution with its vertical speed changed by each of :data:`VZ_STARTS`."""
    kw = dict(fit=(), coef_start=vals, noise_m=sigma, disc=disc, air=air, priors=priors, horizon=window_s)
    first = fit_flights(one, model, spin_guess=spin_guess, **kw)
    fits = [first]
    for dvz in VZ_STARTS[1:]:
        fits.append(fit_flights(one, model, initial_thesis=with_vertical_speed(first.initial_thesis, dvz), **kw))
    return fits


def _landing(ic: FitResult, full: Problem):
    """Where and when the held model flown from ``ic``'s initial conditions reaches the ground."""
    params = np.repeat(full.base[None, :], 1, axis=0)
    return simulate_batch(thesis_to_public(ic.initial_thesis), model=full.model, params=params, t_end=30.0,
                          ground=True, rtol=full.rtol, atol=full.atol)


def predict_flight(res: FitResult, held: FlightSet, model, *, window_s: float, sigma: float, disc=None,
                   air=None, priors: Priors | None = None, spin_guess: float = 50.0) -> list[dict]:
    """Predict each held-out flight from its first seconds with the model of ``res`` held.

    Each flight's initial conditions are fitted on its first ``window_s`` s from several starts
    (:data:`VZ_STARTS`); the best window fit predicts the rest. The window fits within
    :data:`EQUIVALENT_CHI2` of it fit the window equally well, and their landings' spread says how well
    the window determines the landing.

    Args:
        res: the fit whose model is held.
        held: the held-out flights.
        model: the declared model (preset name or AeroModel).
        window_s: seconds of each flight used to fit its initial conditions.
        sigma: the per-axis noise (m).
        disc: the disc (None: the thesis's Ultrastar).
        air: the air (None: standard, still).
        priors: the release priors are used; coefficient priors are not (the model is held).
        spin_guess: starting spin, rad/s.

    Returns:
        One dict per flight: ``rms_m`` (predicted part), ``landing_error_m``, ``landing_model_m``,
        ``landing_measured_m``, ``flight_time_model_s``, ``window_rms_m``, ``initial_height_m``,
        ``landing_spread_m`` (the largest distance between the landings of equally good window fits) and
        ``n_equivalent_starts``.

    Raises:
        ValueError: a window that is not a positive number of seconds.
    """
    if not (math.isfinite(window_s) and window_s > 0):
        raise ValueError(f"holdout window must be a positive number of seconds, got {window_s!r}")
    rel = Priors(release=dict(priors.release)) if priors else None
    vals = held_values(res)
    out = []
    for f in held.flights:
        one = flag_outliers(replace(held, flights=(f,), outliers=()))
        fits = _window_fits(one, model, vals, window_s=window_s, sigma=sigma, disc=disc, air=air, priors=rel,
                            spin_guess=spin_guess)
        # the lowest chi^2; a tie (within 1e-9 of it) goes to the earlier start, so round-off cannot pick
        best_cost = min(ic.cost for ic in fits)
        ic = next(ic for ic in fits if ic.cost <= best_cost * (1 + 1e-9))
        full = Problem(one, model, fit=(), coef_start=vals, initial_thesis=ic.initial_thesis, disc=disc, air=air,
                       fit_ic=False)
        pos = full.positions(np.zeros(0))[0, : full.m_used[0]]
        t = f.t[full.used[0]] - full.t0[0]
        err = (pos - full.meas[0])
        later = t > window_s
        e2 = np.where(full.obs[0], err, 0.0) ** 2
        rms = float(np.sqrt(e2[later].sum() / max(later.sum(), 1))) if later.any() else math.nan
        land = _landing(ic, full)
        last = f.position[f.observed][-1]
        if land.landed[0]:
            d = land.final_state[0, :2] - last[:2]
            land_err = float(np.hypot(*np.where(np.isfinite(d), d, 0.0)))
        else:
            land_err = math.nan
        equal = [g for g in fits if g.cost <= best_cost + EQUIVALENT_CHI2 * sigma ** 2]
        spots = np.array([_landing(g, full).final_state[0, :2] for g in equal])
        spread = float(np.max(np.linalg.norm(spots[:, None] - spots[None], axis=-1))) if len(spots) > 1 else 0.0
        out.append({"flight": f.name, "rms_m": rms, "landing_error_m": land_err,
                    "landing_model_m": land.final_state[0, :2].tolist(), "landing_measured_m": last[:2].tolist(),
                    "flight_time_model_s": float(land.flight_time_s[0]),
                    "window_rms_m": ic.rms_m, "initial_height_m": float(-ic.initial_thesis[0, 2]),
                    "landing_spread_m": spread, "n_equivalent_starts": len(equal)})
    return out


def holdout_report(before: FitResult, after: FitResult, held: FlightSet, model, *, window_s: float, sigma: float,
                   **kw) -> dict:
    """``{flight: {rms_before_m, rms_after_m, landing_error_before_m, landing_error_after_m, ...}}``."""
    b = predict_flight(before, held, model, window_s=window_s, sigma=sigma, **kw)
    a = predict_flight(after, held, model, window_s=window_s, sigma=sigma, **kw)
    rep = {}
    for pb, pa in zip(b, a, strict=True):
        rep[pb["flight"]] = {
            "rms_before_m": pb["rms_m"], "rms_after_m": pa["rms_m"],
            "landing_error_before_m": pb["landing_error_m"], "landing_error_after_m": pa["landing_error_m"],
            "landing_measured_m": pb["landing_measured_m"],
            "landing_model_before_m": pb["landing_model_m"], "landing_model_after_m": pa["landing_model_m"],
            "window_s": window_s, "window_rms_before_m": pb["window_rms_m"], "window_rms_after_m": pa["window_rms_m"],
            "landing_spread_before_m": pb["landing_spread_m"], "landing_spread_after_m": pa["landing_spread_m"],
        }
    return rep
