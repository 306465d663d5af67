"""The report of the sensor-log loop (:mod:`.imuloop`): per throw its release with std, flight time and
range; per channel the rms misfit before and after against the rest noise; the coefficients against
Hummel's and Potts & Crowther's; the effects found; and, for throws held out, the prediction from their
first seconds before and after.

Channels are named as the log's columns (:data:`.imuloop.CHANNELS`), in SI units (m/s^2, rad/s, Pa).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from frisbee_gym.physics import MODEL_NAMES, get_model

from .imufit import FlightResidual
from .imujoint import SHARED_BOARD, JointSensorFit, release_table
from .imuloop import SensorIdentification, channel_table, landing, predict_from_log
from .sensorlog import SensorFlight

__all__ = ["format_sensor_table", "holdout_logs", "plot_sensor_loop", "sensor_report"]

#: a candidate's parameter whose std exceeds this many times its typical size is reported as one the
#: logs cannot determine
UNDETERMINED = 1.0


def _fr(idn: SensorIdentification, f: SensorFlight, after: bool) -> FlightResidual:
    st, m = idn.settings, idn.model_after if after else idn.model_before
    return FlightResidual(f, spec=st.spec, model=st.model, disc=st.disc, air=st.air,
                          coefficients=m.shared + m.own + tuple(m.held()))


def _flights(idn: SensorIdentification, flights: Sequence[SensorFlight]) -> dict[str, dict]:
    table = release_table(idn.after)
    out = {}
    for f in flights:
        v = idn.after.values(f.name)
        t, rng = landing(_fr(idn, f, True), v)
        period = v.get("period")
        log_t = None if period is None else (f.impact_row - f.release_row + 0.5) * period
        out[f.name] = {**table[f.name], "flight_time_s": t, "range_m": rng, "flight_time_log_s": log_t}
    return out


def _coefficients(fit: JointSensorFit, names: Sequence[str]) -> dict[str, dict]:
    out = {}
    for n in names:
        k = fit.shared_names.index(n)
        out[n] = {"value": float(fit.shared[k]), "std": float(fit.shared_std[k]),
                  **{preset: float(getattr(get_model(preset), n)) for preset in MODEL_NAMES}}
    return out


def _effects(idn: SensorIdentification) -> dict[str, dict]:
    fit, out = idn.after, {}
    for e in idn.model_after.effects:
        rec = {}
        for c in e.effect.columns:
            if e.per_throw:
                rec[c] = {f: {"value": fit.values(f)[c], "std": fit.std(f)[c]} for f in fit.flights}
            else:
                k = fit.shared_names.index(c)
                rec[c] = {"value": float(fit.shared[k]), "std": float(fit.shared_std[k])}
        out[e.name] = {"per_throw": e.per_throw, "params": rec, "equation": e.effect.equation}
    return out


def _undetermined(idn: SensorIdentification) -> dict[str, list[str]]:
    """Per candidate refitted, the parameters the logs leave undetermined (std above :data:`UNDETERMINED` x
    the typical size)."""
    from .imuloop import candidates
    lib, out = candidates(), {}
    for name, fit in idn.candidate_fits.items():
        typ = lib[name].typical()
        bad = set()
        for f in fit.flights:
            sd = fit.std(f)
            bad |= {c for c, t in typ.items() if c in sd and not sd[c] <= UNDETERMINED * t}
        if bad:
            out[name] = sorted(bad)
    return out


def _held_out(rows) -> dict | None:
    if rows is None:
        return None
    return {h.flight: {"rms": channel_table(h.rms), "chi2_rest": h.chi2_rest, "flight_time_s": h.flight_time_s,
                       "flight_time_log_s": h.flight_time_log_s} for h in rows}


def sensor_report(idn: SensorIdentification, flights: Sequence[SensorFlight], *, model: str) -> dict:
    """The loop's JSON-ready report (module docstring)."""
    b, a = idn.before, idn.after
    return {
        "kind": "sensor-log",
        "model": model,
        "fitted": list(idn.model_before.coefficients),
        "effects_added": list(idn.effects_added),
        "chi2_dof_before": float(b.chi2.sum() / b.dof),
        "chi2_dof_after": float(a.chi2.sum() / a.dof),
        "converged": bool(b.success and a.success),
        "coefficients": _coefficients(a, idn.model_before.coefficients),
        "board": {n: {"value": a.values(a.flights[0])[n], "std": a.std(a.flights[0]).get(n, 0.0)}
                  for n in SHARED_BOARD},
        "effects": _effects(idn),
        "undetermined": _undetermined(idn),
        "prior_ratio": dict(a.prior_ratio),
        "flights": _flights(idn, flights),
        "noise": {f.name: channel_table(idn.noise[i]) for i, f in enumerate(flights)},
        "rms_before": {n: channel_table(b.rms[i]) for i, n in enumerate(b.flights)},
        "rms_after": {n: channel_table(a.rms[i]) for i, n in enumerate(a.flights)},
        "rounds": [{"ebic_drops": r.drops, "leader": r.leader, "held_out_chi2_before": r.lofo_before,
                    "held_out_chi2_after": r.lofo_after, "added": r.added} for r in idn.rounds],
        "leave_one_out_before": _held_out(idn.held_out_before),
        "leave_one_out_after": _held_out(idn.held_out_after),
        "wall_s": float(b.wall_s + a.wall_s),
    }


