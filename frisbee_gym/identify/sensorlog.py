"""Onboard sensor logs: the ``flight,t,ax,ay,az,gx,gy,gz,p`` CSV, its reader and writer, and the
converter from the flatball-ins logger's raw files.

The format (one header line, comma separated)::

    # frisbee-gym sensor log 1
    # sensor: {"accel_range": 156.9, ...}            <- SensorSpec, JSON (optional)
    # flight: {"name": "001-rb", "rest": [[312, 612]], "release_row": 100, ...}   <- per flight (optional)
    flight,t,ax,ay,az,gx,gy,gz,p
    001-rb,,-0.258,-0.469,10.09,-0.0024,0.0,0.0,94948.19

* ``ax, ay, az``: the specific force (what an accelerometer measures: acceleration minus gravity), m/s^2;
  ``gx, gy, gz``: the angular velocity, rad/s; both in the **sensor's frame** (right-handed, as logged).
  ``p``: the barometer's pressure, Pa.
* Any channel may be empty (or ``nan``): not measured in that row. A row with every channel empty is a
  missing sample that keeps its place in time.
* ``t`` (s) may be empty in every row of a flight: the log has **no clock**. Its rows are then equally
  spaced samples, row ``k`` at ``k * sample_period``, with the period unknown within the bounds the
  sensor line declares (:class:`SensorSpec`); with a clock, times must increase strictly.
* Rows of one flight are contiguous and in order. ``#`` lines are comments; the two kinds above carry
  what the converter knew, so that a converted log needs nothing more than the disc to be identified.

Errors raise :class:`~frisbee_gym.identify.data.DataError` (a ``ValueError``) naming the line and column.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .data import DataError, read_text

SENSOR_COLUMNS = ("flight", "t", "ax", "ay", "az", "gx", "gy", "gz", "p")
CHANNELS = SENSOR_COLUMNS[2:]
G0 = 9.80665  # m/s^2 per g: the unit of the accelerometer's datasheet sensitivity (mg/LSB)
_MISSING = {"", "nan", "NaN", "NAN", "na", "NA"}
_MAGIC = "# frisbee-gym sensor log 1"


@dataclass(frozen=True)
class SensorSpec:
    """What is known about the logger, declared (from its firmware and datasheets), not fitted.

    Attributes:
        accel_range: accelerometer full scale per axis, m/s^2 (it saturates there).
        gyro_range: gyroscope full scale per axis, rad/s.
        sample_period: (low, high) bounds of the row period, s, when the log has no clock.
        imu_rate_hz: the IMU's output data rate (its filters run at this rate), Hz.
        accel_lowpass_hz: -3 dB frequency of the accelerometer's digital low-pass, Hz (None: none).
        gyro_lowpass_hz: -3 dB frequency of the gyroscope's digital low-pass chain, Hz (None: none).
        baro_every: rows per barometer reading, nominal (the value is held in between); 1: every row.
        baro_period: (low, high) bounds of the barometer task's period, s (None: unknown).
        baro_iir: the barometer's IIR coefficient c: each reading moves the output by 1/(c + 1) of the
            way to the new value (0: no filter).
        sensor_z_up: +1 if the sensor's z axis points along the disc's top normal, -1 if the board is
            mounted upside down (z to the disc's bottom).
        remap: how the logged axes come from the chip's, as text (documentation only).
    """

    accel_range: float
    gyro_range: float
    sample_period: tuple[float, float]
    imu_rate_hz: float
    accel_lowpass_hz: float | None = None
    gyro_lowpass_hz: float | None = None
    baro_every: int = 1
    baro_period: tuple[float, float] | None = None
    baro_iir: int = 0
    sensor_z_up: int = 1
    remap: str = ""

    def __post_init__(self) -> None:
        for k in ("accel_range", "gyro_range", "imu_rate_hz"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"sensor {k} must be a positive number, got {v!r}")
        lo, hi = (float(x) for x in self.sample_period)
        if not (0 < lo <= hi and math.isfinite(hi)):
            raise ValueError(f"sensor sample_period must be 0 < low <= high, got {self.sample_period!r}")
        object.__setattr__(self, "sample_period", (lo, hi))
        if self.baro_period is not None:
            blo, bhi = (float(x) for x in self.baro_period)
            if not (0 < blo <= bhi and math.isfinite(bhi)):
                raise ValueError(f"sensor baro_period must be 0 < low <= high, got {self.baro_period!r}")
            object.__setattr__(self, "baro_period", (blo, bhi))
        for k in ("accel_lowpass_hz", "gyro_lowpass_hz"):
            v = getattr(self, k)
            if v is not None and not (math.isfinite(v) and 0 < v < self.imu_rate_hz / 2):
                raise ValueError(f"sensor {k} must lie in (0, imu_rate_hz / 2), got {v!r}")
        if int(self.baro_every) != self.baro_every or self.baro_every < 1:
            raise ValueError(f"sensor baro_every must be a whole number >= 1, got {self.baro_every!r}")
        if int(self.baro_iir) != self.baro_iir or self.baro_iir < 0:
            raise ValueError(f"sensor baro_iir must be a whole number >= 0, got {self.baro_iir!r}")
        if self.sensor_z_up not in (1, -1):
            raise ValueError(f"sensor sensor_z_up must be +1 or -1, got {self.sensor_z_up!r}")

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> SensorSpec:
        d = json.loads(text)
        if not isinstance(d, dict):
            raise ValueError("a sensor line holds a JSON object")
        known = set(cls.__dataclass_fields__)
        extra = sorted(set(d) - known)
        if extra:
            raise ValueError(f"unknown sensor key(s) {', '.join(extra)}")
        for k in ("sample_period", "baro_period"):
            if d.get(k) is not None:
                d[k] = tuple(d[k])
        return cls(**d)


#: The flatball-ins logger (misc-protolabs/flatball-ins, ``dev/flatball-ahrs/src``; the facts and their
#: file and line in tests/data/flatball-ins/SOURCE.md): ISM330DHCX at 104 Hz, +-16 g with LPF2 at
#: ODR/100, +-4000 deg/s with LPF1 (33 Hz); rows at 10 ms + work (11-14.5 ms from the barometer's
#: 7-9 rows per 100-105 ms task period); BMP390 read once per 10 Hz task, IIR coefficient 7.
FLATBALL_INS = SensorSpec(
    accel_range=16 * G0,
    gyro_range=math.radians(4000.0),
    sample_period=(0.0110, 0.0145),
    imu_rate_hz=104.0,
    accel_lowpass_hz=104.0 / 100,
    gyro_lowpass_hz=33.0,
    baro_every=8,
    baro_period=(0.100, 0.105),
    baro_iir=7,
    sensor_z_up=-1,
    remap="logged (x, y, z) = chip (y, x, -z) (app.cpp l. 205-206)",
)


@dataclass(frozen=True)
class SensorFlight:
    """One flight's onboard measurements.

    Attributes:
        name: the flight's name.
        data: (M, 7) channels ``ax ay az`` (m/s^2), ``gx gy gz`` (rad/s), ``p`` (Pa), sensor frame; NaN =
            not measured.
        t: (M,) sample times, s, or None (no clock: row k at k x the sample period).
        rest: row ranges ``(start, stop)`` where the disc lies still: the sensors' noise and bias.
        release_row: the row where the disc leaves the hand (the end of the spin-up), or None.
        impact_row: the last row of free flight before the landing, or None.
        info: what else the converter recorded (source file, raw idx of row 0, dropped rows ...).
    """

    name: str
    data: np.ndarray
    t: np.ndarray | None = None
    rest: tuple[tuple[int, int], ...] = ()
    release_row: int | None = None
    impact_row: int | None = None
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        d = np.asarray(self.data, dtype=float)
        if d.ndim != 2 or d.shape[1] != len(CHANNELS):
            raise ValueError(f"flight {self.name!r}: data must be (M, {len(CHANNELS)}), got {d.shape}")
        object.__setattr__(self, "data", d)
        m = d.shape[0]
        if self.t is not None:
            t = np.asarray(self.t, dtype=float)
            if t.shape != (m,) or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
                raise ValueError(f"flight {self.name!r}: t must be ({m},) finite and strictly increasing")
            object.__setattr__(self, "t", t)
        rest = tuple((int(a), int(b)) for a, b in self.rest)
        for a, b in rest:
            if not 0 <= a < b <= m:
                raise ValueError(f"flight {self.name!r}: rest rows {a}-{b} lie outside 0-{m}")
        object.__setattr__(self, "rest", rest)
        for k in ("release_row", "impact_row"):
            v = getattr(self, k)
            if v is not None and not 0 <= int(v) < m:
                raise ValueError(f"flight {self.name!r}: {k} {v} lies outside 0-{m - 1}")
        if self.release_row is not None and self.impact_row is not None and self.impact_row <= self.release_row:
            raise ValueError(f"flight {self.name!r}: impact_row {self.impact_row} is not after release_row "
                             f"{self.release_row}")

    @property
    def n_rows(self) -> int:
        return int(self.data.shape[0])

    def channel(self, name: str) -> np.ndarray:
        """(M,) one channel by its column name (``ax`` ... ``p``)."""
        if name not in CHANNELS:
            raise ValueError(f"unknown channel {name!r}; channels are {', '.join(CHANNELS)}")
        return self.data[:, CHANNELS.index(name)]

    @property
    def rest_mask(self) -> np.ndarray:
        """(M,) bool: rows at rest."""
        m = np.zeros(self.n_rows, dtype=bool)
        for a, b in self.rest:
            m[a:b] = True
        return m

    def meta(self) -> dict:
        """The flight's ``# flight:`` line as a dict."""
        return {"name": self.name, "rest": [list(r) for r in self.rest], "release_row": self.release_row,
                "impact_row": self.impact_row, **self.info}


@dataclass(frozen=True)
class SensorLog:
    """The flights of a sensor log and the sensor they were measured with (None: not declared)."""

    flights: tuple[SensorFlight, ...]
    sensor: SensorSpec | None = None
    source: str = ""

    @property
    def names(self) -> list[str]:
        return [f.name for f in self.flights]

    @property
    def n_flights(self) -> int:
        return len(self.flights)

    def flight(self, name: str) -> SensorFlight:
        for f in self.flights:
            if f.name == name:
                return f
        raise KeyError(f"no flight {name!r} in this log; flights: {', '.join(self.names)}")


# ----------------------------------------------------------------------------------------------
# writing and reading the format


def write_sensor_log(path: str | Path, log: SensorLog) -> None:
    """Write ``log`` in the sensor-log format (module docstring), 9 significant digits."""
    with open(path, "w", newline="") as fh:
        fh.write(_MAGIC + "\n")
        if log.sensor is not None:
            fh.write(f"# sensor: {log.sensor.to_json()}\n")
        for f in log.flights:
            fh.write(f"# flight: {json.dumps(f.meta(), sort_keys=True)}\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(SENSOR_COLUMNS)
        for f in log.flights:
            for k in range(f.n_rows):
                t = "" if f.t is None else f"{f.t[k]:.9g}"
                w.writerow([f.name, t] + ["" if not math.isfinite(v) else f"{v:.9g}" for v in f.data[k]])


def _number(text: str, line: int, column: str) -> float:
    s = text.strip()
    if s in _MISSING:
        return math.nan
    try:
        v = float(s)
    except ValueError:
        raise DataError(f"not a number: {s!r}", line=line, column=column) from None
    if math.isinf(v):
        raise DataError(f"infinite value {s!r}", line=line, column=column)
    return v


def _meta_line(text: str, line: int) -> tuple[str, object] | None:
    """``# key: value`` -> (key, parsed) for the keys ``sensor`` and ``flight``; None for other comments."""
    body = text.lstrip()[1:].strip()
    key, sep, value = body.partition(":")
    key = key.strip()
    if not sep or key not in ("sensor", "flight"):
        return None
    try:
        if key == "sensor":
            return key, SensorSpec.from_json(value)
        d = json.loads(value)
    except (ValueError, TypeError) as exc:
        raise DataError(f"bad {key} line: {exc}", line=line, column=None) from None
    if not isinstance(d, dict) or not isinstance(d.get("name"), str):
        raise DataError("a flight line holds a JSON object with a 'name'", line=line, column=None)
    return key, d


def read_sensor_log(source: str | Path | io.TextIOBase) -> SensorLog:
    """Read a sensor log (module docstring) into a :class:`SensorLog`.

    Raises:
        DataError: an unknown header, a row with the wrong number of fields, a value that is not a number
            or is infinite, an empty flight name, a flight whose rows are split, a flight with ``t`` in some
            rows and not in others, times that do not increase, a bad ``# sensor:`` / ``# flight:`` line
            or one that names no flight of the file, or a file without data rows.
    """
    text, name = read_text(source)
    sensor: SensorSpec | None = None
    metas: dict[str, tuple[dict, int]] = {}
    header_line = None
    rows: dict[str, list[tuple[int, float, list[float]]]] = {}
    last_flight = None
    for lineno, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip():
            continue
        if raw.lstrip().startswith("#"):
            meta = _meta_line(raw, lineno)
            if meta is None:
                continue
            if meta[0] == "sensor":
                if sensor is not None:
                    raise DataError("a second sensor line", line=lineno)
                sensor = meta[1]
            else:
                d = meta[1]
                if d["name"] in metas:
                    raise DataError(f"a second flight line for {d['name']!r}", line=lineno)
                metas[d["name"]] = (d, lineno)
            continue
        r = next(csv.reader([raw]))
        if header_line is None:
            if tuple(h.strip().lower() for h in r) != SENSOR_COLUMNS:
                raise DataError(f"header {raw.strip()!r} is not {','.join(SENSOR_COLUMNS)!r}", line=lineno)
            header_line = lineno
            continue
        if len(r) != len(SENSOR_COLUMNS):
            col = SENSOR_COLUMNS[len(r)] if len(r) < len(SENSOR_COLUMNS) else "(extra field)"
            raise DataError(f"expected {len(SENSOR_COLUMNS)} fields, found {len(r)}", line=lineno, column=col)
        fl = r[0].strip()
        if not fl:
            raise DataError("empty flight name", line=lineno, column="flight")
        if fl != last_flight and fl in rows:
            raise DataError(f"flight {fl!r} continues after another flight's rows; a flight's rows are "
                            "contiguous", line=lineno, column="flight")
        last_flight = fl
        t = _number(r[1], lineno, "t")
        vals = [_number(v, lineno, c) for v, c in zip(r[2:], CHANNELS, strict=True)]
        rows.setdefault(fl, []).append((lineno, t, vals))
    if header_line is None:
        raise DataError(f"no header: expected {','.join(SENSOR_COLUMNS)!r}", line=1)
    if not rows:
        raise DataError("no data rows after the header", line=header_line + 1)
    for fl, (_, lineno) in metas.items():
        if fl not in rows:
            raise DataError(f"flight line names {fl!r}, which has no rows", line=lineno)
    flights = [_flight(fl, rr, metas.get(fl, ({}, 0))) for fl, rr in rows.items()]
    return SensorLog(flights=tuple(flights), sensor=sensor, source=name)


def _flight(fl: str, rr: list, meta: tuple[dict, int]) -> SensorFlight:
    lines = np.array([r[0] for r in rr])
    t = np.array([r[1] for r in rr])
    data = np.array([r[2] for r in rr], dtype=float)
    has_t = np.isfinite(t)
    if has_t.any() and not has_t.all():
        k = int(np.argmin(has_t)) if has_t[0] else int(np.argmax(has_t))
        raise DataError(f"flight {fl!r}: t is given in some rows and empty in others (all or none)",
                        line=int(lines[k]), column="t")
    if has_t.all():
        bad = np.nonzero(np.diff(t) <= 0)[0]
        if bad.size:
            raise DataError(f"flight {fl!r}: t does not increase", line=int(lines[bad[0] + 1]), column="t")
    d, mline = meta
    info = {k: v for k, v in d.items() if k not in ("name", "rest", "release_row", "impact_row")}
    try:
        return SensorFlight(name=fl, data=data, t=t if has_t.all() else None,
                            rest=tuple(tuple(x) for x in d.get("rest", ())), release_row=d.get("release_row"),
                            impact_row=d.get("impact_row"), info=info)
    except (ValueError, TypeError) as exc:
        raise DataError(str(exc), line=mline or int(lines[0]), column=None) from None


# ----------------------------------------------------------------------------------------------
# the flatball-ins converter

#: flatball-ins raw columns: canonical name -> the spellings seen (001 spells the gyro gx, gy, gz)
_FB_COLUMNS = {
    "idx": ("idx",), "p": ("patm-pa", "patm"),
    "ax": ("acc-x", "ax"), "ay": ("acc-y", "ay"), "az": ("acc-z", "az"),
    "gx": ("gyro-x", "gx"), "gy": ("gyro-y", "gy"), "gz": ("gyro-z", "gz"),
}
#: every header name of the raw files (both spellings), to find a data row glued onto one of them
_FB_NAMES = (
    "idx", "batt-v", "patm-pa", "amb-temp-degc", "acc-x", "acc-y", "acc-z", "gyro-x", "gyro-y", "gyro-z", "gx",
    "gy", "gz", "mag-x", "mag-y", "mag-z", "roll", "pitch", "yaw", "qw", "qx", "qy", "qz", "fe-acc-x", "fe-acc-y",
    "fe-acc-z", "fl-acc-x", "fl-acc-y", "fl-acc-z", "ahrs_accel_err", "ahrs_accel_recovery_trig", "ahrs_mag_err",
    "ahrs_mag_recovery_trig", "ahrs_flgs",
)
_GLUED = re.compile(r"^(?P<name>[a-z_-]+?)(?P<rest>[-+]?\d.*)$")
SPIN_RUN_DPS = 1500.0  # a throw's spin: no in-hand motion of these logs exceeds about 900 deg/s
STEADY = 0.01  # release: the first row whose spin changes by less than 1 % to the next
COLLAPSE = 0.01  # impact: the first row after release whose spin drops by more than 1 % to the next
STILL_DPS = 2.0  # at rest: |gyro| below this (the logs' rest reads 0.3-0.6 deg/s)
REST_MIN_ROWS = 50
SETTLE_ROWS = 60  # rows after the disc stops before its rest counts: 5 time constants of the 1 Hz low-pass


@dataclass(frozen=True)
class _RawRows:
    idx: np.ndarray  # (R,) int
    values: np.ndarray  # (R, 7) ax..p in SI
    lines: np.ndarray  # (R,) file line of each row
    notes: tuple[str, ...]


def _fb_header(lines: list[str]) -> tuple[list[str], int, list[str]]:
    """The header names, the index of the first data line, and notes (a glued row dropped)."""
    if not lines:
        raise DataError("empty file: expected a flatball-ins header starting 'idx,'", line=1)
    toks = [t.strip().lower() for t in lines[0].split(",")]
    if toks[0] != "idx":
        raise DataError(f"not a flatball-ins header (first field {toks[0]!r}, expected 'idx')", line=1,
                        column="idx")
    for i, tok in enumerate(toks):
        if tok in _FB_NAMES:
            continue
        m = _GLUED.match(tok)
        if m and m.group("name") in _FB_NAMES:  # a data row glued onto a header name
            if len(lines) < 2 or not lines[1].startswith(","):
                raise DataError(f"header field {tok!r}: a data row is glued on, but line 2 does not continue "
                                "the header", line=1, column=tok)
            header = toks[:i] + [m.group("name")] + [t.strip().lower() for t in lines[1].split(",")[1:]]
            return header, 2, [f"line 1: a data row glued into the header after {m.group('name')!r} "
                               f"(idx {m.group('rest').split(',')[0]}) was dropped"]
        raise DataError(f"unknown header field {tok!r}", line=1, column=tok)
    return toks, 1, []


def _fb_rows(path: Path) -> _RawRows:
    text, _ = read_text(path)
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    header, first, notes = _fb_header(lines)
    col = {}
    for canon, names in _FB_COLUMNS.items():
        hit = [i for i, h in enumerate(header) if h in names]
        if not hit:
            raise DataError(f"header lacks the column {names[0]!r}", line=1, column=names[0])
        col[canon] = hit[0]
    n = len(header)
    idx, vals, linenos = [], [], []
    scale = {"ax": G0, "ay": G0, "az": G0, "gx": math.pi / 180, "gy": math.pi / 180, "gz": math.pi / 180, "p": 1.0}
    for k in range(first, len(lines)):
        lineno = k + 1
        r = lines[k].split(",")
        if len(r) != n:
            if k == len(lines) - 1:  # a torn final write (the logger stops mid-row)
                notes.append(f"line {lineno}: the last line has {len(r)} fields, not {n}: a torn final write, "
                             "dropped")
                break
            raise DataError(f"expected {n} fields, found {len(r)}", line=lineno,
                            column=header[min(len(r), n - 1)] if len(r) < n else "(extra field)")
        try:
            i = int(r[col["idx"]])
        except ValueError:
            raise DataError(f"idx is not a whole number: {r[col['idx']]!r}", line=lineno, column="idx") from None
        row = []
        for c in CHANNELS:
            name = header[col[c]]
            v = _number(r[col[c]], lineno, name)
            if math.isnan(v):
                raise DataError("missing value", line=lineno, column=name)
            row.append(v * scale[c])
        idx.append(i)
        vals.append(row)
        linenos.append(lineno)
    if not idx:
        raise DataError("no data rows after the header", line=first + 1)
    return _RawRows(np.array(idx), np.array(vals), np.array(linenos), tuple(notes))


def _fb_regularize(raw: _RawRows, spec: SensorSpec) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Rows on the idx grid: a repeated identical row dropped, a skipped idx an empty row. Returns (values
    (M, 7), file line per row or 0, notes). (Rows repeating the previous row's six IMU values occur at rest
    only, where the low-passed noise is below one LSB; none in flight: they are kept as measured.)"""
    notes = []
    idx, vals, lines = raw.idx, raw.values, raw.lines
    keep = np.ones(len(idx), dtype=bool)
    for k in range(1, len(idx)):
        step = idx[k] - idx[k - 1]
        if step == 0:
            if not np.array_equal(vals[k], vals[k - 1]):
                raise DataError(f"idx {idx[k]} repeats with different values", line=int(lines[k]), column="idx")
            keep[k] = False
            notes.append(f"line {lines[k]}: idx {idx[k]} repeated, dropped")
        elif step < 0:
            raise DataError(f"idx goes back from {idx[k - 1]} to {idx[k]}", line=int(lines[k]), column="idx")
        elif step > 1:
            notes.append(f"line {lines[k]}: idx skips from {idx[k - 1]} to {idx[k]}: {step - 1} empty row(s)")
    idx, vals, lines = idx[keep], vals[keep], lines[keep]
    m = int(idx[-1] - idx[0]) + 1
    out = np.full((m, len(CHANNELS)), np.nan)
    out_lines = np.zeros(m, dtype=int)
    pos = idx - idx[0]
    out[pos] = vals
    out_lines[pos] = lines
    lim = np.array([spec.accel_range] * 3 + [spec.gyro_range] * 3) * 1.01
    over = np.abs(out[:, :6]) > lim
    if over.any():
        k, c = np.argwhere(over)[0]
        raise DataError(f"{CHANNELS[c]} = {out[k, c]:.6g} lies beyond the sensor's range +-{lim[c] / 1.01:.6g}",
                        line=int(out_lines[k]), column=CHANNELS[c])
    return out, out_lines, notes


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) of each run of True."""
    d = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.nonzero(d == 1)[0].tolist(), np.nonzero(d == -1)[0].tolist(), strict=True))


