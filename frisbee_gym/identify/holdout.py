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


def predict_flight(res: FitResult, held: FlightSet, model, *, window_s: float, sigma: float, disc=None,
                   air=None, priors: Priors | None = None, spin_guess: float = 50.0) -> list[dict]:
    """Fit each held-out flight's initial conditions on its first ``window_s`` s with the model of
    ``res`` held, predict the rest; one dict per flight (see the module docstring)."""
    if not (math.isfinite(window_s) and window_s > 0):
        raise ValueError(f"holdout window must be a positive number of seconds, got {window_s!r}")
    rel = Priors(release=dict(priors.release)) if priors else None
    vals = held_values(res)
    out = []
    for f in held.flights:
        one = flag_outliers(replace(held, flights=(f,), outliers=()))
        ic = fit_flights(one, model, fit=(), coef_start=vals, noise_m=sigma, disc=disc, air=air, priors=rel,
                         horizon=window_s, spin_guess=spin_guess)
        full = Problem(one, model, fit=(), coef_start=vals, initial_thesis=ic.initial_thesis, disc=disc, air=air,
                       fit_ic=False)
        pos = full.positions(np.zeros(0))[0, : full.m_used[0]]
        t = f.t[full.used[0]] - full.t0[0]
        err = (pos - full.meas[0])
        later = t > window_s
        e2 = np.where(full.obs[0], err, 0.0) ** 2
        rms = float(np.sqrt(e2[later].sum() / max(later.sum(), 1))) if later.any() else math.nan
        params = np.repeat(full.base[None, :], 1, axis=0)
        land = simulate_batch(thesis_to_public(ic.initial_thesis), model=full.model, params=params, t_end=30.0,
                              ground=True, rtol=full.rtol, atol=full.atol)
        last = f.position[f.observed][-1]
        if land.landed[0]:
            d = land.final_state[0, :2] - last[:2]
            land_err = float(np.hypot(*np.where(np.isfinite(d), d, 0.0)))
        else:
            land_err = math.nan
        out.append({"flight": f.name, "rms_m": rms, "landing_error_m": land_err,
                    "landing_model_m": land.final_state[0, :2].tolist(), "landing_measured_m": last[:2].tolist(),
                    "flight_time_model_s": float(land.flight_time_s[0]),
                    "window_rms_m": ic.rms_m, "initial_height_m": float(-ic.initial_thesis[0, 2])})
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
        }
    return rep
