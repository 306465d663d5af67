"""``frisbee-gym identify LOG.csv`` on a sensor log (:mod:`.sensorlog`'s format, e.g. from
``frisbee-gym import-log``): each throw's start from its own one-log fit, then the loop of
:mod:`.imuloop`, the report of :mod:`.imureport`, and ``--holdout HELD.csv`` throws predicted from their
first ``--holdout-window`` seconds (0.5 s by default for logs).

A converted log carries its sensor's facts (its ``# sensor:`` line), so nothing but ``--disc`` is needed.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

from .data import DataError
from .imufit import fit_sensor_flight, guess_start
from .imuloop import candidates, identify_sensor_logs
from .imureport import format_sensor_table, holdout_logs, plot_sensor_loop, sensor_report
from .params import parse_fit
from .priors import parse_priors
from .report import _clean as clean_json
from .report import write_report
from .sensorlog import _MAGIC, SensorFlight, SensorSpec, read_sensor_log

__all__ = ["DEFAULT_FIT", "DEFAULT_WINDOW_S", "is_sensor_log", "log_starts", "one_log_start", "run_sensor_logs",
           "sensor_priors"]

#: the coefficients fitted on sensor logs unless ``--fit`` says otherwise: the lift at zero angle of attack
#: (the normal force's level) and the spin-down (the gyro's decay), what the logs fix best (with five free,
#: the real backhand's fit ended at CDo = 51, docs/identify.md)
DEFAULT_FIT = "CLo,CNr"
DEFAULT_WINDOW_S = 0.5


def is_sensor_log(path: str | Path) -> bool:
    """Whether ``path`` is a sensor log (its first line the format's magic line, or a header with the
    IMU's columns) rather than a track."""
    try:
        with open(path) as fh:
            for line in fh:
                s = line.strip()
                if not s:
                    continue
                if s == _MAGIC:
                    return True
                if s.startswith("#"):
                    continue
                return "gx" in [c.strip() for c in s.split(",")]
    except OSError:
        return False
    return False


def one_log_start(flight: SensorFlight, spec: SensorSpec, *, coefficients: tuple[str, ...], model, disc, air,
                  pool: Executor | None = None, log=None, priors: Mapping[str, tuple[float, float]] | None = None
                  ) -> dict[str, float]:
    """A throw's start for the joint fit: its own fit (:func:`.imufit.fit_sensor_flight`) from
    :func:`.imufit.guess_start`, a MAP fit under ``priors``; ``pool``: a process executor the fit's starts run
    in (None: here)."""
    fit = fit_sensor_flight(flight, spec=spec, guess=guess_start(flight, spec), coefficients=coefficients,
                            model=model, disc=disc, air=air, pool=pool, priors=priors)
    if log:
        log(f"{flight.name}: its own fit, chi2/dof {fit.chi2 / fit.dof:.4g}")
    return dict(zip(fit.names, map(float, fit.values), strict=True))


def log_starts(flights: Sequence[SensorFlight], spec: SensorSpec, *, coefficients: tuple[str, ...], model, disc,
               air, workers: int | None = None, log=None, priors: Mapping[str, tuple[float, float]] | None = None
               ) -> list[dict[str, float]]:
    """:func:`one_log_start` for every throw, in turn, each fit's independent starts (its row periods, then
    its spin phases) spread over ``workers`` processes.

    Args:
        flights: the throws.
        spec: the sensor's declared facts.
        coefficients: the coefficients each own fit frees beside the release.
        model: the declared model.
        disc: the disc (None: the thesis's Ultrastar).
        air: the air (None: standard, still).
        workers: processes (default: the machine's cores; 1: in this process). Each start is the same
            computation in any process (one BLAS thread, no shared state) and the starts' results are read
            in their order, so the throws' starts do not depend on ``workers``.
        log: a callable taking a line of progress, or None.
        priors: Gaussian priors ``name -> (mean, std)`` on each own fit's parameters (those the joint fit
            takes, :func:`sensor_priors`), so that the starts are MAP fits under the priors the loop uses.

    Returns:
        Per throw, in the order given, its start by parameter name.

    Raises:
        ValueError: ``workers`` below 1.
    """
    if workers is None:
        workers = os.cpu_count() or 1
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers!r}")
    kw = dict(coefficients=tuple(coefficients), model=model, disc=disc, air=air, log=log, priors=priors)
    if workers == 1:
        return [one_log_start(f, spec, **kw) for f in flights]
    # spawn, not fork: a forked numba or BLAS thread pool is not safe to reuse
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        return [one_log_start(f, spec, pool=pool, **kw) for f in flights]


