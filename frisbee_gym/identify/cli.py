"""``frisbee-gym identify``: fit measured flights, find and add the missing effects, report.

Usage::

    frisbee-gym identify FLIGHTS.csv [--model hummel-long] [--fit all|damping|none|CLo,CLa,...]
        [--effects auto|none|wind,magnus,spin_lift,residual] [--report REPORT.json] [--plot FIG.png]

Also ``python -m frisbee_gym.identify.cli ...``. Exit status: 0 done (a fit that stopped at its
evaluation cap is reported with ``"converged": false`` and a warning), 2 bad arguments or a malformed
file (the message names the line and the column; nothing is fitted), 1 no finite result.
"""

from __future__ import annotations

import argparse
import sys

from frisbee_gym.physics import MODEL_NAMES

from .data import DataError, read_flights
from .diagnose import identify
from .effects import EFFECT_NAMES, parse_effects
from .fit import parse_fit
from .report import build_report, format_table, plot_residuals, write_report


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="frisbee-gym identify",
        description="Fit the Hummel (2003) Ch. 3 model and each flight's initial conditions to measured "
        "flights, find structure in the residual, add the candidate effects that explain it, refit, report.",
    )
    p.add_argument("flights", help="CSV with header flight,t,x,y,z (COM) or flight,t,marker,x,y,z (markers)")
    p.add_argument("--model", default="hummel-long", choices=MODEL_NAMES, help="declared model to start from")
    p.add_argument("--fit", default="all",
                   help="coefficients to fit: all (default), damping (CMq,CRp,CNr), none, or a comma list")
    p.add_argument("--effects", default="auto",
                   help=f"auto (select from the library), none, or a comma list of {', '.join(EFFECT_NAMES)} "
                   "(added without selection)")
    p.add_argument("--report", help="write the JSON report here")
    p.add_argument("--plot", help="write the residual plot (PNG) here")
    p.add_argument("--marker-height", type=float, default=0.015,
                   help="marker plane height above the centre of mass, m (marker CSVs only)")
    p.add_argument("--spin-guess", type=float, default=50.0, help="starting spin, rad/s (clockwise from above > 0)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: 0 for --help, 2 for bad arguments
        return int(exc.code or 0)
    try:
        fit = parse_fit(args.fit)
        effects = parse_effects(args.effects)
    except ValueError as exc:
        print(f"frisbee-gym identify: error: {exc}", file=sys.stderr)
        return 2
    try:
        data = read_flights(args.flights, marker_height=args.marker_height)
    except (DataError, ValueError) as exc:
        print(f"frisbee-gym identify: error: {args.flights}: {exc}", file=sys.stderr)
        return 2
    log = None if args.quiet else (lambda s: print(s, file=sys.stderr, flush=True))
    idn = identify(data, args.model, fit=fit, effects=effects, progress=not args.quiet, log=log,
                   spin_guess=args.spin_guess)
    rep = build_report(idn, args.model)
    print(format_table(rep))
    if args.report:
        write_report(rep, args.report)
    if args.plot:
        plot_residuals(idn, args.plot)
    if not rep["converged"]:
        print(f"frisbee-gym identify: warning: a fit stopped before its convergence test ({rep['message']}); "
              "the report says converged: false", file=sys.stderr)
    ok = all(v is not None for v in (rep["rms_before_m"], rep["rms_after_m"]))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
