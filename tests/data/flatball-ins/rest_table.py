"""Print the at-rest noise and bias of the three flatball-ins logs and two estimates of their row period,
as the tables of docs/identify.md ("Instrumented disc"). Run from the repository root:

    python tests/data/flatball-ins/rest_table.py
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from frisbee_gym.identify.imu import rest_noise
from frisbee_gym.identify.sensorlog import FLATBALL_INS, G0, STILL_DPS, convert_flatball_ins

HERE = Path(__file__).parent
NAMES = ("2025-08-31-001-rb", "2025-08-31-003-rf", "2025-08-31-005-rh")


def decay_period(f) -> tuple[float, int]:
    """The row period from the accelerometer's decay after the landing: the in-plane reading's distance from
    its rest value falls by exp(-2 pi f_c dt) a row under a first-order low-pass at f_c (the disc lies still:
    |gyro| < STILL_DPS). Fitted over the first 40 still rows where the distance exceeds 0.02 g."""
    g = np.linalg.norm(f.data[:, 3:6], axis=1)
    k0 = f.impact_row + 1 + int(np.argmax(g[f.impact_row + 1:] < math.radians(STILL_DPS)))
    final = f.data[f.rest[0][0]:f.rest[0][1], :2].mean(axis=0)
    d = np.linalg.norm(f.data[k0:k0 + 40, :2] - final, axis=1)
    k = np.arange(len(d))
    ok = d > 0.02 * G0
    slope = np.polyfit(k[ok], np.log(d[ok]), 1)[0]
    return -slope / (2 * math.pi * FLATBALL_INS.accel_lowpass_hz), int(ok.sum())


def main() -> None:
    print("| log | rest rows | ax, ay, az mean (m/s^2) | accel std (mg) | gx, gy, gz mean (deg/s) | gyro std (deg/s) "
          "| p std per reading (Pa), readings |")
    print("|---|---|---|---|---|---|---|")
    periods = []
    for name in NAMES:
        f = convert_flatball_ins(HERE / f"{name}.csv")
        rn = rest_noise(f)
        a, b = f.rest[0]
        acc_std = ", ".join(f"{1e3 * s / G0:.2f}" for s in rn.std[:3])
        gyro_mean = ", ".join(f"{math.degrees(v):+.3f}" for v in rn.mean[3:6])
        gyro_std = ", ".join(f"{math.degrees(s):.3f}" for s in rn.std[3:6])
        acc_mean = ", ".join(f"{v:+.3f}" for v in rn.mean[:3])
        print(f"| {name[11:]} | {b - a} | {acc_mean} | {acc_std} | {gyro_mean} | {gyro_std} | {rn.std[6]:.2f}, "
              f"{rn.n[6]} |")
        dt_decay, n = decay_period(f)
        per = f.info["rows_per_baro"]
        lo, hi = FLATBALL_INS.baro_period
        periods.append((name[11:], per, 1e3 * lo / per, 1e3 * hi / per, 1e3 * dt_decay, n,
                        f.impact_row - f.release_row))
    print()
    print("| log | rows per barometer reading | row period from it (ms), task period 100-105 ms | row period from the "
          "accelerometer's decay after landing (ms), rows | rows release to impact |")
    print("|---|---|---|---|---|")
    for name, per, lo, hi, dec, n, rows in periods:
        print(f"| {name} | {per:.3f} | {lo:.2f}-{hi:.2f} | {dec:.2f}, {n} | {rows} |")


if __name__ == "__main__":
    main()
