"""The unknowns of the identification and their scales: one home for names, typical sizes and bounds.

Both the estimator (:mod:`.problem`, :mod:`.fit`) and the priors (:mod:`.priors`) read them here, so
neither imports the other for a constant.

* The 10 coefficients of the Ch. 3 model (eq. 3.3-3.8 form, as the flight core runs it): their typical
  magnitudes (the scaling of the fit's variables and of the finite-difference steps) and physical
  bounds.
* Each flight's initial conditions in the thesis's 12-state ``[x y z vx vy vz phi theta phid thetad
  gammad gamma]`` (Sec. 3.3.3): their typical magnitudes, which are free, and bounds.
"""

from __future__ import annotations

import numpy as np

from frisbee_gym.physics import COEFFICIENT_NAMES

__all__ = ["COEFFICIENT_NAMES", "COEFF_TYPICAL", "COEFF_BOUNDS", "IC_NAMES", "IC_TYPICAL", "IC_FREE", "IC_BOUNDS",
           "FIT_PRESETS", "FD_STEP", "parse_fit"]

#: Typical magnitudes (scaling and finite-difference steps) of the coefficients.
COEFF_TYPICAL = dict(CLo=0.1, CLa=0.5, CDo=0.05, CDa=0.2, CMo=0.02, CMa=0.1, CRr=0.002, CMq=0.005,
                     CRp=0.005, CNr=1e-5)
IC_NAMES: tuple[str, ...] = ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "phid", "thetad", "gammad", "gamma")
IC_TYPICAL = np.array([0.1, 0.1, 0.1, 0.5, 0.5, 0.5, 0.05, 0.05, 1.0, 1.0, 5.0, 1.0])
IC_TYPICAL.flags.writeable = False
IC_FREE = np.array([True] * 11 + [False])  # gamma is unobservable from COM tracks
IC_FREE.flags.writeable = False
#: Bounds on the initial conditions (thesis 12-state index -> (lo, hi)): the release between the
#: ground and 20 m (z is down in the thesis state), each velocity component below 60 m/s (a top
#: view does not see vz: without a bound it trades against a vertical wind), the disc tilted less
#: than 86 deg, wobble rates below 30 rad/s (a few degrees of nutation at twice a 130 rad/s spin: about
#: 13 rad/s), and the spin below 400 rad/s either way (disc-golf drives: 120-150 rad/s). Data-free
#: directions (the height and wobble of a top view) cannot run away.
IC_BOUNDS: dict[int, tuple[float, float]] = {2: (-20.0, 0.0), 3: (-60.0, 60.0), 4: (-60.0, 60.0), 5: (-60.0, 60.0),
                                            6: (-1.5, 1.5), 7: (-1.5, 1.5), 8: (-30.0, 30.0), 9: (-30.0, 30.0),
                                            10: (-400.0, 400.0)}
FIT_PRESETS: dict[str, tuple[str, ...]] = {
    "all": COEFFICIENT_NAMES,
    "damping": ("CMq", "CRp", "CNr"),
    "none": (),
}
FD_STEP = 1e-4  # forward-difference step in scaled units (typical x 1e-4)
#: Physical bounds on the coefficients (code form, per radian): lift grows with alpha, the drag at zero
#: lift is positive and grows with alpha^2, and the pitch, roll and spin damping oppose their rates
#: (Hummel 2003 Table 3-2 signs). Wide enough that no measured disc (Ultrastar: CLa 1.9, CDo 0.18)
#: sits near one; they only stop a fit the data cannot constrain from going unphysical.
COEFF_BOUNDS: dict[str, tuple[float, float]] = {
    "CLa": (0.05, 20.0), "CDo": (0.005, 2.0), "CDa": (0.0, 20.0),
    "CMq": (-1.0, 0.0), "CRp": (-1.0, 0.0), "CNr": (-1e-2, 0.0),
}


def parse_fit(spec: str | list[str] | tuple[str, ...] | None) -> tuple[str, ...]:
    """The coefficients to fit.

    Args:
        spec: ``all`` (default, also for None), ``damping`` (CMq, CRp, CNr as the thesis did for long
            flights), ``none``, or a comma list (or sequence) of coefficient names.

    Returns:
        The names, in :data:`COEFFICIENT_NAMES` order.

    Raises:
        ValueError: an unknown name.
    """
    if spec is None:
        return COEFFICIENT_NAMES
    if isinstance(spec, str):
        s = spec.strip()
        if s.lower() in FIT_PRESETS:
            return FIT_PRESETS[s.lower()]
        names = [x.strip() for x in s.split(",") if x.strip()]
    else:
        names = list(spec)
    for n in names:
        if n not in COEFFICIENT_NAMES:
            raise ValueError(f"unknown coefficient {n!r} in --fit; choose from {', '.join(COEFFICIENT_NAMES)} "
                             f"or {', '.join(FIT_PRESETS)}")
    return tuple(n for n in COEFFICIENT_NAMES if n in names)
