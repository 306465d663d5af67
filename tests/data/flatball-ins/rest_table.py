"""Print the at-rest noise and bias of the three flatball-ins logs, two estimates of their row period, and
what their flight rows show without a fit, as the tables of docs/identify.md ("Instrumented disc"). Run
from the repository root:

    python tests/data/flatball-ins/rest_table.py
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from first_fit import GUESS

from frisbee_gym.identify.imu import release_state, rest_noise
from frisbee_gym.identify.sensorlog import FLATBALL_INS, G0, STILL_DPS, convert_flatball_ins
from frisbee_gym.physics import Air, Disc, get_model, simulate
from frisbee_gym.physics.frames import quat_to_matrix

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
    nutation(periods)
    print()
    print("| log | rows per barometer reading | row period from it (ms), task period 100-105 ms | row period from the "
          "accelerometer's decay after landing (ms), rows | rows release to impact |")
    print("|---|---|---|---|---|")
    for name, per, lo, hi, dec, n, rows in periods:
        print(f"| {name} | {per:.3f} | {lo:.2f}-{hi:.2f} | {dec:.2f}, {n} | {rows} |")


#: row blocks after the release for the nutation table; its decay is fitted over BLOCKS[1][0] .. BLOCKS[3][1]
BLOCKS = ((0, 10), (10, 40), (40, 100), (100, 160))
#: the thesis's Ultrastar (kg m^2) and the air of first_fit.py (kg/m^3)
IA, ID, RHO = Disc().Ia, Disc().Id, 1.105


def without_tilt_dc(rates: np.ndarray, ref: slice = slice(None)) -> np.ndarray:
    """The in-plane rate ``gx + i gy`` of rows of board rates (n, 3), rad/s, with the tilt's DC removed: the
    tilt puts a fixed fraction of the spin on gx and gy, their mean ratio to gz over the rows ``ref``."""
    gz = rates[:, 2]
    k = np.nanmean(rates[ref, 0:2] / gz[ref, None], axis=0)
    return (rates[:, 0] - k[0] * gz) + 1j * (rates[:, 1] - k[1] * gz)


def glance(periods) -> None:
    """The flight rows (from 40 after the release to 5 before the impact; the spin decay from 5 after),
    with no fit: the spin's decay (a log-linear fit of |gz|) and the CNr it means under the code form
    ``CNr omega`` (App. B) with the thesis's Ia, over the two clocks' range; the board's radius (the median
    of |a_xy| / gz^2); the normal specific force; the gyro's in-plane DC and the tilt it means; the wobble
    (the median |g_xy| with that DC removed) and its turn per row in the board's axes over the spin's
    (``Ia/Id - 1`` for a free symmetric top; with the DC left in, the turn read 0.53-0.75 until 2026-12-25)."""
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
        cnr = [slope / (dt * 1e-3) * IA * 1e5 for dt in (hi, dec, lo)]
        r = np.median(np.hypot(d[:, 0], d[:, 1]) / d[:, 5] ** 2)
        dc = d[:, 3:5].mean(axis=0)
        tilt = math.degrees(math.atan2(math.hypot(*dc), abs(d[:, 5].mean())))
        c = without_tilt_dc(d[:, 3:6])
        turn = np.angle(c[1:] / c[:-1]) / (0.5 * (d[1:, 5] + d[:-1, 5]))  # = (turn / spin) x dt
        ratio = [np.median(turn) / (dt * 1e-3) for dt in (dec, hi, lo)]
        print(f"| {name[11:]} | {100 * decay:.1f} % | {min(cnr):.2f} to {max(cnr):.2f} | {1e3 * r:.2f} | "
              f"{np.mean(d[:, 2]) / G0:+.2f} | {math.degrees(dc[0]):+.1f}, {math.degrees(dc[1]):+.1f}, {tilt:.2f} | "
              f"{math.degrees(np.median(np.abs(c))):.0f}, {min(ratio):.2f}-{max(ratio):.2f} |")


#: Hummel's damping derivatives (App. A, Table 3-2), mean of |CMq| and |CRp|: long flight f2302, short flights
HUMMEL_DAMPING = {k: 0.5 * (abs(get_model(f"hummel-{k}").CMq) + abs(get_model(f"hummel-{k}").CRp))
                  for k in ("long", "short")}


def wobble_course(rates: np.ndarray) -> tuple[list[float], float, float]:
    """The nutation in a run of rows of body (or board) rates (n, 3), rad/s: the in-plane rate with the tilt's
    DC removed (the mean of (gx, gy) / gz over the rows from 40 on, times gz), its median size per
    :data:`BLOCKS` (deg/s), its decay per row (a log-linear fit over rows 10-160) and its median turn per
    row over the spin's turn per row times the row period, ``(turn / spin) x dt`` (s)."""
    gz = rates[:, 2]
    c = without_tilt_dc(rates, slice(40, None))
    sizes = [math.degrees(np.nanmedian(np.abs(c[a:b]))) for a, b in BLOCKS]
    rows = np.arange(BLOCKS[1][0], BLOCKS[3][1])
    decay = -np.polyfit(rows, np.log(np.abs(c[rows])), 1)[0]
    turn = np.angle(c[1:] / c[:-1]) / (0.5 * (gz[1:] + gz[:-1]))
    return sizes, decay, float(np.nanmedian(turn[BLOCKS[1][0]:]))


