"""Target mode, shared by the throwing envs: draw a target, observe it, reward a landing near it.

``ArmThrow-v0`` uses these; they are written to be the single home of the target rules that
``FrisbeeThrow-v0`` (``frisbee_throw.py``) has inline today, so that both envs can share them.
"""

from __future__ import annotations

import math

import numpy as np


def draw_target(rng: np.random.Generator, x_range: tuple[float, float], y_range: tuple[float, float]) -> np.ndarray:
    """A target (2,) uniform on ``x_range`` x ``y_range`` (m), from two draws of ``rng.uniform(size=2)``."""
    u = rng.uniform(size=2)
    return np.array([x_range[0] + u[0] * (x_range[1] - x_range[0]), y_range[0] + u[1] * (y_range[1] - y_range[0])])


def scale_target(target: np.ndarray, x_range: tuple[float, float], y_range: tuple[float, float]) -> tuple[float, float]:
    """The target mapped to [-1, 1] on its configured ranges (0 on a degenerate range)."""
    out = []
    for v, (lo, hi) in zip((float(target[0]), float(target[1])), (x_range, y_range), strict=True):
        out.append(2.0 * (v - lo) / (hi - lo) - 1.0 if hi > lo else 0.0)
    return out[0], out[1]


def check_range(name: str, r: tuple[float, float]) -> tuple[float, float]:
    """A validated (low, high) range with low <= high, both finite."""
    a = tuple(float(v) for v in r)
    if len(a) != 2 or not all(math.isfinite(v) for v in a) or a[0] > a[1]:
        raise ValueError(f"{name} must be (low, high) with finite low <= high, got {r!r}")
    return a[0], a[1]


def target_reward(landing_x: float, landing_y: float, target: np.ndarray, *, miss_weight: float,
                  hit_radius: float, hit_bonus: float) -> tuple[float, bool, float, float]:
    """``(miss, hit, reward_miss, reward_hit)`` of a landing: miss = horizontal distance to the target (m),
    ``reward_miss = -miss_weight * miss``, ``reward_hit = hit_bonus`` when ``miss <= hit_radius``."""
    miss = math.hypot(landing_x - float(target[0]), landing_y - float(target[1]))
    hit = miss <= hit_radius
    return miss, hit, -miss_weight * miss, hit_bonus if hit else 0.0
