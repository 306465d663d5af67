"""Synthetic measured flights: a truth model with effects switched on, noise, gaps and outliers.

Used by the tests and the benchmark to check the estimator where the truth is known. All
randomness comes from the ``rng`` / ``seed`` given (``numpy.random.default_rng``); no global state.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from frisbee_gym.physics import (
    COEFFICIENT_NAMES,
    PARAM_INDEX,
    Air,
    Disc,
    get_model,
    param_matrix,
    release_states,
    simulate_batch,
)

from .camera import Camera
from .data import Flight, FlightSet

#: Thesis-like long-flight releases (Sec. 3.3.2, 4.4: about 14 m/s, 50 rad/s; f2302 13.5 m/s, 54 rad/s):
#: (speed m/s, spin rad/s, pitch deg, roll deg, aoa deg, height m).
THESIS_LIKE = (
    (14.0, 50.0, 11.0, 0.0, 5.0, 1.0),
    (13.5, 54.0, 8.0, -4.0, 2.0, 0.9),
    (12.7, 46.5, 14.0, 3.0, 9.0, 1.1),
    (13.0, 48.0, 5.0, 6.0, 0.0, 1.0),
    (12.0, 44.0, 17.0, -2.0, 13.0, 1.2),
)


@dataclass(frozen=True)
class Truth:
    """What made a synthetic data set (for checking a fit)."""

    model: object
    params: np.ndarray  # (P,) parameter row of the truth
    initial: np.ndarray  # (N, 13) public initial states at t = 0
    wind: tuple[float, float, float]
    extra: dict[str, float]
    noise_m: float
    outliers: list[np.ndarray] = field(default_factory=list)  # per flight indices of planted outliers


def make_flights(
    releases=THESIS_LIKE[:3],
    *,
    model="hummel-long",
    wind=(0.0, 0.0, 0.0),
    extra: dict[str, float] | None = None,
    coefficients: dict[str, float] | None = None,
    disc: Disc | None = None,
    rate_hz: float = 200.0,
    t_max: float = 3.0,
    noise_m: float = 0.002,
    keep_ends_m: float | None = None,
    gap_fraction: float = 0.0,
    n_outliers: int = 0,
    outlier_m: float = 0.3,
    seed: int | np.random.Generator = 0,
) -> tuple[FlightSet, Truth]:
    """Fly ``releases`` with the truth model and turn them into 'measured' COM tracks.

    Args:
        releases: rows ``(speed, spin, pitch, roll, aoa, height)`` (see :data:`THESIS_LIKE`).
        model: the truth model (preset or AeroModel; ``table`` models allowed as truth).
        wind: the truth wind, m/s, public frame.
        extra: truth extra-force coefficients by name, e.g. ``{"x_S_S": 0.1}`` (a Magnus force).
        coefficients: truth coefficient overrides, e.g. ``{"CDo": 0.2}``.
        rate_hz: sampling rate; samples run from t = 0 to landing or ``t_max``.
        noise_m: per-axis Gaussian noise, m (the thesis: 1-4 mm rms).
        keep_ends_m: if set, keep only the first and last this-many metres of downrange travel
            (the thesis's long flights, Sec. 3.3.2: 2-3 m at each end).
        gap_fraction: fraction of each flight removed as one contiguous stretch in the middle.
        n_outliers: planted outliers per flight, each ``outlier_m`` in a random direction.
        seed: random seed or generator.
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    m = get_model(model) if isinstance(model, str) else model
    if coefficients:
        m = m.replace(**coefficients)
    if extra:
        m = m.replace(**extra)
    air = Air(wind=tuple(float(w) for w in wind))
    disc = disc or Disc()
    rel = np.atleast_2d(np.asarray(releases, dtype=float))
    y0 = release_states(rel[:, 0], rel[:, 1], rel[:, 2], rel[:, 3], rel[:, 4], rel[:, 5])
    t = np.arange(0.0, t_max + 1e-12, 1.0 / rate_hz)
    P = param_matrix(m, disc, air)
    res = simulate_batch(y0, model=m, params=P, t_eval=t, t_end=t_max, ground=True, rtol=1e-11, atol=1e-11)
    flights, planted = [], []
    for i in range(len(rel)):
        t_land = res.flight_time_s[i] if res.landed[i] else t_max
        keep = t < t_land - 1e-9
        ti = t[keep]
        p = res.states[i, keep, :3].copy()
        p += rng.normal(0.0, noise_m, p.shape)
        if keep_ends_m is not None:
            x = res.states[i, keep, 0]
            far = (x > x[0] + keep_ends_m) & (x < x[-1] - keep_ends_m)
            p[far] = np.nan
        if gap_fraction > 0:
            n = len(ti)
            g = int(gap_fraction * n)
            s = int(rng.integers(n // 4, max(n // 4 + 1, 3 * n // 4 - g)))
            p[s:s + g] = np.nan
        idx = np.array([], dtype=int)
        if n_outliers:
            cand = np.nonzero(np.all(np.isfinite(p), axis=1))[0]
            cand = cand[(cand > 3) & (cand < len(ti) - 3)]
            idx = np.sort(rng.choice(cand, size=min(n_outliers, len(cand)), replace=False))
            d = rng.normal(size=(len(idx), 3))
            p[idx] += outlier_m * d / np.linalg.norm(d, axis=1, keepdims=True)
        planted.append(idx)
        flights.append(Flight(name=f"s{i + 1}", t=ti, position=p))
    truth = Truth(model=m, params=P[0], initial=y0, wind=air.wind, extra=dict(extra or {}), noise_m=noise_m,
                  outliers=planted)
    return FlightSet(flights=tuple(flights), source="synthetic", layout="com"), truth


def truth_coefficients(truth: Truth) -> dict[str, float]:
    return {n: float(truth.params[PARAM_INDEX[n]]) for n in COEFFICIENT_NAMES}


def top_view(data: FlightSet, camera: Camera | None = None) -> FlightSet:
    """A top-view copy of ``data``: x and y kept, z removed except at each flight's last sample (the
    nearest a synthetic track comes to its landing row). The truth is the same; only what is seen
    changes. With ``camera``, x and y are where that camera sees them (:mod:`.camera`: parallax), and
    the copy says so (``FlightSet.camera``)."""
    flights = []
    for f in data.flights:
        p = f.position.copy() if camera is None else camera.seen(f.position)
        last = np.nonzero(np.all(np.isfinite(p), axis=1))[0][-1]
        z_last = p[last, 2]
        p[:, 2] = np.nan
        p[last, 2] = z_last
        flights.append(Flight(name=f.name, t=f.t, position=p))
    return FlightSet(flights=tuple(flights), source=data.source + " (top view)", layout="com", camera=camera)