def model_rates(damping_scale: float, dt: float = 0.0125) -> np.ndarray:
    """Body rates of Hummel's long-flight model at first_fit.py's guess of 001-rb (11.4 m/s, -57 rad/s), with
    a release wobble of 3 rad/s and CMq, CRp scaled, on rows ``dt`` apart, in the axes of a board mounted
    upside down: the model read as the logs are."""
    m = get_model("hummel-long")
    m = m.replace(CMq=m.CMq * damping_scale, CRp=m.CRp * damping_scale)
    g = GUESS
    y0 = release_state(g["speed"], -57.0, g["pitch"], g["roll"], g["aoa"], g["height"], 3.0, 0.0)
    r = simulate(y0, model=m, air=Air(density=RHO), dt_out=dt, t_end=6.0)
    w = np.einsum("nji,nj->ni", np.array([quat_to_matrix(q) for q in r.state[:, 6:10]]), r.omega)
    return w * np.array([1.0, -1.0, -1.0])  # upside down, as the board: turned by pi about x


def nutation(periods) -> None:
    """The wobble as a nutation: its size by row block, its decay and its turn in the board's axes over the
    spin's, over each log's two clocks' range, beside the model's own rows read the same way with its
    damping derivatives scaled. At constant speed the model's nutation decays at ``qad c / Id`` (Sec. 2.3.3's
    code form, c the mean of |CMq| and |CRp|: ``tests/test_flight_analytic.py::
    test_damped_nutation_decays_at_qad_c_over_id``); read over rows 10-160 of a slowing flight the rate is
    lower, so the logs are compared with the model read the same way, not with that formula."""
    print("| rows | " + " | ".join(f"wobble {a}-{b} (deg/s)" for a, b in BLOCKS) + " | decay (1/s) | turn / spin | "
          "(abs(CMq) + abs(CRp)) / 2 (1e-3) |")
    print("|---" * (len(BLOCKS) + 4) + "|")
    for name, (_, _, lo, hi, dec, _, _) in zip(NAMES, periods, strict=True):
        f = convert_flatball_ins(HERE / f"{name}.csv")
        rates = f.data[f.release_row:f.impact_row + 1, 3:6]
        sizes, per_row, turn = wobble_course(rates)
        dts = [x * 1e-3 for x in (lo, hi, dec)]
        rate = [per_row / dt for dt in dts]
        print(f"| {name[11:]} | " + " | ".join(f"{s:.0f}" for s in sizes)
              + f" | {min(rate):.2f}-{max(rate):.2f} | {turn / max(dts):+.2f} to {turn / min(dts):+.2f} | - |")
    disc = Disc()  # the thesis's Ultrastar, as first_fit.py fits it
    qad = 0.5 * RHO * GUESS["speed"] ** 2 * disc.area * disc.diameter
    for scale in (1.0, 0.2, 0.1):
        sizes, per_row, turn = wobble_course(model_rates(scale))
        c = scale * HUMMEL_DAMPING["long"]
        print(f"| model, Hummel long x {scale} | " + " | ".join(f"{s:.0f}" for s in sizes)
              + f" | {qad * c / ID:.2f} (qad c / Id at {GUESS['speed']} m/s); fitted {per_row / 0.0125:.2f} | "
              f"{turn / 0.0125:+.2f} | {1e3 * c:.1f} (declared) |")
    print(f"\nHummel's (|CMq| + |CRp|) / 2: long {1e3 * HUMMEL_DAMPING['long']:.1f}e-3, "
          f"short {1e3 * HUMMEL_DAMPING['short']:.2f}e-3")


if __name__ == "__main__":
    main()
