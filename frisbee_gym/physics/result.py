"""What a simulation returns (in the spirit of scipy's ``OdeResult``): arrays plus a landing summary."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from . import kernels
from .frames import public_to_thesis


@dataclass(frozen=True)
class FlightResult:
    """One flight. Arrays are in the public frame (x downrange, y left, z up), SI units.

    Attributes:
        t: (n,) sample times, s; the last sample is the landing (or ``t_end``).
        state: (n, 13) ``[x y z vx vy vz qw qx qy qz wx wy wz]``.
        euler: (n, 3) the thesis's (phi, theta, gamma), rad, gamma unwrapped.
        alpha: (n,) angle of attack, rad.
        landed: the centre of mass reached the ground before ``t_end``.
        t_land: landing time (interpolated), s, or NaN if not landed.
        loads: dict of force/moment arrays when asked for (``loads=True``), else None.
        peak_height_m: the highest point of the centre of mass, m.
        n_rhs, n_steps: right-hand-side evaluations (scipy's ``nfev``) and steps taken.
        model, formulation: the model's name and the formulation flown.
        message: "landed", "reached t_end" or "integration failed".
        thesis_state: (n, 12) the same states in the thesis's frame and order (computed on first use).
    """

    t: np.ndarray
    state: np.ndarray
    landed: bool
    t_land: float
    peak_height_m: float
    n_rhs: int
    n_steps: int
    model: str
    formulation: str
    loads: dict[str, np.ndarray] | None = None
    message: str = ""
    #: what :attr:`alpha` needs: the kernels' (parameter rows, kind code, tables) of this flight
    aero: tuple[Any, ...] | None = field(repr=False, default=None)

    # Derived arrays, computed on first use (most callers want the landing, not every angle).
    @cached_property
    def thesis_state(self) -> np.ndarray:
        """(n, 12) the thesis's state ``[x y z vx vy vz phi theta phid thetad gammad gamma]`` (thesis frame,
        gamma unwrapped)."""
        return public_to_thesis(self.state, gamma_unwrap=True)

    @cached_property
    def euler(self) -> np.ndarray:
        """(n, 3) the thesis's (phi, theta, gamma), rad, gamma unwrapped."""
        th = self.thesis_state
        return np.stack([th[:, 6], th[:, 7], th[:, 11]], -1)

    @cached_property
    def alpha(self) -> np.ndarray:
        """(n,) angle of attack, rad."""
        if self.loads is not None:
            return self.loads["alpha"]
        if self.aero is None:
            raise ValueError("this FlightResult carries no model to compute alpha with")
        out = np.empty((self.state.shape[0], 14))
        kernels.loads_quat(np.ascontiguousarray(self.state), *self.aero, out)
        return out[:, 0]

    @property
    def position(self) -> np.ndarray:
        return self.state[:, 0:3]

    @property
    def velocity(self) -> np.ndarray:
        return self.state[:, 3:6]

    @property
    def quaternion(self) -> np.ndarray:
        return self.state[:, 6:10]

    @property
    def omega(self) -> np.ndarray:
        return self.state[:, 10:13]

    @property
    def final_state(self) -> np.ndarray:
        return self.state[-1]

    @property
    def final_state_thesis(self) -> np.ndarray:
        return self.thesis_state[-1]

    @property
    def landing_position(self) -> np.ndarray:
        return self.state[-1, 0:3] if self.landed else np.full(3, np.nan)

    @property
    def flight_time_s(self) -> float:
        return float(self.t[-1])

    @property
    def range_m(self) -> float:
        """x at landing (or at the end of the simulation if it did not land)."""
        return float(self.state[-1, 0])

    @property
    def lateral_m(self) -> float:
        """y at landing (left positive)."""
        return float(self.state[-1, 1])

    @property
    def landing_speed_m_s(self) -> float:
        return float(np.linalg.norm(self.state[-1, 3:6]))

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary of the flight."""
        return {
            "model": self.model,
            "formulation": self.formulation,
            "landed": bool(self.landed),
            "flight_time_s": self.flight_time_s,
            "range_m": self.range_m,
            "lateral_m": self.lateral_m,
            "peak_height_m": float(self.peak_height_m),
            "landing_speed_m_s": self.landing_speed_m_s,
            "final_state": [float(v) for v in self.final_state],
            "final_state_thesis": [float(v) for v in self.final_state_thesis],
            "n_rhs": int(self.n_rhs),
            "n_steps": int(self.n_steps),
        }


@dataclass(frozen=True)
class BatchResult:
    """N flights. Per-flight arrays have length N; ``states`` is (N, M, 13) at ``t_eval`` or None.

    After landing a requested sample holds the landing state; a NaN ``t_eval`` entry gives a NaN row.

    Attributes:
        landed: (N,) bool, the centre of mass reached the ground before ``t_end``.
        flight_time_s: (N,) the landing time, or where the integration stopped, s.
        peak_height_m: (N,) the highest point of the centre of mass, m.
        final_state: (N, 13) the landing (or last) state, public frame.
        states: (N, M, 13) the states at ``t_eval``, or None.
        n_rhs: (N,) right-hand-side evaluations (scipy's ``nfev``).
        n_steps: (N,) accepted and rejected steps.
        failed: (N,) the step cap or a non-finite state stopped the flight.
    """

    landed: np.ndarray
    flight_time_s: np.ndarray
    peak_height_m: np.ndarray
    final_state: np.ndarray
    states: np.ndarray | None
    n_rhs: np.ndarray
    n_steps: np.ndarray
    failed: np.ndarray

    @property
    def t_land(self) -> np.ndarray:
        return np.where(self.landed, self.flight_time_s, np.nan)

    @property
    def landing_position(self) -> np.ndarray:
        return np.where(self.landed[:, None], self.final_state[:, 0:3], np.nan)

    @property
    def range_m(self) -> np.ndarray:
        return self.final_state[:, 0]

    @property
    def lateral_m(self) -> np.ndarray:
        return self.final_state[:, 1]

    @property
    def landing_speed_m_s(self) -> np.ndarray:
        return np.linalg.norm(self.final_state[:, 3:6], axis=1)

    def __len__(self) -> int:
        return int(self.landed.shape[0])
