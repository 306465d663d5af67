"""A first fit of the declared model to one flatball-ins log (``identify.imufit``). This is an experiment, not
the loop (docs/identify.md, "Instrumented disc").

Free: the release with its wobble, the board (radius, direction), the spin phase, p0, the row period, and
the coefficients named after the log. The other Hummel-long coefficients are held, and the air density is
1.105 kg/m^3 (94.9 kPa, 26-34 C). With ``--adhoc`` the residuals are scaled by 0.3 m/s^2, 5 deg/s and 1 Pa
(the model's misfit, not the noise, dominates); without it, by the log's rest noise. Run from the
repository root:

    python tests/data/flatball-ins/first_fit.py 001-rb CNr --adhoc
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from frisbee_gym.identify.imufit import fit_sensor_flight
from frisbee_gym.identify.sensorlog import FLATBALL_INS, G0, convert_flatball_ins
from frisbee_gym.physics import Air

ADHOC = np.array([0.3] * 3 + [math.radians(5.0)] * 3 + [1.0])
GUESS = dict(speed=11.4, pitch=8.4, roll=5.7, aoa=-0.4, height=0.92, r=0.0204, direction=-0.34, phase=3.0,
             period=0.0122)


def main(argv: list[str]) -> None:
    name, rest = argv[0], argv[1:]
    adhoc = "--adhoc" in rest
    coefficients = tuple(a for a in rest if a != "--adhoc")
    f = convert_flatball_ins(f"tests/data/flatball-ins/2025-08-31-{name}.csv")
    t = time.time()
    fit = fit_sensor_flight(f, spec=FLATBALL_INS, guess=GUESS, air=Air(density=1.105), coefficients=coefficients,
                            scale=ADHOC if adhoc else None, n_phases=2, n_periods=3, log=print)
    print(f"{name}: {time.time() - t:.0f} s, chi2/dof {fit.chi2 / fit.dof:.4g}")
    for n in fit.names:
        print(f"  {n:10s} {fit.value(n):12.6g} +- {fit.sigma(n):.3g}")
    print(f"  rms ax ay az (g) {np.round(fit.rms[:3] / G0, 3)}, gx gy gz (deg/s) "
          f"{np.round(np.degrees(fit.rms[3:6]), 1)}, p (Pa) {fit.rms[6]:.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
