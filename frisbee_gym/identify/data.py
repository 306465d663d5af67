"""Reading and validating measured flights.

Two CSV layouts are accepted (comma separated, one header line, ``#`` comment lines ignored):

* centre-of-mass tracks, header ``flight,t,x,y,z``;
* marker tracks, header ``flight,t,marker,x,y,z``: three markers per flight (the thesis's triangular
  array, Sec. 3.3.2), see :data:`MARKER_LAYOUT`.

Positions are metres in the public frame (x downrange, y left, z up), times in seconds. Each of x, y,
z may be missing on its own (``NaN``, ``nan`` or an empty field): a top-view camera gives x and y, a
side camera x and z. A row with all three missing is a missing sample. A row ``x,y,0`` with z seen
only there (at the end of a top-view flight) is the landing: the centre of mass at z = 0 at that
time; it is an ordinary observed coordinate. Rows of one flight need not be contiguous; within a flight, times must be
strictly increasing once sorted (a repeated time is an error). Any error raises :class:`DataError`
naming the line and the column, and nothing is returned: a file is read whole or not at all.

Marker layout (:data:`MARKER_LAYOUT`): three markers on the upper surface of the flight plate, on a
circle about the symmetry axis, 120 degrees apart, labelled in **counter-clockwise** order seen from
above (the side the flight plate's top faces). Their plane lies ``marker_height`` (default 0.015 m)
above the centre of mass along the disc's upward normal. Then, at every time where all three are seen,

    centroid = (m1 + m2 + m3) / 3,   n_up = unit((m2 - m1) x (m3 - m1)),
    p_COM = centroid - marker_height * n_up,

which is exact for any radius of the marker circle. The normal ``n_up`` also gives the disc attitude at
the first sample, which the estimator uses as its starting guess. Marker labels are sorted as text
(so ``1, 2, 3`` or ``a, b, c``); a time with a marker missing counts as a missing COM sample.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .camera import Camera

COM_HEADER = ("flight", "t", "x", "y", "z")
MARKER_HEADER = ("flight", "t", "marker", "x", "y", "z")
MARKER_LAYOUT = (
    "three markers on the upper surface, on a circle about the symmetry axis, 120 deg apart, labelled "
    "counter-clockwise seen from above; marker plane marker_height above the centre of mass"
)
MIN_SAMPLES = 8  # a flight needs this many observed samples to constrain its 11 initial conditions
_MISSING = {"", "nan", "NaN", "NAN", "na", "NA"}


class DataError(ValueError):
    """A measured-flight file that cannot be used; the message names the line and the column."""

    def __init__(self, message: str, *, line: int | None = None, column: str | None = None):
        where = []
        if line is not None:
            where.append(f"line {line}")
        if column is not None:
            where.append(f"column {column!r}")
        super().__init__(f"{', '.join(where)}: {message}" if where else message)
        self.line = line
        self.column = column


@dataclass(frozen=True)
class Flight:
    """One measured flight: sample times and COM positions (NaN where a coordinate is not observed)."""

    name: str
    t: np.ndarray  # (M,) strictly increasing, s
    position: np.ndarray  # (M, 3) public frame, m; NaN rows are missing samples
    normal: np.ndarray | None = None  # (M, 3) disc up-normal from markers, or None

    @property
    def observed_axes(self) -> np.ndarray:
        """(M, 3) bool: which coordinates of each sample are observed."""
        return np.isfinite(self.position)

    @property
    def observed(self) -> np.ndarray:
        """(M,) bool: samples with at least one observed coordinate."""
        return np.any(np.isfinite(self.position), axis=1)

    @property
    def n_observed(self) -> int:
        return int(self.observed.sum())


@dataclass(frozen=True)
class FlightSet:
    """All flights of a file (immutable)."""

    flights: tuple[Flight, ...]
    source: str = ""
    layout: str = "com"  # "com" or "markers"
    outliers: tuple[np.ndarray, ...] = field(default=())  # per flight bool mask, set by flag_outliers
    #: the camera the positions were seen through (:mod:`.camera`); None: an orthographic view
    camera: Camera | None = None

    def __post_init__(self) -> None:
        if self.camera is None:
            return
        for f in self.flights:  # a camera looking down sees x and y; z only where the disc lands
            n_z = int(f.observed_axes[:, 2].sum())
            if n_z > 1:
                raise DataError(f"flight {f.name!r}: a camera's top view has z only at the landing row, but "
                                f"{n_z} samples have z; give --camera for top views only")

    @property
    def n_flights(self) -> int:
        return len(self.flights)

    @property
    def n_samples(self) -> int:
        return sum(f.n_observed for f in self.flights)

    @property
    def n_coordinates(self) -> int:
        """Observed coordinates over all flights (3 per sample for full tracks)."""
        return sum(int(f.observed_axes.sum()) for f in self.flights)

    @property
    def names(self) -> list[str]:
        return [f.name for f in self.flights]


def _parse_float(text: str, line: int, column: str, *, allow_missing: bool) -> float:
    s = text.strip()
    if s in _MISSING:
        if allow_missing:
            return math.nan
        raise DataError("missing value", line=line, column=column)
    try:
        v = float(s)
    except ValueError:
        raise DataError(f"not a number: {s!r}", line=line, column=column) from None
    if math.isnan(v):
        if allow_missing:
            return math.nan
        raise DataError("NaN not allowed here", line=line, column=column)
    if math.isinf(v):
        raise DataError(f"infinite value {s!r}", line=line, column=column)
    return v


def read_text(source) -> tuple[str, str]:
    """The text of a path or an open text stream, and its name for error messages.

    Raises:
        DataError: a path that cannot be read or is not a text file.
    """
    if not isinstance(source, (str, Path)):
        return source.read(), getattr(source, "name", "<stream>")
    path = Path(source)
    try:
        return path.read_text(), str(path)
    except OSError as exc:
        raise DataError(f"cannot read {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise DataError(f"{path} is not a text file") from None


def read_flights(
    source: str | Path | io.TextIOBase, *, marker_height: float = 0.015, max_abs_position: float = 1e4
) -> FlightSet:
    """Read a CSV of measured flights (COM or marker layout, detected from the header).

    Raises:
        DataError: for a missing/unknown header, a row with the wrong number of fields, a value that is
            not a number, infinite, NaN in ``t``, a marker row with a partly missing position, repeated times, an absurd
            position (beyond ``max_abs_position`` m), a flight with fewer than :data:`MIN_SAMPLES`
            observed samples, a marker flight without exactly three markers, or an empty file.
    """
    if not math.isfinite(marker_height):
        raise ValueError(f"marker_height must be finite, got {marker_height!r}")
    text, name = read_text(source)
    rows = list(csv.reader(io.StringIO(text)))
    lines = [(i + 1, r) for i, r in enumerate(rows) if r and not (r[0].lstrip().startswith("#"))]
    lines = [(i, r) for i, r in lines if any(c.strip() for c in r)]
    if not lines:
        raise DataError("empty file: expected a header 'flight,t,x,y,z' or 'flight,t,marker,x,y,z'", line=1)
    hline, header = lines[0]
    header_t = tuple(h.strip().lower() for h in header)
    if header_t == COM_HEADER:
        layout = "com"
    elif header_t == MARKER_HEADER:
        layout = "markers"
    else:
        raise DataError(
            f"header {','.join(header)!r} is neither 'flight,t,x,y,z' nor 'flight,t,marker,x,y,z'",
            line=hline, column=None,
        )
    ncol = len(header_t)
    recs: dict[str, list[tuple[float, str, float, float, float, int]]] = {}
    for lineno, r in lines[1:]:
        if len(r) != ncol:
            col = header_t[min(len(r), ncol - 1)] if len(r) < ncol else "(extra field)"
            raise DataError(f"expected {ncol} fields, found {len(r)}", line=lineno, column=col)
        fl = r[0].strip()
        if not fl:
            raise DataError("empty flight name", line=lineno, column="flight")
        t = _parse_float(r[1], lineno, "t", allow_missing=False)
        marker = r[2].strip() if layout == "markers" else ""
        if layout == "markers" and not marker:
            raise DataError("empty marker label", line=lineno, column="marker")
        off = 3 if layout == "markers" else 2
        xyz = [_parse_float(r[off + k], lineno, c, allow_missing=True) for k, c in enumerate("xyz")]
        nan = [math.isnan(v) for v in xyz]
        if layout == "markers" and any(nan) and not all(nan):  # a COM row may miss any axis on its own
            col = "xyz"[nan.index(True)]
            raise DataError("partly missing marker position (x, y, z must be all present or all NaN)",
                            line=lineno, column=col)
        for k, c in enumerate("xyz"):
            if abs(xyz[k]) > max_abs_position:
                raise DataError(f"position {xyz[k]} m is beyond {max_abs_position} m", line=lineno, column=c)
        recs.setdefault(fl, []).append((t, marker, xyz[0], xyz[1], xyz[2], lineno))
    if not recs:
        raise DataError("no data rows after the header", line=hline + 1)

    flights = []
    for fl, rr in recs.items():
        if layout == "com":
            flights.append(_com_flight(fl, rr))
        else:
            flights.append(_marker_flight(fl, rr, marker_height))
    return FlightSet(flights=tuple(flights), source=name, layout=layout)


def _check_times(fl: str, times: np.ndarray, linenos: np.ndarray, column: str = "t") -> np.ndarray:
    order = np.argsort(times, kind="stable")
    ts = times[order]
    dup = np.nonzero(np.diff(ts) <= 0)[0]
    if dup.size:
        raise DataError(f"flight {fl!r}: time {ts[dup[0] + 1]} repeats", line=int(linenos[order][dup[0] + 1]),
                        column=column)
    return order


def _com_flight(fl: str, rr: list) -> Flight:
    arr = np.array([(r[0], r[2], r[3], r[4]) for r in rr], dtype=float)
    linenos = np.array([r[5] for r in rr])
    order = _check_times(fl, arr[:, 0], linenos)
    arr = arr[order]
    f = Flight(name=fl, t=arr[:, 0].copy(), position=arr[:, 1:].copy())
    if f.n_observed < MIN_SAMPLES:
        raise DataError(f"flight {fl!r} has {f.n_observed} observed samples; at least {MIN_SAMPLES} needed",
                        line=int(linenos[-1]), column="x")
    return f


def _marker_flight(fl: str, rr: list, marker_height: float) -> Flight:
    labels = sorted({r[1] for r in rr})
    if len(labels) != 3:
        raise DataError(f"flight {fl!r} has markers {labels}; exactly three are needed ({MARKER_LAYOUT})",
                        line=int(rr[-1][5]), column="marker")
    times = np.unique(np.array([r[0] for r in rr], dtype=float))
    idx = {t: i for i, t in enumerate(times.tolist())}
    pos = np.full((3, len(times), 3), np.nan)
    seen = np.zeros((3, len(times)), dtype=bool)
    for t, m, x, y, z, lineno in rr:
        k, i = labels.index(m), idx[t]
        if seen[k, i]:
            raise DataError(f"flight {fl!r}: marker {m!r} appears twice at t = {t}", line=lineno, column="t")
        seen[k, i] = True
        pos[k, i] = (x, y, z)
    m1, m2, m3 = pos
    n = np.cross(m2 - m1, m3 - m1)
    nn = np.linalg.norm(n, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        n_up = n / nn[:, None]
    degenerate = np.isfinite(nn) & (nn < 1e-8)
    if np.any(degenerate):
        raise DataError(f"flight {fl!r}: the three markers are collinear at t = {times[degenerate][0]}",
                        line=int(rr[-1][5]), column="marker")
    com = (m1 + m2 + m3) / 3.0 - marker_height * n_up
    f = Flight(name=fl, t=times, position=com, normal=n_up)
    if f.n_observed < MIN_SAMPLES:
        raise DataError(
            f"flight {fl!r} has {f.n_observed} times with all three markers seen; at least {MIN_SAMPLES} needed",
            line=int(rr[-1][5]), column="x")
    return f


def write_flights(path: str | Path, names: list[str], times: list[np.ndarray], positions: list[np.ndarray]) -> None:
    """Write COM tracks in the ``flight,t,x,y,z`` layout (NaN for missing samples)."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COM_HEADER)
        for name, t, p in zip(names, times, positions, strict=True):
            for ti, pi in zip(t, p, strict=True):
                w.writerow([name, f"{ti:.6f}"] + [("nan" if not np.isfinite(v) else f"{v:.6f}") for v in pi])


