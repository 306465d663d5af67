"""A first fit of the declared model to one flatball-ins log through the IMU model. This is an experiment,
not the loop (docs/identify.md, "Instrumented disc").

Free: the release (speed, spin, pitch, roll, aoa, height), the board's offset (radius, direction), the
spin phase, p0 and CNr. Fixed: the other Hummel-long coefficients, the sample period (ms, the second
argument) and the air density, 1.105 kg/m^3 (94.9 kPa, 26-34 C). The residuals are scaled by 0.3 m/s^2,
5 deg/s and 1 Pa. These scales are ad hoc: the model's misfit dominates, not the noise. Run from the
repository root:

    python tests/data/flatball-ins/first_fit.py 001-rb 12.2
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from scipy.optimize import least_squares

from frisbee_gym.identify.imu import FlightStart, ImuMount, LogTiming, predict_rows
from frisbee_gym.identify.sensorlog import FLATBALL_INS, G0, convert_flatball_ins
from frisbee_gym.physics import PARAM_INDEX, Air, Disc, param_matrix, release_states

SCALE = np.array([0.3] * 3 + [math.radians(5.0)] * 3 + [1.0])
NAMES = ("speed", "spin", "pitch", "roll", "aoa", "height", "r", "direction", "phase", "p0", "CNr_1e5")


def main(name: str, dt_ms: float) -> None:
    dt = dt_ms * 1e-3
    f = convert_flatball_ins(f"tests/data/flatball-ins/2025-08-31-{name}.csv")
    r0, r1 = f.release_row, f.impact_row
    data = f.data[: r1 + 1]
    p = data[:, 6]
    first_read = r0 + 1 + int(np.argmax(np.diff(p[r0:]) != 0))
    air = Air(density=1.105)
    start = FlightStart(accel=tuple(data[r0, :3]), pressure=float(p[r0]))
    timing = LogTiming(sample_period=dt, release_row=r0, baro_first=(first_read - r0) * dt,
                       baro_period=f.info["rows_per_baro"] * dt)

    def model(u):
        speed, spin, pitch, roll, aoa, h, r, th, ph, p0, cnr = u
        P = param_matrix("hummel-long", Disc(), air)
        P[:, PARAM_INDEX["CNr"]] = cnr * 1e-5
        y0 = release_states(speed, spin, pitch, roll, aoa, h)[0]
        mount = ImuMount(offset=(r * math.cos(th), r * math.sin(th), 0.0), z_up=-1).turned(ph)
        return predict_rows(y0, r1 + 1, timing=timing, mount=mount, spec=FLATBALL_INS, model="hummel-long",
                            params=P, air=air, p0=p0, start=start, rtol=1e-7)

    def residual(u):
        return np.nan_to_num((model(u)[r0:] - data[r0:]) / SCALE, nan=0.0).ravel()

    spin0 = float(data[r0 + 1, 5])
    inplane = np.median(data[r0 + 40:r1, :2], axis=0)
    u0 = np.array([10.0, spin0, 8.0, 0.0, 3.0, 1.2, 0.0205, math.atan2(-inplane[1], -inplane[0]), 0.0,
                   float(p[r0]) + 1.105 * 9.79 * 1.2, -3.41])
    lo = [3, spin0 - 10, -40, -80, -30, 0.2, 0.01, -10, -10, 9e4, -30]
    hi = [30, spin0 + 10, 60, 80, 40, 3.0, 0.04, 10, 10, 1e5, -0.01]
    t = time.time()
    best = None
    for phase in (0.0, 2.1, 4.2):
        u0[8] = phase
        sol = least_squares(residual, u0, bounds=(lo, hi), x_scale=[1, 1, 2, 2, 2, 0.2, 1e-3, 0.1, 0.1, 5, 1],
                            max_nfev=200)
        if best is None or sol.cost < best.cost:
            best = sol
    rms = np.sqrt(np.nanmean((model(best.x)[r0:] - data[r0:]) ** 2, axis=0))
    print(f"{name}, dt {dt_ms} ms: cost {best.cost:.1f}, {best.nfev} evaluations, {time.time() - t:.0f} s")
    print("  " + ", ".join(f"{n} {v:.4g}" for n, v in zip(NAMES, best.x, strict=True)))
    print(f"  rms ax ay az (g) {np.round(rms[:3] / G0, 3)}, gx gy gz (deg/s) {np.round(np.degrees(rms[3:6]), 1)}, "
          f"p (Pa) {rms[6]:.1f}")


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]))
