"""Measured kinematics of the backhand throw (Hummel 2003, Table 4-3) and smooth profiles that meet it.

Times are seconds with release at ``t = 0`` (Sec. 4.3). Angles in the tables are degrees; every
profile returns radians. Table 4-3 reading: the rows printed for theta8 (adduction) and theta9 (external
rotation) are swapped with respect to the prose of Sec. 4.4.2 ("The range of motion of external rotation
is small (14 to 56 deg) but the rate is 434 deg/sec at release. Adduction decreases to 35 deg during
wind-up and deviates less than 5 deg ..."); the prose is followed here.

The torso (phi1-3) is *specified* motion, as in the thesis. Each angle's rate is a piecewise cubic
Hermite curve: from its start value at the beginning of the acceleration phase ``t_a``, to the table's
peak rate at the table's time (zero slope there), to the release rate (slope of the parabola through the
peak), then down to zero at the follow-through extreme. ``t_a`` is where phi1 has its maximum left twist
(-6 deg, the start of the acceleration phase, Sec. 4.4.1), solved from the phi1 data; it comes out at
-0.372 s. The text gives no translation: the IJ (top of the sternum, the torso origin) is taken to move
towards the target with the weight shift (Sec. 4.4.1), its speed rising smoothly from rest at ``t_a`` to
``torso_speed`` (1.0 m/s) at release and back to rest 0.3 s later, at a constant height ``ij_height``
(1.40 m, a 1.8 m thrower with slightly bent knees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BPoly, CubicHermiteSpline, PPoly

from frisbee_gym.physics.jit import njit_cached

# (max, min, at release, rate at release, peak rate, time of peak rate); deg, deg/s, s.
TABLE_4_3: dict[str, tuple[float, float, float, float, float, float]] = {
    "phi1": (-6.0, -69.0, -42.0, -155.0, -168.0, -0.06),  # torso left twist
    "phi2": (11.0, 1.0, 7.0, 15.0, 18.0, -0.22),  # right lateral bending
    "phi3": (-12.0, -33.0, -27.0, -36.0, -42.0, -0.13),  # torso extension
    "theta7": (97.0, -46.0, 3.0, -599.0, -653.0, -0.04),  # horizontal adduction
    "theta8": (35.0, 31.0, 33.0, -2.0, -1.0, 0.02),  # adduction (row swapped, see module doc)
    "theta9": (55.0, 14.0, 27.0, 434.0, 477.0, -0.03),  # external rotation (row swapped)
    "theta10": (72.0, 27.0, 57.0, -431.0, -447.0, 0.03),  # elbow flexion
    "theta11": (114.0, 71.0, 76.0, 224.0, 308.0, 0.06),  # pronation
    "theta12": (14.0, -38.0, -5.0, -379.0, -397.0, 0.04),  # wrist flexion
}
JOINTS = ("theta7", "theta8", "theta9", "theta10", "theta11", "theta12")
# Release averages (Sec. 4.4 and 4.4.3)
RELEASE_SPEED = (12.7, 0.92)  # m/s, mean and SD over 7 throws
RELEASE_SPIN = (46.5, 3.7)  # rad/s
DISC_KE = 16.8  # J (14.3 translational + 2.5 rotational)
WORK_AT_RELEASE = 35.0  # J (the text also says 34 J)
PEAK_TORQUES = {"adduction": 36.0, "horizontal adduction": 34.0, "rotation": -12.0, "wrist": 1.0}


def _parabola_slope(r0: float, rp: float, tp: float) -> float:
    """Slope at t = 0 of the parabola with vertex (tp, rp) through (0, r0)."""
    return 2.0 * (r0 - rp) / (0.0 - tp) if tp < 0 else 2.0 * (rp - r0) / tp


def _follow_time(r0: float, s0: float, delta: float) -> tuple[float, float]:
    """Duration T of a Hermite rate piece from (0, r0, slope s0) to (T, 0, 0) whose integral is delta."""
    # integral = T r0 / 2 + T^2 s0 / 12
    a, b, c = s0 / 12.0, r0 / 2.0, -delta
    roots = np.roots([a, b, c]) if abs(a) > 1e-12 else np.array([-c / b])
    roots = [r.real for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and r.real > 1e-3]
    if roots:
        return float(min(roots)), s0
    return 2.0 * delta / r0, 0.0


def acceleration_start() -> float:
    """Start of the acceleration phase: phi1 at its maximum left twist, at rest (solved from Table 4-3)."""
    mx, _, th0, r0, rp, tp = TABLE_4_3["phi1"]
    s0 = _parabola_slope(r0, rp, tp)
    h2 = -tp
    i2 = h2 * (rp + r0) / 2.0 + h2 * h2 * (0.0 - s0) / 12.0
    h1 = 2.0 * ((th0 - mx) - i2) / rp
    return tp - h1


def _torso_channel(name: str, t_a: float, start_rate_fraction: float) -> PPoly:
    mx, mn, th0, r0, rp, tp = TABLE_4_3[name]
    s0 = _parabola_slope(r0, rp, tp)
    extreme = mn if r0 < 0 else mx
    tf, s0 = _follow_time(r0, s0, extreme - th0)
    ra = start_rate_fraction * rp
    rate = CubicHermiteSpline([t_a, tp, 0.0, tf], [ra, rp, r0, 0.0], [0.0, 0.0, s0, 0.0])
    ang = rate.antiderivative()
    ang.c[-1, :] += th0 - float(ang(0.0))
    ang.c *= math.pi / 180.0
    return ang


@dataclass(frozen=True)
class Profile:
    """Piecewise polynomials (power basis) for several channels, evaluable inside numba.

    ``x`` (C, K+1) breakpoints, ``c`` (C, K, D) coefficients of ``(t - x_i)^(D-1-j)``, ``n`` (C,) pieces
    per channel (rows padded). Outside ``[x_0, x_n]`` a channel holds its end value with zero rates.
    """

    x: np.ndarray
    c: np.ndarray
    n: np.ndarray

    @staticmethod
    def from_ppolys(polys: list[PPoly]) -> Profile:
        C = len(polys)
        K = max(p.c.shape[1] for p in polys)
        D = max(p.c.shape[0] for p in polys)
        x = np.zeros((C, K + 1))
        c = np.zeros((C, K, D))
        n = np.zeros(C, dtype=np.int64)
        for i, p in enumerate(polys):
            k = p.c.shape[1]
            d = p.c.shape[0]
            x[i, : k + 1] = p.x
            c[i, :k, D - d :] = p.c.T
            n[i] = k
        for a in (x, c, n):
            a.setflags(write=False)
        return Profile(x, c, n)

    def __call__(self, t: float) -> np.ndarray:
        """(C, 3): value, first and second time derivative of each channel at time t."""
        out = np.zeros((len(self.n), 3))
        profile_eval(float(t), self.x, self.c, self.n, out)
        return out


@njit_cached(nogil=True)
def profile_eval(t, x, c, n, out):
    """Value, rate and acceleration of every channel of a :class:`Profile` at time ``t`` into out (C, 3)."""
    D = c.shape[2]
    for ch in range(n.shape[0]):
        k = n[ch]
        hold = 0
        if t >= x[ch, k]:
            i = k - 1
            s = x[ch, k] - x[ch, i]
            hold = 1
        else:
            i = 0
            while i < k - 1 and t >= x[ch, i + 1]:
                i += 1
            s = t - x[ch, i]
        v = 0.0
        dv = 0.0
        ddv = 0.0
        for j in range(D):
            ddv = ddv * s + dv * 2.0
            dv = dv * s + v
            v = v * s + c[ch, i, j]
        out[ch, 0] = v
        if hold == 1:
            out[ch, 1] = 0.0
            out[ch, 2] = 0.0
        else:
            out[ch, 1] = dv
            out[ch, 2] = ddv
    return None


def torso_profile(
    ij_height: float = 1.40, torso_speed: float = 1.0, start_rate_fraction: float = 0.7, direction_deg: float = 0.0
) -> Profile:
    """The specified torso motion: channels phi1, phi2, phi3 (rad) and the IJ position x, y, z (m).

    Args:
        ij_height: height of the IJ (top of the sternum), m.
        torso_speed: speed of the IJ towards the target at release, m/s.
        start_rate_fraction: phi2 and phi3 rates at ``t_a`` as a fraction of their peak rates (the text
            says the torso flexes and bends "steadily" through all phases; 0.7 puts both start angles
            inside the table's range: phi2 0.9 deg, phi3 -13.2 deg).
        direction_deg: direction of the IJ's path in the thesis's N frame, anticlockwise from x_N (deg).
            0 is the original choice (along x_N); :mod:`frisbee_gym.arm.variants` points it at the target.
    """
    for name, v in (("ij_height", ij_height), ("torso_speed", torso_speed)):
        if not math.isfinite(v) or v < 0:
            raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
    if not math.isfinite(direction_deg):
        raise ValueError(f"direction_deg must be finite, got {direction_deg!r}")
    t_a = acceleration_start()
    polys = [_torso_channel("phi1", t_a, 0.0)]
    polys += [_torso_channel(n, t_a, start_rate_fraction) for n in ("phi2", "phi3")]
    vx = CubicHermiteSpline([t_a, 0.0, 0.3], [0.0, torso_speed, 0.0], [0.0, 0.0, 0.0]).antiderivative()
    vx.c[-1, :] -= float(vx(0.0))
    if direction_deg == 0.0:
        polys += [vx, PPoly(np.array([[0.0]]), np.array([t_a, 0.3]))]
    else:
        for f in (math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg))):
            polys.append(PPoly(vx.c * f, vx.x))
    polys.append(PPoly(np.array([[ij_height]]), np.array([t_a, 0.3])))
    return Profile.from_ppolys(polys)


@njit_cached(nogil=True)
def torso_state(t, x, c, n, buf, tor):
    """Fill the 18-vector ``tor`` (layout of ``_generated_arm.TOR_NAMES``) at time t.

    Body 3-2-1 angles (a, b, c) = (phi1, phi2, phi3): the torso's angular velocity on its own axes is
    w_x = c' - sin(b) a', w_y = cos(b) sin(c) a' + cos(c) b', w_z = cos(b) cos(c) a' - sin(c) b',
    and its angular acceleration (on the same, rotating, axes) the time derivative of these components.
    """
    profile_eval(t, x, c, n, buf)
    a1 = buf[0, 1]
    b1 = buf[1, 1]
    c1 = buf[2, 1]
    a2 = buf[0, 2]
    b2 = buf[1, 2]
    c2 = buf[2, 2]
    sb = math.sin(buf[1, 0])
    cb = math.cos(buf[1, 0])
    sc = math.sin(buf[2, 0])
    cc = math.cos(buf[2, 0])
    for k in range(3):
        tor[k] = buf[k, 0]
        tor[9 + k] = buf[3 + k, 0]
        tor[12 + k] = buf[3 + k, 1]
        tor[15 + k] = buf[3 + k, 2]
    tor[3] = c1 - sb * a1
    tor[4] = cb * sc * a1 + cc * b1
    tor[5] = cb * cc * a1 - sc * b1
    tor[6] = c2 - cb * b1 * a1 - sb * a2
    tor[7] = -sb * b1 * sc * a1 + cb * cc * c1 * a1 + cb * sc * a2 - sc * c1 * b1 + cc * b2
    tor[8] = -sb * b1 * cc * a1 - cb * sc * c1 * a1 + cb * cc * a2 - cc * c1 * b1 - sc * b2
    return None


# Hand-crafted joint keypoints (deg, deg/s, deg/s^2) meeting Table 4-3; None = left free.
# Each row: list of (time, angle, rate[, acceleration]). The start (t_a) is at rest; the intermediate
# knot is the extreme the text places inside the acceleration phase; the release knot carries the
# table's angle and rate, and the acceleration of the parabola through the peak rate.
def _joint_knots(t_a: float) -> dict[str, list[tuple[float, ...]]]:
    T = TABLE_4_3
    out = {}
    out["theta7"] = [(t_a, 85.0, 0.0), (-0.22, T["theta7"][0], 0.0),
                     (0.0, 3.0, -599.0, _parabola_slope(-599.0, -653.0, -0.04))]
    out["theta8"] = [(t_a, 34.0, 0.0), (0.0, 33.0, -2.0)]
    out["theta9"] = [(t_a, 30.0, 0.0), (-0.12, 14.0, 0.0), (0.0, 27.0, 434.0)]
    out["theta10"] = [(t_a, 50.0, 0.0), (-0.15, 72.0, 0.0),
                      (0.0, 57.0, -431.0, _parabola_slope(-431.0, -447.0, 0.03))]
    out["theta11"] = [(t_a, 95.0, 0.0), (-0.05, 71.0, 0.0),
                      (0.0, 76.0, 224.0, _parabola_slope(224.0, 308.0, 0.06))]
    out["theta12"] = [(t_a, 5.0, 0.0), (-0.15, 14.0, 0.0),
                      (0.0, -5.0, -379.0, _parabola_slope(-379.0, -397.0, 0.04))]
    return out


def joint_profile(t_end: float = 0.15) -> Profile:
    """Reference joint trajectories theta7..theta12 (rad) for the hand-crafted throw.

    Quintic-or-lower Hermite pieces through :func:`_joint_knots`, continued after release with the
    release rate decaying to zero over ``t_end`` (the throw is released at t = 0; the continuation only
    keeps a late release well defined).
    """
    t_a = acceleration_start()
    polys = []
    for name, knots in _joint_knots(t_a).items():
        xs = [k[0] for k in knots]
        ys = [list(k[1:]) for k in knots]
        last = knots[-1]
        xs.append(t_end)
        ys.append([last[1] + last[2] * t_end / 2.0, 0.0])
        bp = BPoly.from_derivatives(np.array(xs), ys)
        pp = PPoly.from_bernstein_basis(bp)
        pp.c *= math.pi / 180.0
        polys.append(pp)
        del name
    return Profile.from_ppolys(polys)
