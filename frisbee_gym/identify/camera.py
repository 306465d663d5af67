"""The measurement model of a camera looking down on the flight (a drone's top view).

A top-view track is usually made by mapping each video frame onto the ground plane. A disc at height z
is then recorded where the ray from the camera through it meets the ground: for a camera at height H
above the ground point c = (cx, cy) (public frame, z up), a disc at p = (x, y, z) is seen at

    x_seen = cx + (x - cx) * H / (H - z),    y_seen = cy + (y - cy) * H / (H - z),

away from the point below the camera by the factor H / (H - z) (parallax). At z = 0, the landing, it is
where it is. For a drone 110 m up, a disc 10 m high and 45 m from the point below the camera is seen
4.5 m further out. An observed z (a landing row) is passed through unchanged.

The camera is known, not fitted: from the drone's log (its height above the launch point and its
position). With it declared, the fit compares the model's track seen through the camera with the data;
without it, the top view is taken as an orthographic projection (H infinite).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CAMERA_KEYS = ("height", "x", "y")


@dataclass(frozen=True)
class Camera:
    """A camera at ``height`` m above the ground point (``x``, ``y``) m, public frame."""

    height: float
    x: float = 0.0
    y: float = 0.0

    def __post_init__(self) -> None:
        for k in CAMERA_KEYS:
            v = getattr(self, k)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"camera {k} must be a finite number of metres, got {v!r}")
        if self.height <= 0:
            raise ValueError(f"camera height must be above the ground (> 0 m), got {self.height!r}")

    def seen(self, position: np.ndarray) -> np.ndarray:
        """Where the camera records positions ``(..., 3)``: x and y moved by parallax (module docstring),
        z unchanged. A position at or above the camera's height is NaN (it is not in the picture)."""
        pos = np.asarray(position, dtype=float)
        z = pos[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.where(z < self.height, self.height / (self.height - z), np.nan)
        out = pos.copy()
        out[..., 0] = self.x + (pos[..., 0] - self.x) * f
        out[..., 1] = self.y + (pos[..., 1] - self.y) * f
        return out


def parse_camera(spec: str | None) -> Camera | None:
    """``height=110,x=76,y=4`` (metres; x and y default 0) -> :class:`Camera`; None or "" -> None."""
    if spec is None or not spec.strip():
        return None
    vals: dict[str, float] = {}
    for part in spec.split(","):
        key, sep, text = part.partition("=")
        key = key.strip()
        if not sep or key not in CAMERA_KEYS:
            raise ValueError(f"camera: {part.strip()!r} is not KEY=VALUE with KEY one of {', '.join(CAMERA_KEYS)}")
        if key in vals:
            raise ValueError(f"camera: {key!r} given twice")
        try:
            vals[key] = float(text)
        except ValueError:
            raise ValueError(f"camera {key}: {text.strip()!r} is not a number") from None
    if "height" not in vals:
        raise ValueError("camera: height=H (metres above the ground) is required")
    return Camera(**vals)