# ----------------------------------------------------------------------------------------------
# Model-free data checks: noise level and outliers, from the data alone


def _segments(mask: np.ndarray) -> list[np.ndarray]:
    """Index runs of consecutive True entries."""
    idx = np.nonzero(mask)[0]
    if idx.size == 0:
        return []
    cuts = np.nonzero(np.diff(idx) > 1)[0] + 1
    return np.split(idx, cuts)


def noise_sigma(flights: FlightSet | list[Flight], exclude: tuple[np.ndarray, ...] | None = None, *,
                robust: bool = True) -> float:
    """Per-axis measurement noise (m) estimated from the data alone.

    Fourth differences of consecutive observed samples, per axis on that axis's observed samples
    (so a top view gives the x, y noise; a lone landing z gives nothing): for white noise of standard deviation s, the
    fourth difference has variance 70 s^2, and a smooth flight contributes only ``x'''' dt^4`` (about
    1e-8 m at 200 Hz). Returns 0.0 when there are too few consecutive samples.

    Args:
        flights: the flights.
        exclude: per flight, samples to leave out (the outlier masks of :func:`flag_outliers`); a
            fourth difference never spans a left-out sample.
        robust: ``True`` (default): 1.4826 x the median absolute deviation, so outliers do not inflate
            it; the scale of the fit's robust loss and of the outlier test. ``False``: the root mean
            square, ``sqrt(mean(d4^2) / 70)``, the rms that a fit at the noise reaches, and so the
            yardstick for a fit's rms where the noise has heavier tails than a Gaussian's (the shotshaper
            drives: 22.7 mm per axis against the robust 19.9 mm). Flag the outliers first: one gross
            outlier moves it.
    """
    fl = flights.flights if isinstance(flights, FlightSet) else flights
    vals = []
    for i, f in enumerate(fl):
        for a in range(3):
            ok = f.observed_axes[:, a].copy()
            if exclude is not None and len(exclude) > i:
                ok &= ~exclude[i]
            for seg in _segments(ok):
                if len(seg) >= 5:
                    vals.append(np.diff(f.position[seg, a], n=4))
    if not vals:
        return 0.0
    v = np.concatenate(vals)
    if not robust:
        return float(math.sqrt(float(np.mean(v * v)) / 70.0))
    return float(1.4826 * np.median(np.abs(v - np.median(v))) / math.sqrt(70.0))