def _read(path: str) -> tuple[tuple[SensorFlight, ...], SensorSpec]:
    slog = read_sensor_log(path)
    if slog.sensor is None:
        raise DataError(f"{path}: the log declares no sensor (no '# sensor:' line); convert a raw log with "
                        "frisbee-gym import-log, which writes it", line=None, column=None)
    for f in slog.flights:
        if f.release_row is None or f.impact_row is None:
            raise DataError(f"{path}: flight {f.name!r} has no release_row or impact_row in its '# flight:' line",
                            line=None, column=None)
    return slog.flights, slog.sensor


#: the tracks' release-prior keys as a log's parameters (a log has no "vz": its release is speed and angles)
_RELEASE_AS = {"height": ("height",), "spin": ("spin",), "wobble": ("wobble_x", "wobble_y")}


def sensor_priors(prior: str | None, release: str | None, coefficients: tuple[str, ...]) -> dict:
    """``--prior`` and ``--prior-release`` as the sensor fits' priors (``name -> (mean, std)``): the
    coefficients fitted, and ``height``, ``spin`` (clockwise from above > 0), ``wobble`` (both body rates).

    Raises:
        ValueError: a release key a log has no parameter for (``vz``), or a malformed prior.
    """
    pri = parse_priors(prior, release)
    out = {k: v for k, v in pri.coefficients.items() if k in coefficients}
    for k, v in pri.release.items():
        if k not in _RELEASE_AS:
            raise ValueError(f"--prior-release {k}: not a parameter of a sensor log's release; use "
                             f"{', '.join(_RELEASE_AS)}")
        out.update({n: v for n in _RELEASE_AS[k]})
    return out


def run_sensor_logs(args, *, effects, disc, log) -> int:
    """The ``identify`` command on sensor logs (``args`` as :func:`.cli.build_parser` parses them)."""
    try:
        coefficients = parse_fit(args.fit or DEFAULT_FIT)
        bad = [e for e in (effects or ()) if e not in candidates()]
        if bad:
            raise ValueError(f"effect {bad[0]!r} is not fitted on sensor logs; choose from {', '.join(candidates())}")
        priors = sensor_priors(args.prior, args.prior_release, coefficients)
        flights, spec = _read(args.flights)
        held = _read(args.holdout)[0] if args.holdout else None
    except (DataError, ValueError) as exc:
        print(f"frisbee-gym identify: error: {exc}", file=sys.stderr)
        return 2
    window = args.holdout_window if args.holdout_window is not None else DEFAULT_WINDOW_S
    kw = dict(model=args.model, disc=disc, air=None)
    starts = log_starts(flights, spec, coefficients=coefficients, log=log, priors=priors, **kw)
    idn = identify_sensor_logs(flights, spec=spec, starts=starts, coefficients=coefficients, effects=effects,
                               window_s=window, log=log, priors=priors, **kw)
    rep = sensor_report(idn, flights, model=args.model)
    if held is not None:
        rep["holdout"] = holdout_logs(idn, held)
    rep = clean_json(rep)
    print(format_sensor_table(rep))
    if args.report:
        write_report(rep, args.report)
    if args.plot:
        plot_sensor_loop(idn, flights, args.plot)
    return 0
