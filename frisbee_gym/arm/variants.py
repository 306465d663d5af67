"""Switchable parts of the arm model that decide the release (docs/arm.md, "Closing the loop").

The hand-crafted throw imposes Table 4-3's joint angles and rates, so its release follows from the
model's geometry alone. Three parts of that geometry are not given by the thesis's tables and were
measured against the thesis's release data (12.7 +- 0.92 m/s, 46.5 +- 3.7 rad/s, 16.8 J):

* **Where the disc sits in the hand** (``disc_azimuth_deg``): the centre lies one radius from the grip
  point (the rim in the palm), in the disc plane, in the direction ``cos(a) d1 + sin(a) d2`` (d1 along the
  hand, d2 across it). Table 4-2 lists the disc as a segment of the hand (footnote B: "hand and disc were
  treated as one segment") with length 0.27 m and its centre at 0.50 of that length from the proximal end,
  measured like every other segment along the segment's long axis: the centre is along the hand, a = 0.
  The first model put it across the hand (a = 90 deg), which costs 3.9 m/s of release speed.
* **The trunk's translation** (``torso_direction``, ``torso_speed``): the thrower steps towards the target
  (Sec. 4.4.1, the weight shifts onto the front foot). The first model moved the IJ along x_N, 62 deg off
  the throw. ``"throw"`` moves it towards the target (the stance direction). The speed, 1.0 m/s at
  release, is still an assumption (the text gives none): +1 m/s of IJ speed gives +1.0 m/s at release.
* **The disc pivoting out of the fingers** (``pivot_brake``): :func:`frisbee_gym.arm.release.pivot_release`.
  A rigid grip gives the disc the hand's angular velocity, at most |w_hand| = 27.6 rad/s at the measured
  release, far below 46.5 +- 3.7 rad/s. The fraction ``pivot_brake`` is fitted to the measured spin alone
  (:func:`fit_pivot_brake`); speed and energy are the checks.

``ARM_MODELS`` names two complete settings: ``"measured-release"`` (the default of ``ArmThrow-v0``)
and ``"rigid-grip"`` (the first model: disc across the hand, IJ along x_N, no pivot).
:func:`arm_setup` turns an :class:`ArmModel` into what the env needs, with the grip tilt and the stance
re-calibrated for it (:func:`calibrate`): the measured release posture and rates give a level disc
(roll 0) at alpha ``aoa_deg``, flying downrange.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np

from frisbee_gym.arm import params as P
from frisbee_gym.arm.kinematics import RELEASE_SPIN, Profile, joint_profile, torso_profile

#: The pivot's brake fraction fitted to the measured spin 46.5 rad/s (:func:`fit_pivot_brake`).
PIVOT_BRAKE_FIT = 0.48549399567392215
#: :func:`calibrate`'s (tilt (rad), stance (deg)) of the named models, stored so that making an env costs
#: no calibration (tests/test_arm_variants.py checks that they meet the calibration's conditions).
_CALIBRATED = {
    "measured-release": ((0.3632742692657579, -0.2740081146486029), 84.7337385103697),
    "rigid-grip": (P.GRIP_TILT, P.STANCE_DEG),
}


@dataclass(frozen=True)
class ArmModel:
    """The switchable release geometry of the arm (module docstring). All angles in degrees."""

    disc_azimuth_deg: float = 0.0
    torso_direction: Literal["throw", "x_N"] = "throw"
    torso_speed: float = 1.0
    pivot_brake: float = PIVOT_BRAKE_FIT
    ij_height: float = 1.40
    aoa_deg: float = 7.5

    def __post_init__(self) -> None:
        for name in ("disc_azimuth_deg", "torso_speed", "pivot_brake", "ij_height", "aoa_deg"):
            v = getattr(self, name)
            if not math.isfinite(float(v)):
                raise ValueError(f"ArmModel.{name} must be finite, got {v!r}")
        if self.torso_direction not in ("throw", "x_N"):
            raise ValueError(f"torso_direction must be 'throw' or 'x_N', got {self.torso_direction!r}")
        if not 0.0 <= self.pivot_brake <= 1.0:
            raise ValueError(f"pivot_brake must lie in [0, 1], got {self.pivot_brake!r}")
        if self.torso_speed < 0 or self.ij_height < 0:
            raise ValueError("torso_speed and ij_height must be >= 0")


@dataclass(frozen=True)
class ArmSetup:
    """What the env and the agents use of an :class:`ArmModel`, calibrated (arrays read-only)."""

    model: ArmModel
    tilt: tuple[float, float]  # grip tilt about (x_D, y_D), rad
    stance_deg: float
    dp: np.ndarray  # (10,) the generated code's disc inputs
    grip: np.ndarray  # (3, 3) disc axes (d1, d2, n) in hand axes
    r_gc: np.ndarray  # (3,) grip point -> disc centre, hand axes
    torso: Profile


def _disc(tilt: tuple[float, float], azimuth_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    A = np.array(P.grip_axes(tilt))
    a = math.radians(azimuth_deg)
    r_gc = 0.5 * P.DISC_DIAMETER * (math.cos(a) * A[:, 0] + math.sin(a) * A[:, 1])
    dp = np.array(P.disc_params(tilt))
    dp[1:4] = np.array(P.GRIP_POINT) + r_gc
    return dp, A, r_gc


def _build(model: ArmModel, tilt: tuple[float, float], stance: float) -> ArmSetup:
    direction = -stance if model.torso_direction == "throw" else 0.0
    dp, A, r_gc = _disc(tilt, model.disc_azimuth_deg)
    for a in (dp, A, r_gc):
        a.setflags(write=False)
    prof = torso_profile(ij_height=model.ij_height, torso_speed=model.torso_speed, direction_deg=direction)
    return ArmSetup(model=model, tilt=tilt, stance_deg=stance, dp=dp, grip=A, r_gc=r_gc, torso=prof)


def reference_release(setup: ArmSetup, t: float = 0.0):
    """The release summary of the reference joint state (Table 4-3 at t = 0) under ``setup``."""
    from frisbee_gym.arm.model import hand_state, torso_vector
    from frisbee_gym.arm.release import hand_to_flight

    ref = joint_profile()(t)
    hand = hand_state(ref[:, 0], ref[:, 1], torso_vector(t, setup.torso), setup.dp)
    return hand_to_flight(hand, stance_deg=setup.stance_deg, grip=setup.grip, grip_to_centre=setup.r_gc,
                          pivot_brake=setup.model.pivot_brake)[1]


def calibrate(model: ArmModel) -> ArmSetup:
    """The grip tilt and stance for ``model``: the reference release is level, at alpha ``aoa_deg``, downrange.

    Alternates a 2-D solve for the tilt (roll 0, alpha = aoa_deg) with turning the stance by the
    release direction; the IJ's path follows the stance when ``torso_direction == "throw"``.
    """
    from scipy.optimize import fsolve

    tilt = np.array(P.GRIP_TILT)
    stance = P.STANCE_DEG
    for _ in range(20):
        def resid(x, stance=stance):
            s = reference_release(_build(model, (float(x[0]), float(x[1])), stance))
            return [s.roll, s.alpha - model.aoa_deg]

        tilt, _, ier, msg = fsolve(resid, tilt, xtol=1e-10, full_output=True)
        s = reference_release(_build(model, (float(tilt[0]), float(tilt[1])), stance))
        stance -= s.direction
        if abs(s.direction) < 1e-9:
            break
    if ier != 1 or max(abs(s.roll), abs(s.alpha - model.aoa_deg)) > 1e-6:
        raise ValueError(f"grip calibration failed for {model}: {msg}")
    return _build(model, (float(tilt[0]), float(tilt[1])), stance)


@lru_cache(maxsize=16)
def arm_setup(model: ArmModel | str = "measured-release") -> ArmSetup:
    """The calibrated :class:`ArmSetup` of a named or given :class:`ArmModel` (cached: it is immutable)."""
    if isinstance(model, str):
        if model not in ARM_MODELS:
            raise ValueError(f"arm model must be one of {sorted(ARM_MODELS)} or an ArmModel, got {model!r}")
        model = ARM_MODELS[model]
    for name, stored in _CALIBRATED.items():
        if model == ARM_MODELS[name]:
            return _build(model, *stored)
    return calibrate(model)


def fit_pivot_brake(spin: float = RELEASE_SPIN[0], base: ArmModel | None = None) -> float:
    """The ``pivot_brake`` whose calibrated reference release spins at ``spin`` rad/s (the thesis's mean)."""
    from dataclasses import replace

    from scipy.optimize import brentq

    base = base or ArmModel()

    def f(k: float) -> float:
        return reference_release(calibrate(replace(base, pivot_brake=k))).spin - spin

    return float(brentq(f, 0.0, 1.0, xtol=1e-10))


ARM_MODELS: dict[str, ArmModel] = {
    "measured-release": ArmModel(),
    "rigid-grip": ArmModel(disc_azimuth_deg=90.0, torso_direction="x_N", pivot_brake=0.0),
}