def noise_level(flights: FlightSet) -> float:
    """The rms a fit at the noise reaches, in the units of a fit's ``rms_m`` (per used sample, over its
    observed coordinates): the per-axis noise as an rms (:func:`noise_sigma`, ``robust=False``) times
    sqrt(observed coordinates / samples), both counted without the flagged outliers (sqrt(2) x the
    per-axis noise for a top view, plus its landing rows; sqrt(3) for full tracks)."""
    rms_axis = noise_sigma(flights, flights.outliers or None, robust=False)
    n_coord = n_samp = 0
    for i, f in enumerate(flights.flights):
        keep = ~flights.outliers[i] if flights.outliers else np.ones(len(f.t), dtype=bool)
        n_coord += int(f.observed_axes[keep].sum())
        n_samp += int(f.observed[keep].sum())
    return rms_axis * math.sqrt(n_coord / max(n_samp, 1))


def flag_outliers(flights: FlightSet, *, threshold: float = 8.0, half_window: int = 5) -> FlightSet:
    """Mark isolated spikes as outliers, from the data alone (no model).

    Each observed coordinate is predicted by a quadratic in t through its ``half_window`` neighbours
    on either side where that coordinate is observed (the sample itself left out); a sample is flagged
    when its deviation over its observed coordinates (rms per axis) exceeds ``threshold`` times the
    robust per-axis noise (times the leverage factor) and it is the largest
    deviation in its window. Repeated until nothing more is flagged, so a large spike does not hide
    or condemn its neighbours. Returns a copy with ``outliers`` set (one boolean mask per flight).
    """
    sigma = noise_sigma(flights)
    masks = []
    for f in flights.flights:
        out = np.zeros(len(f.t), dtype=bool)
        if sigma <= 0:
            masks.append(out)
            continue
        for _ in range(200):
            dev = _sample_deviation(f, ~out, half_window)
            bad = dev > threshold * sigma
            if not np.any(bad):
                break
            # keep only local maxima of the deviation
            new = np.zeros_like(bad)
            for i in np.nonzero(bad)[0]:
                lo, hi = max(0, i - half_window), min(len(dev), i + half_window + 1)
                if dev[i] >= np.nanmax(dev[lo:hi]):
                    new[i] = True
            if not np.any(new):
                break
            out |= new
        masks.append(out)
    return replace(flights, outliers=tuple(masks))


