"""The computed-torque controller that tracks the measured throw (the hand-crafted throw's law).

    q'' = q''_ref + kp (q_ref - q) + kd (q'_ref - q'),   tau = inverse dynamics(q, q', q'')

with the reference (:func:`frisbee_gym.arm.kinematics.joint_profile`) and the torso evaluated at the
step's middle ``t + dt / 2`` (the reference angle taken back to ``t`` to first order). ``agents.arm``'s
hand-crafted policy and ``ArmThrow-v0``'s residual action mode both use it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frisbee_gym.arm.kinematics import Profile, torso_state
from frisbee_gym.arm.model import inverse_dynamics

#: Feedback gains (1/s^2, 1/s): a critically damped 30 rad/s error dynamics, well inside 200 Hz.
KP = 900.0
KD = 60.0


@dataclass(frozen=True)
class ComputedTorque:
    """``ComputedTorque(reference, torso, dp, dt, kp=KP, kd=KD)``; ``torque(t, q, u)`` in N m."""

    reference: Profile
    torso: Profile
    dp: np.ndarray
    dt: float
    kp: float = KP
    kd: float = KD

    def demand(self, t: float, q: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The law's joint accelerations at time t and the torso inputs (18,) they go with."""
        tm = t + 0.5 * self.dt
        ref = self.reference(tm)
        qd = ref[:, 0] - ref[:, 1] * 0.5 * self.dt  # the reference at t, to first order
        acc = ref[:, 2] + self.kp * (qd - q) + self.kd * (ref[:, 1] - u)
        tor = np.empty(18)
        p = self.torso
        torso_state(tm, p.x, p.c, p.n, np.empty((len(p.n), 3)), tor)
        return acc, tor

    def torque(self, t: float, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Joint torques (6,) N m that give the law's accelerations (the model's inverse dynamics)."""
        acc, tor = self.demand(t, q, u)
        return inverse_dynamics(q, u, acc, tor, self.dp)
