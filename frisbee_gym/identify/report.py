"""The identification report: a JSON-able dict, a printed table, and the residual plot."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from .data import FlightSet, noise_level, noise_sigma
from .diagnose import residual_axes
from .effects import LIBRARY, residual_effect
from .holdout import held_values
from .params import COEFFICIENT_NAMES, IC_NAMES
from .problem import Problem
from .result import FitResult
from .select import TIE_MARGIN, Identification


def predict_all(res: FitResult, data: FlightSet, model) -> list[np.ndarray]:
    """Model positions at every observed sample (outliers included), per flight (M_i, 3), NaN elsewhere."""
    clean = replace(data, outliers=())
    prob = Problem(clean, model, fit=(), initial_thesis=res.initial_thesis, coef_start=held_values(res),
                   fit_ic=False)
    pos = prob.positions(np.zeros(prob.n_u))
    out = []
    for i, f in enumerate(data.flights):
        p = np.full((len(f.t), 3), np.nan)
        p[prob.used[i]] = pos[i, : prob.m_used[i]]
        out.append(p)
    return out


def _rms_all(res: FitResult, data: FlightSet, model) -> float:
    pred = predict_all(res, data, model)
    err = np.concatenate([(p - f.position)[f.observed] for p, f in zip(pred, data.flights, strict=True)])
    return float(np.sqrt(np.mean(np.nansum(err ** 2, axis=1))))


def _clean(x):
    """JSON-safe: numpy to Python, non-finite floats to None."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(float(x)) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    return x


def _noise_keys(data: FlightSet, res: FitResult) -> dict[str, float]:
    """``noise_rms_m`` (the per-axis noise as an rms; ``noise_m``, the robust scale, is smaller where the
    noise has heavy tails), ``noise_level_m`` (:func:`.data.noise_level`, the rms a fit at the noise
    reaches) and ``rms_over_noise_level`` (the final fit's rms over it; 1 is a fit at the noise)."""
    level = noise_level(data)
    return {"noise_rms_m": noise_sigma(data, data.outliers or None, robust=False), "noise_level_m": level,
            "rms_over_noise_level": res.rms_m / level if level > 0 else math.nan}


#: posterior std / prior std above which a parameter counts as set by its prior, not by the data
PRIOR_DECIDES = 0.9


def not_determined(idn: Identification) -> dict:
    """What the data leave open: ``parameters`` whose posterior std is more than :data:`PRIOR_DECIDES` of
    their prior's (the prior decides them), and ``close_decisions``, the selection rounds whose decision
    was made by less than :data:`.select.TIE_MARGIN` EBIC units (another noise draw could go the other
    way) or whose chosen effect had tied rivals (the data do not tell them apart)."""
    close = [{"round": r.round, "chosen": r.chosen, "rivals": list(r.rivals), "margin": r.margin, "note": r.note}
             for r in idn.rounds if r.margin < TIE_MARGIN or r.rivals]
    loose = sorted(k for k, v in idn.after.prior_ratio.items() if v > PRIOR_DECIDES)
    return {"parameters": loose, "close_decisions": close}


def build_report(idn: Identification, model) -> dict:
    """The JSON report (keys documented in docs/identify.md)."""
    a, b, data = idn.after, idn.before, idn.data
    effects = {}
    for name, v in a.effects.items():
        eff = LIBRARY[name] if name in LIBRARY else residual_effect(tuple(v.params))
        effects[name] = {"params": v.params, "std": v.std, "wald": v.wald,
                         "units": dict(zip(eff.params, eff.units, strict=True)), "equation": eff.equation}
    ics = []
    for i, f in enumerate(data.flights):
        ics.append({"flight": f.name, "t0": float(a.t0[i]),
                    "thesis_state": dict(zip(IC_NAMES, a.initial_thesis[i].tolist(), strict=True)),
                    "std": dict(zip(IC_NAMES, a.initial_std[i].tolist(), strict=True))})

    def diag(d):
        return {"white": d.white, "min_p": d.min_p, "p_threshold": d.p_threshold, "per_flight": d.per_flight}

    rounds = [r.record() for r in idn.rounds]
    rep = {
        # sqrt(mean over used samples of |model - measured|^2 over the coordinates observed there): 3-D for
        # full tracks, horizontal for a top view (plus the landing row's z)
        "rms_before_m": b.rms_m,
        "rms_after_m": a.rms_m,
        "rms_definition": "per used sample, over its observed coordinates",
        "observed_axes": [ax for k, ax in enumerate("xyz")
                          if any(np.any(f.observed_axes[:, k]) for f in data.flights)],
        "rms_before_all_samples_m": _rms_all(b, data, model),
        "rms_after_all_samples_m": _rms_all(a, data, model),
        "effects_added": list(idn.effects_added),
        "effects": effects,
        "coefficients": a.coefficients,
        "coefficient_std": {k: a.coefficient_std[k] for k in COEFFICIENT_NAMES},
        "coefficients_before": b.coefficients,
        "fitted": list(idn.fit),
        "model": idn.model,
        "n_flights": data.n_flights,
        "n_samples": data.n_samples,
        "n_samples_used": int(a.n_samples),
        "n_coordinates_used": int(a.n_residuals),
        "coefficients_at_bound": list(a.at_bound),
        # posterior std / prior std: near 1 the data do not determine the parameter (the prior does)
        "posterior_over_prior_std": dict(a.prior_ratio),
        "not_determined": not_determined(idn),
        "n_outliers": int(sum(int(o.sum()) for o in data.outliers)),
        "camera": asdict(data.camera) if data.camera is not None else None,
        "noise_m": idn.sigma_m,
        **_noise_keys(data, a),
        "residual_sigma_m": a.sigma_m,
        "initial_conditions": ics,
        "diagnostics_before": diag(idn.diagnostics_before),
        "diagnostics_after": diag(idn.diagnostics_after),
        "selection_rounds": rounds,
        "dropped_by_backward_pass": list(idn.dropped),
        # the final model's fit; the declared model's often runs out of evaluations on data it cannot
        # explain (it crawls while trying to absorb the missing effect), so it is reported apart
        "converged": bool(a.success),
        "converged_before": bool(b.success),
        "message": a.message,
        "evaluations": int(a.nfev + b.nfev),
        "wall_s": float(a.wall_s + b.wall_s),
    }
    return _clean(rep)


