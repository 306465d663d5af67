"""What the user knows before the data: the disc, Gaussian priors, and their command-line forms.

A prior turns the least-squares fit into a maximum a posteriori (MAP) estimate: each prior adds one
residual row ``sigma (p - mean) / std`` (sigma the data's per-axis noise), so the objective is
``SSR + sigma^2 sum ((p - mean) / std)^2``, i.e. chi^2 of the data plus chi^2 of the priors. The
posterior covariance is ``(J'J / s^2 + diag(1 / std^2))^-1`` (s^2 the residual variance), and the
ratio posterior std / prior std says what the data determine: near 1 the estimate is the prior's,
well below 1 the data decide.

* Coefficient priors: ``--prior hummel-long`` (each of the 10 coefficients centred on the preset's
  value with std = width x max(|value|, typical magnitude), width 1 unless ``--prior NAME:WIDTH``).
* Release priors, the same for every flight: ``--prior-release height=1.5:0.2,vz=6:3,spin=130:30,wobble=0:5``,
  keys :data:`RELEASE_KEYS` (public frame: height above the ground in m, vz the vertical release speed in
  m/s (up > 0), spin in rad/s clockwise from above > 0, wobble = both thesis attitude rates phid and
  thetad in rad/s), each ``mean:std``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from frisbee_gym.physics import Disc, get_model

from .params import COEFF_TYPICAL, COEFFICIENT_NAMES

#: Release-prior keys -> ((thesis 12-state index, sign from the public value), ...): height = -z_thesis,
#: vz = -vz_thesis (the release's vertical speed, up > 0: a top view does not see it, and in a short
#: window it trades against the height and the lift), spin = gammad (the thesis's spin rate; > 0
#: clockwise seen from above), wobble = phid and thetad (the nutation a 30 Hz video cannot resolve: at
#: twice the spin it aliases).
RELEASE_KEYS: dict[str, tuple[tuple[int, float], ...]] = {"height": ((2, -1.0),), "vz": ((5, -1.0),),
                                                          "spin": ((10, 1.0),), "wobble": ((8, 1.0), (9, 1.0))}
DISC_KEYS = ("mass", "diameter", "area", "Ia", "Id")


def checked_prior(name: str, value) -> tuple[float, float]:
    """A prior ``(mean, std)`` on ``name``, checked: two numbers, finite, std > 0.

    Raises:
        ValueError: naming the prior and what is wrong.
    """
    try:
        m, sd = (float(x) for x in value)
    except (TypeError, ValueError):
        raise ValueError(f"prior {name}: expected (mean, std), got {value!r}") from None
    if not (math.isfinite(m) and math.isfinite(sd) and sd > 0):
        raise ValueError(f"prior {name}: mean {m!r} and std {sd!r} must be finite with std > 0")
    return m, sd


@dataclass(frozen=True)
class Priors:
    """Gaussian priors ``name -> (mean, std)``: on coefficients and on each flight's release."""

    coefficients: dict[str, tuple[float, float]] = field(default_factory=dict)
    release: dict[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for group in (self.coefficients, self.release):
            for k, v in group.items():
                checked_prior(k, v)
        for k in self.release:
            if k not in RELEASE_KEYS:
                raise ValueError(f"release prior {k!r}: choose from {', '.join(RELEASE_KEYS)}")

    def __bool__(self) -> bool:
        return bool(self.coefficients or self.release)


def coefficient_prior(model: str, width: float = 1.0) -> dict[str, tuple[float, float]]:
    """Priors on all 10 coefficients centred on a preset, std = width x max(|value|, typical)."""
    if not (math.isfinite(width) and width > 0):
        raise ValueError(f"prior width must be a positive number, got {width!r}")
    m = get_model(model)
    vals = m.coefficients()
    return {k: (float(vals[k]), width * max(abs(float(vals[k])), COEFF_TYPICAL[k])) for k in COEFFICIENT_NAMES}


def _pairs(spec: str, what: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in (x.strip() for x in spec.split(",") if x.strip()):
        if "=" not in item:
            raise ValueError(f"{what}: {item!r} is not key=value")
        k, v = (t.strip() for t in item.split("=", 1))
        out[k] = v
    return out


def parse_priors(prior: str | None = None, release: str | None = None) -> Priors:
    """``--prior NAME[:WIDTH]`` and ``--prior-release key=mean:std,...`` -> :class:`Priors`."""
    coefs: dict[str, tuple[float, float]] = {}
    if prior:
        name, _, w = prior.partition(":")
        try:
            width = float(w) if w else 1.0
        except ValueError:
            raise ValueError(f"--prior {prior!r}: the width after ':' must be a number") from None
        try:
            coefs = coefficient_prior(name.strip(), width)
        except KeyError:
            raise ValueError(f"--prior {prior!r}: unknown model {name!r}") from None
    rel: dict[str, tuple[float, float]] = {}
    for k, v in _pairs(release or "", "--prior-release").items():
        if k not in RELEASE_KEYS:
            raise ValueError(f"--prior-release: unknown key {k!r}; choose from {', '.join(RELEASE_KEYS)}")
        mean, _, std = v.partition(":")
        try:
            rel[k] = (float(mean), float(std))
        except ValueError:
            raise ValueError(f"--prior-release {k}={v!r}: expected mean:std") from None
    return Priors(coefficients=coefs, release=rel)


def parse_disc(spec: str | dict | None) -> Disc | None:
    """``mass=0.175,diameter=0.211,Ia=1.306e-3,Id=6.57e-4`` (or the same as a dict) -> a Disc.

    Keys :data:`DISC_KEYS` (kg, m, m^2, kg m^2); ``diameter`` or ``area`` (not both); keys left out keep
    :class:`~frisbee_gym.physics.Disc`'s defaults (the thesis's Ultrastar). None -> None (the default disc).
    """
    if spec is None:
        return None
    raw = _pairs(spec, "--disc") if isinstance(spec, str) else dict(spec)
    vals: dict[str, float] = {}
    for k, v in raw.items():
        if k not in DISC_KEYS:
            raise ValueError(f"--disc: unknown key {k!r}; choose from {', '.join(DISC_KEYS)}")
        try:
            vals[k] = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"--disc {k}={v!r}: not a number") from None
        if not (math.isfinite(vals[k]) and vals[k] > 0):
            raise ValueError(f"--disc {k}={v!r}: must be a positive number")
    if "diameter" in vals:
        if "area" in vals:
            raise ValueError("--disc: give diameter or area, not both")
        vals["area"] = math.pi * vals.pop("diameter") ** 2 / 4.0
    return Disc(**vals)
