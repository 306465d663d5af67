"""Immutable physical values: the disc and the air it flies through.

Defaults are the Discraft Ultrastar of Hummel (2003), App. A ``simulate_flight.m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np


def _finite_positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a finite positive number, got {value!r}")
    return value


@dataclass(frozen=True)
class Disc:
    """Mass properties and planform of an axisymmetric flying disc (SI units).

    Attributes:
        mass: kg (App. A: 0.175).
        Ia: moment of inertia about the symmetry (spin) axis, kg m^2 (App. A: 0.002352).
        Id: moment of inertia about a diameter, kg m^2 (App. A: 0.001219).
        area: planform area A, m^2 (App. A: 0.057). The reference length is ``diameter = 2 sqrt(A/pi)``.
    """

    mass: float = 0.175
    Ia: float = 0.002352
    Id: float = 0.001219
    area: float = 0.057

    def __post_init__(self) -> None:
        for name in ("mass", "Ia", "Id", "area"):
            object.__setattr__(self, name, _finite_positive(f"Disc.{name}", getattr(self, name)))
        if self.Ia > 2.0 * self.Id * (1 + 1e-12):
            raise ValueError(
                f"Disc inertias violate the triangle inequality (Ia={self.Ia} > 2*Id={2 * self.Id})"
            )

    @property
    def diameter(self) -> float:
        """Reference diameter d = 2 sqrt(A / pi), m (App. A)."""
        return 2.0 * math.sqrt(self.area / math.pi)

    def replace(self, **changes: Any) -> Disc:
        return replace(self, **changes)


@dataclass(frozen=True)
class Air:
    """The atmosphere: density, gravity and a steady 3-D wind, uniform or growing with height.

    Attributes:
        density: rho, kg/m^3 (App. A: 1.23); 0 is a vacuum (no aerodynamic force).
        wind: the velocity the air moves with, m/s, in the public frame (x downrange, y left, z up),
            at height ``wind_zref``. The disc feels its velocity relative to the air, ``v - wind``.
        gravity: g, m/s^2 (App. A code: 9.7935; Table 3-1 prints 9.794).
        wind_z0: roughness length of a log-law wind profile, m. 0 (default): the wind is uniform.
            Above 0 the horizontal wind at height h is ``wind * ln(1 + h/z0) / ln(1 + zref/z0)``
            (:func:`frisbee_gym.physics.kernels.wind_scale`); the vertical component stays uniform.
            Typical z0: 0.01-0.03 m short grass, 0.1 m long grass or crops (Stull 1988, Fig. 9.6).
        wind_zref: the height at which ``wind`` is given, m (used only when ``wind_z0 > 0``; the
            meteorological standard is 10 m).
    """

    density: float = 1.23
    wind: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))
    gravity: float = 9.7935
    wind_z0: float = 0.0
    wind_zref: float = 10.0

    def __post_init__(self) -> None:
        rho = float(self.density)
        if not np.isfinite(rho) or rho < 0:
            raise ValueError(f"Air.density must be a finite number >= 0 kg/m^3 (0 = vacuum), got {rho!r}")
        object.__setattr__(self, "density", rho)
        object.__setattr__(self, "gravity", _finite_positive("Air.gravity", self.gravity))
        w = np.asarray(self.wind, dtype=float)
        if w.shape != (3,) or not np.all(np.isfinite(w)):
            raise ValueError(f"Air.wind must be 3 finite numbers (wx, wy, wz) in m/s, got {self.wind!r}")
        object.__setattr__(self, "wind", tuple(float(x) for x in w))
        z0 = float(self.wind_z0)
        if not np.isfinite(z0) or z0 < 0:
            raise ValueError(f"Air.wind_z0 must be a finite length >= 0 m (0 = uniform wind), got {self.wind_z0!r}")
        object.__setattr__(self, "wind_z0", z0)
        object.__setattr__(self, "wind_zref", _finite_positive("Air.wind_zref", self.wind_zref))

    def replace(self, **changes: Any) -> Air:
        return replace(self, **changes)