def write_report(rep: dict, path: str | Path) -> None:
    Path(path).write_text(json.dumps(rep, indent=2, allow_nan=False) + "\n")


def format_table(rep: dict) -> str:
    """The printed summary."""
    lines = [f"{rep['n_flights']} flights, {rep['n_samples']} samples ({rep['n_outliers']} outliers flagged), "
             f"noise {1e3 * rep['noise_m']:.2f} mm per axis (robust); model {rep['model']}, fitted: "
             f"{', '.join(rep['fitted']) or '(initial conditions only)'}"]
    lines.append(f"{'coefficient':<12}{'declared fit':>14}{'final':>14}{'std':>12}")
    for k in COEFFICIENT_NAMES:
        mark = "" if k in rep["fitted"] else "  (held)"
        lines.append(f"{k:<12}{rep['coefficients_before'][k]:>14.5g}{rep['coefficients'][k]:>14.5g}"
                     f"{rep['coefficient_std'][k]:>12.2g}{mark}")
    if rep["effects"]:
        lines.append(f"{'effect':<12}{'parameter':>14}{'value':>14}{'std':>12}")
        for name, e in rep["effects"].items():
            for p, v in e["params"].items():
                lines.append(f"{name:<12}{p:>14}{v:>14.5g}{e['std'][p]:>12.2g}  {e['units'][p]}")
    lines.append(f"effects added: {', '.join(rep['effects_added']) or 'none'}")
    if rep["coefficients_at_bound"]:
        lines.append(f"at a physical bound: {', '.join(rep['coefficients_at_bound'])}")
    if rep["posterior_over_prior_std"]:
        loose = rep["not_determined"]["parameters"]
        lines.append(f"posterior std / prior std > {PRIOR_DECIDES:g} (the data do not determine these): "
                     f"{', '.join(loose) or 'none'}")
    for c in rep["not_determined"]["close_decisions"]:
        lines.append(f"close decision, round {c['round']} (margin {c['margin']:.1f} EBIC): {c['note']}")
    if rep.get("rms_over_noise_level") is not None:
        lines.append(f"noise level {1e3 * rep['noise_level_m']:.2f} mm (rms of the noise, "
                     f"{1e3 * rep['noise_rms_m']:.2f} mm per axis); final fit {rep['rms_over_noise_level']:.2f} x it")
    lines.append(f"rms before {1e3 * rep['rms_before_m']:.2f} mm -> after {1e3 * rep['rms_after_m']:.2f} mm "
                 f"(per used sample over its observed coordinates, {'/'.join(rep['observed_axes'])}; "
                 f"all samples incl. outliers: {1e3 * rep['rms_before_all_samples_m']:.1f} -> "
                 f"{1e3 * rep['rms_after_all_samples_m']:.1f} mm)")
    wb, wa = rep["diagnostics_before"], rep["diagnostics_after"]
    lines.append(f"residual white (Ljung-Box, Bonferroni): before {wb['white']} (min p {wb['min_p']:.2g}), "
                 f"after {wa['white']} (min p {wa['min_p']:.2g})")
    return "\n".join(lines)


def plot_residuals(idn: Identification, path: str | Path) -> None:
    """Residuals before and after, per aerodynamic axis, flights side by side in time."""
    import matplotlib.pyplot as plt

    names = residual_axes(idn.after, 0)[0]
    fig, axs = plt.subplots(len(names), 1, figsize=(10, 2.5 * len(names)), sharex=True, squeeze=False)
    axs = axs[:, 0]
    offset = 0.0
    for i, f in enumerate(idn.data.flights):
        for res, color, label in ((idn.before, "0.6", "declared model"), (idn.after, "C0", "with effects")):
            _, proj, _ = residual_axes(res, i)
            ok = np.any(np.isfinite(res.residuals[i]), axis=1)
            t = f.t[ok] - f.t[ok][0] + offset
            for k in range(min(len(names), proj.shape[1])):
                axs[k].plot(t, 1e3 * proj[:, k], ".", ms=1.5, color=color, label=label if (i == 0 and k == 0) else None)
        offset += float(f.t[-1] - f.t[0]) + 0.2
        for k in range(len(names)):
            axs[k].axvline(offset - 0.1, color="k", lw=0.5)
    for k, ax in enumerate(names):
        axs[k].set_ylabel(f"{ax} residual (mm)")
        axs[k].axhline(0, color="k", lw=0.5)
    axs[0].legend(loc="upper right", markerscale=6)
    axs[0].set_title(f"rms {1e3 * idn.before.rms_m:.2f} mm -> {1e3 * idn.after.rms_m:.2f} mm; "
                     f"added: {', '.join(idn.effects_added) or 'none'}")
    axs[-1].set_xlabel("time within each flight, flights one after another (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