def find_throw(values: np.ndarray) -> tuple[int, int]:
    """(release row, impact row) of the throw in rows of ``ax..p`` (SI, sensor frame; NaN = empty).

    The throw is the longest run of rows whose spin (|gz|, the disc axis) exceeds :data:`SPIN_RUN_DPS`
    (empty rows bridged). Release: the first row of the run whose spin changes by less than :data:`STEADY`
    to the next (the spin-up from about 600 to 3300 deg/s in a few rows has ended). Impact: the first
    later row whose spin drops by more than :data:`COLLAPSE` to the next (25 x the in-flight decay of
    these logs); the accelerometer's spike is smeared by its 1 Hz low-pass and lags.

    Raises:
        ValueError: no spin run, or no release or impact in it.
    """
    gz = np.abs(values[:, CHANNELS.index("gz")])
    ok = np.isfinite(gz)
    spin = np.interp(np.arange(len(gz)), np.nonzero(ok)[0], gz[ok]) if ok.any() else gz
    runs = _runs(spin > math.radians(SPIN_RUN_DPS))
    if not runs:
        raise ValueError(f"no throw: the spin never exceeds {SPIN_RUN_DPS:.0f} deg/s")
    a, b = max(runs, key=lambda r: r[1] - r[0])
    rel = np.abs(np.diff(spin[a:b])) / spin[a:b - 1]
    steady = np.nonzero(rel < STEADY)[0]
    if not steady.size:
        raise ValueError(f"no release: the spin never steadies in rows {a}-{b}")
    release = a + int(steady[0])
    drop = (spin[release + 1:b] - spin[release:b - 1]) / spin[release:b - 1] < -COLLAPSE
    if not drop.any():
        if b == len(spin):
            raise ValueError(f"no impact: the log ends in flight (row {b - 1})")
        return release, b - 1
    return release, release + int(np.argmax(drop))


