"""``frisbee-gym identify``: fit measured flights, find and add the missing effects, report.

Usage::

    frisbee-gym identify FLIGHTS.csv [--model hummel-long] [--fit all|damping|none|CLo,CLa,...]
        [--effects auto|none|wind,shear,magnus,spin_lift,residual] [--report REPORT.json] [--plot FIG.png]
        [--disc mass=0.175,diameter=0.211,Ia=1.306e-3,Id=6.57e-4] [--prior hummel-long[:WIDTH]]
        [--prior-release height=1.5:0.3,spin=130:30] [--holdout HELD.csv --holdout-window 1.5]
        [--camera height=110,x=76,y=4]
    frisbee-gym identify LOG.csv --disc ... [--fit CLo,CNr] [--effects auto|none|wind,...]
        [--holdout HELD.csv --holdout-window 0.5] [--report REPORT.json]      (a sensor log, :mod:`.imucli`)

Also ``python -m frisbee_gym.identify.cli ...``. Exit status: 0 done (a fit that stopped at its
evaluation cap is reported with ``"converged": false`` and a warning), 2 bad arguments or a malformed
file (the message names the line and the column; nothing is fitted), 1 no finite result.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

from frisbee_gym.physics import MODEL_NAMES

from .camera import parse_camera
from .data import DataError, read_flights
from .effects import EFFECT_NAMES, SENSOR_LIBRARY, parse_effects
from .holdout import holdout_report
from .imucli import DEFAULT_FIT, DEFAULT_WINDOW_S, is_sensor_log, run_sensor_logs
from .params import parse_fit
from .priors import parse_disc, parse_priors
from .report import _clean as clean_json
from .report import build_report, format_table, plot_residuals, write_report
from .select import identify


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="frisbee-gym identify",
        description="Fit the Hummel (2003) Ch. 3 model and each flight's initial conditions to measured "
        "flights, find structure in the residual, add the candidate effects that explain it, refit, report.",
    )
    p.add_argument("flights", help="CSV with header flight,t,x,y,z (COM) or flight,t,marker,x,y,z (markers), or a "
                   "sensor log (flight,t,ax,ay,az,gx,gy,gz,p, e.g. from frisbee-gym import-log)")
    p.add_argument("--model", default="hummel-long", choices=MODEL_NAMES, help="declared model to start from")
    p.add_argument("--fit", default=None,
                   help="coefficients to fit: all (default for tracks), damping (CMq,CRp,CNr), none, or a comma "
                   f"list (default for sensor logs: {DEFAULT_FIT})")
    p.add_argument("--effects", default="auto",
                   help=f"auto (select from the library), none, or a comma list of {', '.join(EFFECT_NAMES)} "
                   f"(added without selection); sensor logs also {', '.join(SENSOR_LIBRARY)}")
    p.add_argument("--report", help="write the JSON report here")
    p.add_argument("--plot", help="write the residual plot (PNG) here")
    p.add_argument("--marker-height", type=float, default=0.015,
                   help="marker plane height above the centre of mass, m (marker CSVs only)")
    p.add_argument("--spin-guess", type=float, default=50.0, help="starting spin, rad/s (clockwise from above > 0)")
    p.add_argument("--disc", help="the disc: mass=KG,diameter=M (or area=M2),Ia=KGM2,Id=KGM2 (default: Ultrastar)")
    p.add_argument("--prior", help="Gaussian priors on the 10 coefficients: PRESET[:WIDTH], std = WIDTH x "
                   "max(|value|, typical), width 1 by default; the fit is then a MAP estimate")
    p.add_argument("--prior-release", help="priors on every flight's release, comma-separated KEY=MEAN:STD: "
                   "height (m), vz (vertical release speed, m/s, up > 0), spin (rad/s, clockwise from above > 0), "
                   "wobble (rad/s)")
    p.add_argument("--holdout", help="CSV of held-out flights: predicted from their first --holdout-window s")
    p.add_argument("--holdout-window", type=float, default=None, help="s of each held-out flight used to fit "
                   f"its initial conditions (default 1.5 for tracks, {DEFAULT_WINDOW_S} for sensor logs)")
    p.add_argument("--camera", help="the camera the x, y were seen through, looking down: height=M,x=M,y=M (its "
                   "height above the ground and the ground point below it, public frame); the fit then models "
                   "the parallax of a disc above the ground (default: none, an orthographic top view)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: 0 for --help, 2 for bad arguments
        return int(exc.code or 0)
    try:
        effects = parse_effects(args.effects, known=(*EFFECT_NAMES, *SENSOR_LIBRARY))
        disc = parse_disc(args.disc)
        if args.holdout_window is not None and not (args.holdout_window > 0):
            raise ValueError(f"--holdout-window must be positive, got {args.holdout_window}")
    except ValueError as exc:
        print(f"frisbee-gym identify: error: {exc}", file=sys.stderr)
        return 2
    log = None if args.quiet else (lambda s: print(s, file=sys.stderr, flush=True))
    if is_sensor_log(args.flights):
        return run_sensor_logs(args, effects=effects, disc=disc, log=log)
    if args.holdout_window is None:
        args.holdout_window = 1.5
    try:
        only_logs = [n for n in effects or () if n in SENSOR_LIBRARY]
        if only_logs:
            raise ValueError(f"effect {only_logs[0]!r} is seen by sensor logs only, not by tracks")
        fit = parse_fit(args.fit or "all")
        disc = parse_disc(args.disc)
        priors = parse_priors(args.prior, args.prior_release)
        camera = parse_camera(args.camera)
    except ValueError as exc:
        print(f"frisbee-gym identify: error: {exc}", file=sys.stderr)
        return 2
    sets = {}
    for path in (args.flights, args.holdout):
        if path is None:
            continue
        try:
            sets[path] = replace(read_flights(path, marker_height=args.marker_height), camera=camera)
        except (DataError, ValueError) as exc:
            print(f"frisbee-gym identify: error: {path}: {exc}", file=sys.stderr)
            return 2
    data, held = sets[args.flights], sets.get(args.holdout)
    idn = identify(data, args.model, fit=fit, effects=effects, progress=not args.quiet, log=log,
                   spin_guess=args.spin_guess, disc=disc, priors=priors or None)
    rep = build_report(idn, args.model)
    if held is not None:
        rep["holdout"] = clean_json(holdout_report(idn.before, idn.after, held, args.model,
                                                   window_s=args.holdout_window, sigma=idn.sigma_m, disc=disc,
                                                   priors=priors or None, spin_guess=args.spin_guess))
        for name, h in rep["holdout"].items():
            print(f"held out {name}: rms over the predicted part {h['rms_before_m']} -> {h['rms_after_m']} m, "
                  f"landing error {h['landing_error_before_m']} -> {h['landing_error_after_m']} m")
    print(format_table(rep))
    if args.report:
        write_report(rep, args.report)
    if args.plot:
        plot_residuals(idn, args.plot)
    if not rep["converged"]:
        print(f"frisbee-gym identify: warning: a fit stopped before its convergence test ({rep['message']}); "
              "the report says converged: false", file=sys.stderr)
    far = misfit_warning(rep)
    if far:
        print(f"frisbee-gym identify: warning: {far}", file=sys.stderr)
    ok = all(v is not None for v in (rep["rms_before_m"], rep["rms_after_m"]))
    return 0 if ok else 1


def misfit_warning(rep: dict, *, factor: float = 10.0) -> str | None:
    """A warning when the final fit is far from the data, converged or not: ``rms_after_m`` above
    ``factor`` x ``noise_level_m`` (the rms per sample of pure noise, :func:`.data.noise_level`). Such a
    fit sits in a poor local minimum (on the real drives a release prior on the vertical speed sent the
    joint fit to 4-6 m, "converged") or the model cannot follow the data at all; its coefficients mean
    nothing. None when the rms is within that."""
    rms, level = rep.get("rms_after_m"), rep.get("noise_level_m")
    if rms is None or not level:
        return None
    if rms <= factor * level:
        return None
    return (f"the fit's rms ({1e3 * rms:.1f} mm) is {rms / level:.0f} x the noise level ({1e3 * level:.1f} mm): "
            "a poor local minimum, or a model far from these flights; its coefficients mean nothing. Try "
            "another --spin-guess, other or wider --prior-release priors, or fewer flights")


if __name__ == "__main__":
    raise SystemExit(main())
