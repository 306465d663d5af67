"""The target task both envs share: where targets are drawn, how they are observed and scored.

``FrisbeeThrow-v0`` and ``ArmThrow-v0`` in ``reward="target"`` mode put a target on the ground; the disc
should land within ``hit_radius`` of it. One :class:`TargetSpec` holds the ranges and the reward's
constants and does the three jobs, so both envs draw, observe and score targets the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np


def check_pair(name: str, value: Any) -> tuple[float, float]:
    """A finite (low, high) pair with low <= high, or a ValueError naming ``name``."""
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name} must be a (low, high) pair of numbers, got {value!r}") from err
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise ValueError(f"{name} must be finite with low <= high, got {value!r}")
    return lo, hi


def check_nonnegative(name: str, value: Any) -> float:
    v = float(value)
    if not math.isfinite(v) or v < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


@dataclass(frozen=True)
class TargetSpec:
    """A target on the ground and how a throw at it is scored.

    Attributes:
        x_range, y_range: the target is drawn uniformly in this box, m (public frame: x downrange, y left).
        hit_radius: a landing within this horizontal distance of the target is a hit, m.
        hit_bonus: reward added on a hit.
        miss_weight: reward per m of miss distance (subtracted).
    """

    x_range: tuple[float, float] = (15.0, 45.0)
    y_range: tuple[float, float] = (-8.0, 8.0)
    hit_radius: float = 2.0
    hit_bonus: float = 10.0
    miss_weight: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "x_range", check_pair("target_x_range", self.x_range))
        object.__setattr__(self, "y_range", check_pair("target_y_range", self.y_range))
        for name in ("hit_radius", "hit_bonus", "miss_weight"):
            object.__setattr__(self, name, check_nonnegative(name, getattr(self, name)))

    def draw(self, rng: np.random.Generator) -> np.ndarray:
        """One target (2,), m: two uniforms from ``rng``, x first."""
        u = rng.uniform(size=2)
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        return np.array([x0 + u[0] * (x1 - x0), y0 + u[1] * (y1 - y0)])

    def observe(self, target: np.ndarray) -> np.ndarray:
        """Targets (..., 2) mapped linearly from the ranges onto [-1, 1] (a zero-width range maps to 0)."""
        t = np.asarray(target, float)
        out = np.zeros(t.shape)
        for k, (lo, hi) in enumerate((self.x_range, self.y_range)):
            if hi > lo:
                out[..., k] = 2.0 * (t[..., k] - lo) / (hi - lo) - 1.0
        return out

    def decode(self, scaled: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`observe` (a zero-width range gives its one value)."""
        s = np.asarray(scaled, float)
        out = np.empty(s.shape)
        for k, (lo, hi) in enumerate((self.x_range, self.y_range)):
            out[..., k] = lo + (s[..., k] + 1.0) * 0.5 * (hi - lo)
        return out

    def score(self, range_m: Any, lateral_m: Any, target_x: Any, target_y: Any) -> dict[str, Any]:
        """``miss_distance``, ``hit`` and the reward parts ``reward_miss`` and ``reward_hit`` (they sum to
        the reward) of a landing at (``range_m``, ``lateral_m``), for scalars or arrays alike."""
        miss = np.hypot(np.subtract(range_m, target_x), np.subtract(lateral_m, target_y))
        hit = miss <= self.hit_radius
        return {"miss_distance": miss, "hit": hit, "reward_miss": -self.miss_weight * miss,
                "reward_hit": np.where(hit, self.hit_bonus, 0.0)}