def find_rest(values: np.ndarray, start: int, *, max_rows: int = 300) -> tuple[int, int] | None:
    """The first stretch after ``start`` where the disc lies still: |gyro| below :data:`STILL_DPS` for at
    least :data:`REST_MIN_ROWS` rows, begun :data:`SETTLE_ROWS` rows late (the accelerometer's low-pass
    settles), at most ``max_rows`` long. None if there is none."""
    g = np.linalg.norm(values[:, 3:6], axis=1)
    still = ~(g >= math.radians(STILL_DPS))  # empty (NaN) rows count as still
    for a, b in _runs(still[start:]):
        a, b = a + start + SETTLE_ROWS, b + start
        if b - a >= REST_MIN_ROWS:
            return a, min(b, a + max_rows)
    return None


def convert_flatball_ins(path: str | Path, *, pre_rows: int = 100, spec: SensorSpec = FLATBALL_INS,
                         name: str | None = None) -> SensorFlight:
    """One flatball-ins raw log -> a :class:`SensorFlight` named after the file.

    Units converted to SI (g -> m/s^2 with g0 = 9.80665, deg/s -> rad/s, Pa kept); the axes kept as logged
    (the firmware's remap, :data:`FLATBALL_INS`). Defects handled: a data row glued into the header (dropped),
    001's gyro spelling, a repeated idx with the same values (dropped), a skipped idx (an empty row keeps
    the time), a torn final line (dropped). Kept: from
    ``pre_rows`` rows before the release to the end of the at-rest stretch after the landing (marked as
    ``rest``, the noise and bias yardstick), so that row 0 is the first kept row.

    Raises:
        DataError: any other defect, naming the line and column.
        ValueError: no throw or no rest after it.
    """
    path = Path(path)
    raw = _fb_rows(path)
    values, lines, notes = _fb_regularize(raw, spec)
    release, impact = find_throw(values)
    rest = find_rest(values, impact + 1)
    if rest is None:
        raise ValueError(f"{path}: the disc never lies still after the landing at row {impact}")
    a = max(0, release - pre_rows)
    b = rest[1]
    kept = values[a:b]
    per_baro = rows_per_reading(kept[:, CHANNELS.index("p")])
    info = {"source": path.name, "format": "flatball-ins", "raw_idx0": int(raw.idx[0] + a),
            "raw_line0": int(lines[a]) if lines[a] else None, "notes": list(raw.notes) + notes,
            "rows_per_baro": None if per_baro is None else round(per_baro, 3)}
    return SensorFlight(name=name or path.stem, data=kept, rest=((rest[0] - a, rest[1] - a),),
                        release_row=release - a, impact_row=impact - a, info=info)