def _name_key(name: str) -> tuple:
    """A flight name's sort key: its digit runs as numbers (``throw2`` before ``throw10``)."""
    return tuple((0, int(part), "") if part.isdigit() else (1, 0, part) for part in re.split(r"(\d+)", name) if part)


def in_name_order(flights: FlightSet) -> FlightSet:
    """The flights in the order of their names (digit runs compared as numbers), outlier masks alongside.

    The order of a file's flights is no information, but a joint fit's floating point depends on it (the
    QR's rounding, the shared damping): the loop takes its flights in this order, so that the same
    flights in another order give the same outcome to the last bit. Flights with equal names keep their
    order.

    Args:
        flights: the flights.

    Returns:
        The same set, its flights (and ``outliers``) reordered; ``flights`` itself if already in order.
    """
    order = sorted(range(flights.n_flights), key=lambda i: _name_key(flights.flights[i].name))
    if order == list(range(flights.n_flights)):
        return flights
    return replace(flights, flights=tuple(flights.flights[i] for i in order),
                   outliers=tuple(flights.outliers[i] for i in order) if flights.outliers else ())


def _sample_deviation(f: Flight, keep: np.ndarray, hw: int) -> np.ndarray:
    """Per sample: the rms over its observed coordinates of :func:`_loo_deviation`, NaN if none."""
    dev = np.full((len(f.t), 3), np.nan)
    masks = [f.observed_axes[:, a] & keep for a in range(3)]
    left = [0, 1, 2]
    while left:  # axes observed at the same samples share their neighbours: one pass for them
        group = [b for b in left if np.array_equal(masks[b], masks[left[0]])]
        left = [b for b in left if b not in group]
        dev[:, group] = _loo_deviation(f.t, f.position[:, group], masks[group[0]], hw)
    n = np.sum(np.isfinite(dev), axis=1)
    return np.where(n > 0, np.sqrt(np.nansum(dev ** 2, axis=1) / np.maximum(n, 1)), np.nan)


def _loo_deviation(t: np.ndarray, p: np.ndarray, ok: np.ndarray, hw: int) -> np.ndarray:
    """|p_i - quadratic prediction from neighbours| / sqrt(1 + leverage) per column of p (M, k), NaN
    where not computable."""
    dev = np.full(p.shape, np.nan)
    idx = np.nonzero(ok)[0]
    n = len(idx)
    for k in range(n):
        lo, hi = max(0, k - hw), min(n, k + hw + 1)
        nb = np.concatenate([idx[lo:k], idx[k + 1:hi]])
        if len(nb) < 5:
            continue
        i = idx[k]
        tc = t[nb] - t[i]
        span = max(np.ptp(tc), 1e-12)
        if np.max(np.abs(tc)) > 3.0 * span:  # neighbours far away in time (a gap): skip
            continue
        A = np.vander(tc / span, 3)
        coef, *_ = np.linalg.lstsq(A, p[nb], rcond=None)
        pred = coef[-1]  # value at tc = 0
        AtA_inv = np.linalg.pinv(A.T @ A)
        lev = AtA_inv[-1, -1]
        dev[i] = np.abs(p[i] - pred) / math.sqrt(1.0 + lev)
    return dev
