"""Starting values of each flight's initial conditions from the data alone (no fit)."""

from __future__ import annotations

import math

import numpy as np

from frisbee_gym.physics import Air, Disc, public_to_thesis

from .data import FlightSet
from .problem import linear_model

#: Changes (m/s, up > 0) of every flight's vertical release speed from which a fit starts again: a top
#: view does not see the vertical motion, and a fit from one start picks it by round-off (the real drives:
#: 1.5 m climbing at 11.6 m/s or 2.4 m sinking at 2.9 m/s, 64.9 or 58.0 mm). The first is the start itself.
VZ_STARTS = (0.0, -4.0, 4.0, 8.0)


def with_vertical_speed(initial_thesis: np.ndarray, dvz: float) -> np.ndarray:
    """A copy of (N, 12) thesis-state initial conditions with each flight's vertical speed raised by ``dvz``
    (m/s, up > 0; the thesis's z points down)."""
    s = np.array(initial_thesis, dtype=float, copy=True)
    s[:, 5] -= dvz
    return s


def guess_initial(data: FlightSet, model="hummel-long", *, disc: Disc | None = None, air: Air | None = None,
                  spin: float = 50.0, window_s: float = 0.25, height: float = 1.0) -> np.ndarray:
    """Starting initial conditions (N, 12 thesis state) from each flight's first samples.

    Position, velocity and acceleration come from a quadratic fit over the first ``window_s`` of
    observed samples. The aerodynamic force is ``m (a - g)``; its part perpendicular to the velocity is
    the lift, whose direction is the disc's lift axis e_L and whose size gives alpha through
    CL = CLo + CLa alpha (eq. 3.3); the disc's up-normal is then ``cos(alpha) e_L - sin(alpha) v/|v|``.
    Marker tracks give the normal directly. The wobble rates start at zero and the spin at ``spin``
    (rad/s, clockwise from above positive; centre-of-mass tracks do not show it directly). An axis
    not observed in the window (z of a top view) starts at ``height`` (z) or 0 (x, y), with no
    velocity or acceleration along it.
    """
    m = linear_model(model)
    disc = disc or Disc()
    air = air or Air()
    out = np.zeros((data.n_flights, 12))
    outl = data.outliers if data.outliers else tuple(np.zeros(len(f.t), bool) for f in data.flights)
    for i, (f, o) in enumerate(zip(data.flights, outl, strict=True)):
        ok = f.observed & ~o
        t = f.t[ok]
        p = f.position[ok]
        sel = t <= t[0] + window_s
        if sel.sum() < 6:
            sel = np.arange(len(t)) < min(len(t), 8)
        pos0 = np.array([0.0, 0.0, height])  # an axis not seen at the start: height, no motion, level flight
        vel0, acc0 = np.zeros(3), np.zeros(3)
        for a in range(3):
            seen = sel & np.isfinite(p[:, a])
            if seen.sum() < 3:
                continue
            tt = t[seen] - t[0]
            deg = 2 if seen.sum() >= 6 else 1
            c, *_ = np.linalg.lstsq(np.vander(tt, deg + 1), p[seen, a], rcond=None)
            pos0[a], vel0[a] = c[-1], c[-2]
            acc0[a] = 2.0 * c[0] if deg == 2 else 0.0
        vrel = vel0 - np.asarray(air.wind)
        speed = float(np.linalg.norm(vrel))
        ev = vrel / max(speed, 1e-9)
        f_aero = acc0 - np.array([0.0, 0.0, -air.gravity])
        f_perp = f_aero - (f_aero @ ev) * ev
        up_perp = np.array([0.0, 0.0, 1.0]) - ev[2] * ev
        up_perp /= max(np.linalg.norm(up_perp), 1e-9)
        if f.normal is not None and np.any(np.isfinite(f.normal[ok][0])):
            n_up = f.normal[ok][0]
        else:
            if np.linalg.norm(f_perp) > 0.5 and f_perp @ up_perp > 0:
                e_l = f_perp / np.linalg.norm(f_perp)
                q_a = 0.5 * air.density * speed ** 2 * disc.area
                cl = disc.mass * np.linalg.norm(f_perp) / max(q_a, 1e-9)
                alpha = float(np.clip((cl - m.CLo) / m.CLa, math.radians(-5), math.radians(25)))
            else:
                e_l = up_perp
                alpha = math.radians(5.0)
            n_up = math.cos(alpha) * e_l - math.sin(alpha) * ev
        out[i] = _thesis_from(pos0, vel0, n_up, spin)
    return out


def _thesis_from(pos: np.ndarray, vel: np.ndarray, n_up: np.ndarray, spin: float) -> np.ndarray:
    """Thesis 12-state with the given public position, velocity, disc up-normal and spin; no wobble."""
    n = np.asarray(n_up, dtype=float)
    n = n / np.linalg.norm(n)
    # public (x, y, z) -> thesis (x, -y, -z); thesis c3 (down normal) = -n in thesis coordinates
    c3 = -n * np.array([1.0, -1.0, -1.0])
    theta = math.asin(float(np.clip(c3[0], -1.0, 1.0)))
    phi = math.atan2(-c3[1], c3[2])
    y13 = np.zeros(13)
    y13[0:3] = pos
    y13[3:6] = vel
    y13[6] = 1.0
    s = public_to_thesis(y13)
    s[6], s[7], s[8], s[9], s[10], s[11] = phi, theta, 0.0, 0.0, spin, 0.0
    return s