def rows_per_reading(p: np.ndarray) -> float | None:
    """The mean number of rows between changes of a held channel (the barometer), from its runs of equal
    values; a run over 1.5 x the median (two equal readings in a row) is left out. None if it never changes."""
    ok = np.isfinite(p)
    change = np.nonzero(np.diff(p[ok]) != 0)[0]
    runs = np.diff(change)
    if runs.size == 0:
        return None
    runs = runs[runs <= 1.5 * np.median(runs)]
    return float(runs.mean())


CONVERTERS = {"flatball-ins": (convert_flatball_ins, FLATBALL_INS)}


def import_logs(paths: list[str | Path], *, fmt: str = "flatball-ins") -> SensorLog:
    """Raw logs -> one :class:`SensorLog`, one flight per file (named after it), with the sensor declared.

    Raises:
        ValueError: an unknown format, two files with the same name, or a file the converter refuses
            (its message starts with the file's path).
    """
    if fmt not in CONVERTERS:
        raise ValueError(f"unknown log format {fmt!r}; formats: {', '.join(CONVERTERS)}")
    convert, spec = CONVERTERS[fmt]
    flights = []
    for p in paths:
        try:
            f = convert(p)
        except DataError as exc:
            err = DataError(f"{p}: {exc}")
            err.line, err.column = exc.line, exc.column
            raise err from None
        except ValueError as exc:
            raise ValueError(f"{p}: {exc}") from None
        if f.name in [g.name for g in flights]:
            raise ValueError(f"{p}: a second file named {f.name!r} (flights are named after their files)")
        flights.append(f)
    return SensorLog(flights=tuple(flights), sensor=spec, source=", ".join(str(p) for p in paths))


