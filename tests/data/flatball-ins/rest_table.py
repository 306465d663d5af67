"""Print the at-rest noise and bias of the three flatball-ins logs, two estimates of their row period, and
what their flight rows show without a fit, as the tables of docs/identify.md ("Instrumented disc"). Run
from the repository root:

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
    glance(periods)
    print()
    print("| log | rows per barometer reading | row period from it (ms), task period 100-105 ms | row period from the "
          "accelerometer's decay after landing (ms), rows | rows release to impact |")
    print("|---|---|---|---|---|")
    for name, per, lo, hi, dec, n, rows in periods:
        print(f"| {name} | {per:.3f} | {lo:.2f}-{hi:.2f} | {dec:.2f}, {n} | {rows} |")


def glance(periods) -> None:
    """The flight rows (from 40 after the release to 5 before the impact; the spin decay from 5 after),
    with no fit: the spin's decay (a log-linear fit of |gz|) and the CNr it means under the code form
    ``CNr omega`` (App. B) with the thesis's Ia, over the two clocks' range; the board's radius (the median
    of |a_xy| / gz^2); the normal specific force; the gyro's in-plane DC and the tilt it means; the wobble
    (the median |g_xy|) and its turn per row in the board's axes over the spin's (``Ia/Id - 1`` for a free
    symmetric top)."""
    ia = 2.352e-3
    print("| log | spin decay | CNr (1e-5) | r (mm) | az (g) | gyro DC gx, gy (deg/s), tilt (deg) | wobble (deg/s), "
          "turn / spin |")
    print("|---|---|---|---|---|---|---|")
    for name, (_, _, lo, hi, dec, _, _) in zip(NAMES, periods, strict=True):
        f = convert_flatball_ins(HERE / f"{name}.csv")
        a, b = f.release_row + 40, f.impact_row - 5
        d = f.data[a:b]
        k = np.arange(f.release_row + 5, b)
        slope = np.polyfit(k, np.log(np.abs(f.data[k, 5])), 1)[0]  # per row
        decay = 1 - math.exp(slope * (b - f.release_row - 5))
        cnr = [slope / (dt * 1e-3) * ia * 1e5 for dt in (hi, dec, lo)]
        r = np.median(np.hypot(d[:, 0], d[:, 1]) / d[:, 5] ** 2)
        dc = d[:, 3:5].mean(axis=0)
        tilt = math.degrees(math.atan2(math.hypot(*dc), abs(d[:, 5].mean())))
        c = d[:, 3] + 1j * d[:, 4]
        turn = np.angle(c[1:] / c[:-1]) / (0.5 * (d[1:, 5] + d[:-1, 5]))  # = (turn / spin) x dt
        ratio = [np.median(turn) / (dt * 1e-3) for dt in (dec, hi, lo)]
        print(f"| {name[11:]} | {100 * decay:.1f} % | {min(cnr):.2f} to {max(cnr):.2f} | {1e3 * r:.2f} | "
              f"{np.mean(d[:, 2]) / G0:+.2f} | {math.degrees(dc[0]):+.1f}, {math.degrees(dc[1]):+.1f}, {tilt:.2f} | "
              f"{math.degrees(np.median(np.abs(c))):.0f}, {min(ratio):.2f}-{max(ratio):.2f} |")


if __name__ == "__main__":
    main()
