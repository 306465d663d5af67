"""The ``frisbee-gym`` command line: ``simulate`` (the flight core), ``identify`` (fit measured flights) and
``import-log`` (raw onboard logs to a sensor log).

Errors in the input (NaN, out-of-range values, malformed CSV rows) exit with status 2 and one line that
names the bad value or row; there is never a traceback for bad input.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np


class CliError(Exception):
    """Bad input: printed as one line, exit status 2."""


_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # accept "-9.03E-01" as a number (argparse's own pattern has no exponent)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):  # one line, status 2 (argparse prints usage + error otherwise)
        self.exit(2, f"{self.prog}: error: {message}\n")


def _finite(name: str):
    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return v

    return conv


RELEASE_COLUMNS = ("speed", "spin", "pitch", "roll", "aoa", "height")
RESULT_COLUMNS = ("landed", "flight_time_s", "range_m", "lateral_m", "peak_height_m", "landing_speed_m_s")


def _simulate_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "simulate",
        help="fly one disc (or a CSV of releases) with the thesis's model",
        description="Fly a disc from release conditions (public frame: x downrange, y left, z up; "
        "roll > 0 right edge down, pitch > 0 leading edge up, spin > 0 clockwise seen from above).",
    )
    p.add_argument("--speed", type=_finite("--speed"), default=14.0, help="release speed, m/s (default 14)")
    p.add_argument("--spin", type=_finite("--spin"), default=50.0, help="spin, rad/s, > 0 clockwise from above (50)")
    p.add_argument("--pitch", type=_finite("--pitch"), default=11.0, help="pitch, deg, > 0 leading edge up (11)")
    p.add_argument("--roll", type=_finite("--roll"), default=0.0, help="roll, deg, > 0 right edge down (0)")
    p.add_argument("--aoa", type=_finite("--aoa"), default=5.0,
                   help="angle of attack, deg; velocity at (pitch - aoa) above horizontal (5)")
    p.add_argument("--height", type=_finite("--height"), default=1.0, help="release height, m (1)")
    p.add_argument("--direction", type=_finite("--direction"), default=0.0,
                   help="throw azimuth, deg, > 0 to the left (0)")
    p.add_argument("--model", default="potts-crowther", choices=["potts-crowther", "hummel-short", "hummel-long"])
    p.add_argument("--wind", nargs=3, type=_finite("--wind"), metavar=("WX", "WY", "WZ"),
                   help="steady wind, m/s, public frame (the velocity the air moves with)")
    p.add_argument("--t-end", type=_finite("--t-end"), default=30.0, help="stop time if not landed, s (30)")
    p.add_argument("--no-ground", action="store_true", help="fly through z = 0 until --t-end")
    p.add_argument("--thesis-state", nargs=12, type=_finite("--thesis-state"), metavar="S",
                   help="12-number initial state in the thesis's frame (x fwd, y right, z down) and order "
                   "[x y z vx vy vz phi theta phid thetad gammad gamma], instead of the release flags")
    p.add_argument("--batch", type=Path, metavar="RELEASES.csv",
                   help="CSV with header speed,spin,pitch,roll,aoa,height; one result row per release")
    p.add_argument("--out", type=Path, metavar="RESULTS.csv", help="where --batch writes its results")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--csv", type=Path, metavar="TRAJ.csv", help="write the trajectory")
    p.add_argument("--plot", type=Path, metavar="FIG.png", help="draw the flight (Figs. 2-9 to 2-11)")
    p.add_argument("--dt", type=_finite("--dt"), default=0.01, help="trajectory sample spacing, s (0.01)")
    p.add_argument("--method", default="dp5", choices=["dp5", "ark3"],
                   help="integrator: dp5 (explicit Dormand-Prince 5(4), default) or ark3 (IMEX, fast at loose "
                   "tolerances, e.g. --method ark3 --rtol 3e-3 for large batches)")
    p.add_argument("--rtol", type=_finite("--rtol"), default=None, help="relative tolerance (default 1e-7)")
    p.add_argument("--atol", type=_finite("--atol"), default=None, help="absolute tolerance (default rtol / 10)")
    return p


def read_releases(path: Path) -> np.ndarray:
    """Rows of (speed, spin, pitch, roll, aoa, height) from a CSV; CliError names a bad row."""
    try:
        text = path.read_text()
    except OSError as e:
        raise CliError(f"cannot read {path}: {e.strerror}") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise CliError(f"{path}: empty file, expected header {','.join(RELEASE_COLUMNS)}")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in RELEASE_COLUMNS if c not in header]
    if missing:
        raise CliError(f"{path}: header lacks column(s) {', '.join(missing)} (need {','.join(RELEASE_COLUMNS)})")
    idx = [header.index(c) for c in RELEASE_COLUMNS]
    out = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise CliError(f"{path}: row {lineno} has {len(row)} fields, the header has {len(header)}")
        vals = []
        for c, i in zip(RELEASE_COLUMNS, idx, strict=True):
            try:
                v = float(row[i])
            except ValueError:
                raise CliError(f"{path}: row {lineno}, column {c}: not a number: {row[i]!r}") from None
            if not math.isfinite(v):
                raise CliError(f"{path}: row {lineno}, column {c}: not finite: {row[i]!r}")
            vals.append(v)
        if vals[0] < 0:
            raise CliError(f"{path}: row {lineno}, column speed: must be >= 0, got {vals[0]}")
        if vals[5] < 0:
            raise CliError(f"{path}: row {lineno}, column height: must be >= 0, got {vals[5]}")
        if abs(vals[2]) > 90:
            raise CliError(f"{path}: row {lineno}, column pitch: must lie in [-90, 90] deg, got {vals[2]}")
        out.append(vals)
    if not out:
        raise CliError(f"{path}: no release rows after the header")
    return np.array(out)


def _run_simulate(a: argparse.Namespace) -> int:
    from .physics import Air, Release, release_states, simulate, simulate_batch, thesis_to_public

    try:
        air = Air(wind=tuple(a.wind)) if a.wind else Air()
    except ValueError as e:
        raise CliError(str(e)) from None
    if a.t_end <= 0:
        raise CliError(f"--t-end must be positive, got {a.t_end}")
    if a.dt <= 0:
        raise CliError(f"--dt must be positive, got {a.dt}")
    ground = not a.no_ground
    for flag, v in (("--rtol", a.rtol), ("--atol", a.atol)):
        if v is not None and v <= 0:
            raise CliError(f"{flag} must be positive, got {v}")
    integ: dict = {"method": a.method}
    if a.rtol is not None or a.atol is not None:
        integ["rtol"] = a.rtol if a.rtol is not None else 1e-7
        integ["atol"] = a.atol if a.atol is not None else integ["rtol"] / 10
    if a.batch is not None:
        if a.out is None:
            raise CliError("--batch needs --out RESULTS.csv")
        rel = read_releases(a.batch)
        Y0 = release_states(*rel.T)
        res = simulate_batch(Y0, model=a.model, air=air, t_end=a.t_end, ground=ground, **integ)
        cols = [res.landed.astype(int), res.flight_time_s, res.range_m, res.lateral_m, res.peak_height_m,
                res.landing_speed_m_s]
        with open(a.out, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(RELEASE_COLUMNS + RESULT_COLUMNS)
            for i in range(len(rel)):
                w.writerow([f"{v:.10g}" for v in rel[i]] + [f"{c[i]:.10g}" for c in cols])
        summary = {"n": int(len(rel)), "landed": int(res.landed.sum()), "mean_range_m": float(res.range_m.mean()),
                   "out": str(a.out)}
        print(json.dumps(summary) if a.json else
              f"{len(rel)} releases flown, {int(res.landed.sum())} landed, mean range {res.range_m.mean():.2f} m"
              f" -> {a.out}")
        return 0
    if a.thesis_state is not None:
        s = np.array(a.thesis_state)
        if -s[2] < 0 and ground:
            raise CliError(f"--thesis-state z = {s[2]} is below the ground (thesis z is down); use --no-ground")
        initial = thesis_to_public(s)
    else:
        try:
            initial = Release(a.speed, a.spin, a.pitch, a.roll, a.aoa, a.height, a.direction)
        except ValueError as e:
            raise CliError(str(e)) from None
    r = simulate(initial, model=a.model, air=air, t_end=a.t_end, ground=ground, dt_out=a.dt,
                 loads=bool(a.plot or a.csv), **integ)
    if a.csv:
        th = r.thesis_state
        header = ("t,x,y,z,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,phi,theta,gamma,alpha")
        data = np.column_stack([r.t, r.state, th[:, 6], th[:, 7], th[:, 11], r.alpha])
        np.savetxt(a.csv, data, delimiter=",", header=header, comments="", fmt="%.9g")
    if a.plot:
        from .viz import plot_flight

        plot_flight(r, a.plot)
    s = r.summary()
    if a.json:
        print(json.dumps(s))
    else:
        state = "landed" if r.landed else r.message
        print(f"{r.model}: {state} after {s['flight_time_s']:.3f} s at x = {s['range_m']:.2f} m downrange, "
              f"y = {s['lateral_m']:+.2f} m (left +); peak height {s['peak_height_m']:.2f} m; "
              f"landing speed {s['landing_speed_m_s']:.2f} m/s")
        for f in (a.csv, a.plot):
            if f:
                print(f"wrote {f}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "identify":
        from .identify.cli import main as identify_main

        return identify_main(argv[1:])
    if argv and argv[0] == "import-log":
        from .identify.sensorlog import import_log_main

        return import_log_main(argv[1:])
    parser = _Parser(prog="frisbee-gym", description="frisbee-gym: verified flying-disc physics for RL")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _simulate_parser(sub)
    sub.add_parser("identify", help="fit the model to measured flights (frisbee-gym identify --help)",
                   add_help=False)
    sub.add_parser("import-log", help="convert raw onboard logs to a sensor log (frisbee-gym import-log --help)",
                   add_help=False)
    a = parser.parse_args(argv)
    try:
        if a.command == "simulate":
            return _run_simulate(a)
    except CliError as e:
        print(f"frisbee-gym: error: {e}", file=sys.stderr)
        return 2
    return 2


if __name__ == "__main__":
    sys.exit(main())