def import_log_main(argv: list[str]) -> int:
    """``frisbee-gym import-log RAW.csv [RAW2.csv ...] --format flatball-ins --out LOG.csv``."""
    import argparse

    ap = argparse.ArgumentParser(prog="frisbee-gym import-log",
                                 description="Convert raw onboard logs into one sensor log "
                                 "(flight,t,ax,ay,az,gx,gy,gz,p; SI units, the sensor's frame), one flight per "
                                 "file, named after it, with the sensor's declared facts in its header.")
    ap.add_argument("raw", nargs="+", help="raw log files")
    ap.add_argument("--format", default="flatball-ins", choices=sorted(CONVERTERS), help="the raw format")
    ap.add_argument("--out", required=True, help="the sensor log to write")
    try:
        a = ap.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        log = import_logs(a.raw, fmt=a.format)
    except ValueError as exc:
        print(f"frisbee-gym import-log: error: {exc}", file=sys.stderr)
        return 2
    write_sensor_log(a.out, log)
    for f in log.flights:
        print(f"{f.name}: {f.n_rows} rows, release at row {f.release_row}, impact at row {f.impact_row} "
              f"({f.impact_row - f.release_row} rows of flight), rest rows {f.rest[0][0]}-{f.rest[0][1]}")
    print(f"wrote {a.out}")
    return 0