def holdout_logs(idn: SensorIdentification, held: Sequence[SensorFlight]) -> dict[str, dict]:
    """Each held-out throw predicted from its first ``window_s`` by the declared model ("before") and the
    final one ("after"), its release fitted from the log alone (:func:`.imuloop.predict_from_log`)."""
    out = {}
    for f in held:
        hb = predict_from_log(idn.settings, f, idn.model_before, idn.before)
        ha = hb if idn.after is idn.before else predict_from_log(idn.settings, f, idn.model_after, idn.after)
        out[f.name] = {"rms_before": channel_table(hb.rms), "rms_after": channel_table(ha.rms),
                       "flight_time_error_before_s": hb.flight_time_s - hb.flight_time_log_s,
                       "flight_time_error_after_s": ha.flight_time_s - ha.flight_time_log_s,
                       "window_s": idn.settings.window_s}
    return out


def format_sensor_table(rep: dict) -> str:
    """A text summary: chi^2/dof, effects, and per throw and channel the rms before -> after against the
    noise."""
    lines = [f"sensor logs: chi2/dof {rep['chi2_dof_before']:.4g} -> {rep['chi2_dof_after']:.4g}; effects added: "
             f"{', '.join(rep['effects_added']) or 'none'}"]
    for name, rec in rep["flights"].items():
        rel = rec["release"]
        lines.append(f"{name}: speed {rel['speed']:.2f} m/s, spin {rel['spin']:.1f} rad/s, height "
                     f"{rel['height']:.2f} m; flight {rec['flight_time_s']:.2f} s, range {rec['range_m']:.1f} m")
        b, a, n = rep["rms_before"][name], rep["rms_after"][name], rep["noise"].get(name, {})
        lines.append("  rms before -> after (noise): " + ", ".join(
            f"{c} {b[c]:.3g} -> {a[c]:.3g} ({n.get(c, math.nan):.2g})" for c in b if c in a))
    for name, h in (rep.get("holdout") or {}).items():
        lines.append(f"held out {name}: flight time error {h['flight_time_error_before_s']:+.3f} -> "
                     f"{h['flight_time_error_after_s']:+.3f} s")
    return "\n".join(lines)


_UNITS = {"ax": "m/s^2", "ay": "m/s^2", "az": "m/s^2", "gx": "rad/s", "gy": "rad/s", "gz": "rad/s", "p": "Pa"}


def plot_sensor_loop(idn: SensorIdentification, flights: Sequence[SensorFlight], path) -> None:
    """Per channel (rows) and throw (columns): the log against the declared model's and the final model's
    prediction, and below each the two residuals over the flight, against the rest noise (shaded)."""
    import matplotlib.pyplot as plt
    import numpy as np

    from .imuloop import CHANNELS

    n = len(flights)
    fig, axs = plt.subplots(2 * len(CHANNELS), n, figsize=(4.5 * n, 1.6 * 2 * len(CHANNELS)), sharex="col",
                            squeeze=False)
    for j, f in enumerate(flights):
        preds = []
        for after, fit in ((False, idn.before), (True, idn.after)):
            fr = _fr(idn, f, after)
            preds.append(fr.predict(fit.values(f.name))[0])
        period = idn.after.values(f.name).get("period", 1.0)
        r0, r1 = f.release_row, f.impact_row
        t = (np.arange(r0, r1 + 1) - r0) * period
        meas = f.data[r0:r1 + 1]
        for k, ch in enumerate(CHANNELS):
            top, bot = axs[2 * k, j], axs[2 * k + 1, j]
            top.plot(t, meas[:, k], ".", ms=1.5, color="k", label="log")
            top.plot(t, preds[0][r0:r1 + 1, k], color="0.6", lw=1, label="declared model")
            top.plot(t, preds[1][r0:r1 + 1, k], color="C0", lw=1, label="with effects")
            for pred, color in ((preds[0], "0.6"), (preds[1], "C0")):
                bot.plot(t, pred[r0:r1 + 1, k] - meas[:, k], ".", ms=1.5, color=color)
            s = idn.noise[j, k]
            bot.axhspan(-s, s, color="C1", alpha=0.3, lw=0)
            bot.axhline(0, color="k", lw=0.5)
            if j == 0:
                top.set_ylabel(f"{ch} ({_UNITS[ch]})")
                bot.set_ylabel(f"{ch} resid.")
        axs[0, j].set_title(f.name)
        axs[-1, j].set_xlabel("time since release (s)")
    axs[0, 0].legend(loc="best", fontsize=7, markerscale=4)
    fig.suptitle(f"chi2/dof {idn.before.chi2.sum() / idn.before.dof:.4g} -> {idn.after.chi2.sum() / idn.after.dof:.4g};"
                 f" added: {', '.join(idn.effects_added) or 'none'} (shaded: the rest noise)")
    fig.tight_layout(rect=(0, 0, 1, 0.985))
    fig.savefig(path, dpi=110)
    plt.close(fig)
