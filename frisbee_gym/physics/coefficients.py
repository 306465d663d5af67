"""Aerodynamic coefficient models of Hummel (2003): the three presets of Sec. 3.5 and custom ones.

Two kinds of model share one parameter layout (:data:`PARAM_INDEX`):

* ``linear``: the 10-coefficient model of Ch. 3 (eq. 3.1-3.8) as App. B ``discfltEOM.m`` runs it
  (``CoefUsed = 1``)::

      CL = CLo + CLa*alpha                               lift, eq. 2.6 / 3.1
      CD = CDo + CDa*(alpha - alpha0)^2, alpha0 = -CLo/CLa   drag, eq. 2.5 / 3.2
      CM = CMo + CMa*alpha (+ CMq*omega_lat)             pitch moment, eq. 2.9 / 3.4
      roll  = sqrt(d/g)*CRr*omega_spin + CRp*omega_roll  (code form; the text's eq. 2.8 differs)
      spin-down moment = CNr*omega_spin                  (code form: no q A d factor)

* ``table``: ``CoefUsed = 2``: CL, CD, CM from the Potts & Crowther (2002) tables through not-a-knot
  cubic splines (MATLAB ``interp1(..., 'spline')``), roll from the CRr(alpha, AdvR) table through a
  tensor-product not-a-knot spline (``interp2(..., 'spline')``), with the damping terms CMq, CRp, CNr
  of the model. The linear fields of a table model hold the Table 3-2 linear approximation of the
  same wind-tunnel data (used only as a starting point for identification).

Presets (Sec. 3.5):

* ``hummel-short``: all ten short-flight estimates (simulation S-1).
* ``hummel-long``: short-flight estimates with the long-flight (f2302) damping (S-2).
* ``potts-crowther``: P&C tables with the long-flight damping (S-3, and the common throw of Fig. 2-9).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any, Literal

import numpy as np
from scipy.interpolate import CubicSpline

MODEL_NAMES: tuple[str, ...] = ("potts-crowther", "hummel-short", "hummel-long")

COEFFICIENT_NAMES: tuple[str, ...] = (
    "CLo", "CLa", "CDo", "CDa", "CMo", "CMa", "CRr", "CMq", "CRp", "CNr",
)

#: Basis of the extra aerodynamic force used to represent effects the thesis model lacks
#: (see :func:`frisbee_gym.physics.kernels.aero`): [1, alpha, alpha^2, S, S alpha, S^2, v_ref/v, (v_ref/v)^2].
EXTRA_BASIS: tuple[str, ...] = ("1", "a", "a2", "S", "Sa", "S2", "vinv", "vinv2")
EXTRA_AXES: tuple[str, ...] = ("D", "L", "S")
EXTRA_V_REF = 10.0  # m/s, reference speed of the vinv basis terms
EXTRA_NAMES: tuple[str, ...] = tuple(f"x_{ax}_{b}" for ax in EXTRA_AXES for b in EXTRA_BASIS)

PARAM_NAMES: tuple[str, ...] = COEFFICIENT_NAMES + (
    "mass", "Ia", "Id", "area", "diameter", "rho", "g", "wind_x", "wind_y", "wind_z",
    "wind_z0", "wind_zref",
) + EXTRA_NAMES
PARAM_INDEX: dict[str, int] = {name: i for i, name in enumerate(PARAM_NAMES)}
N_PARAMS = len(PARAM_NAMES)
EXTRA_START = PARAM_INDEX[EXTRA_NAMES[0]]

KIND_LINEAR = 0
KIND_TABLE = 1

# ----------------------------------------------------------------------------------------------
# Outside the measured range: the normal-force (flat-plate) model (docs/physics.md, "Outside the
# measured range"; kernels.coefficients evaluates it)

#: The measured angle-of-attack range, rad: Potts & Crowther's wind-tunnel sweep (-10..30 deg, App. A's
#: tables), also the range the thesis's linear presets approximate (Sec. 3.5). Inside it every preset is
#: the thesis's, bit for bit.
ALPHA_LO = math.radians(-10.0)
ALPHA_HI = math.radians(30.0)
#: Widths of the C1 (smoothstep) blends from each end of the measured range into the plate model, rad:
#: 30 -> 45 deg ends at the thesis's stall angle (Sec. 2.2.4, "about 45 deg"); -10 -> -25 deg, the same
#: width on the other side.
POST_STALL_BLEND_HI = math.radians(15.0)
POST_STALL_BLEND_LO = math.radians(15.0)
#: Drag of a circular flat plate face-on to the flow (Hoerner, *Fluid-Dynamic Drag*, 1965, p. 3-16:
#: 1.17): the post-stall model's drag at 90 deg. (Viterna & Corrigan's CDmax = 1.11 + 0.018 AR gives
#: 1.13 for the disc's aspect ratio 4/pi.)
CD90 = 1.17
#: Centre of pressure of the post-stall normal force ahead of the disc's centre, in diameters, at small
#: incidence: the quarter chord of thin-aerofoil theory. It moves to the centre as cos(alpha), so CM = 0
#: face-on.
XCP_PLATE = 0.25
#: Angle over which the CRr table's end tangent saturates beyond its alpha grid (-5..30 deg), rad.
CRR_SATURATION = math.radians(2.5)


@dataclass(frozen=True)
class AeroModel:
    """An aerodynamic coefficient set (immutable). Make custom ones with :meth:`replace`.

    ``extra`` holds the 24 extra-force coefficients ``x_{D,L,S}_{basis}`` (zero in every preset).
    Outside the measured angle-of-attack range (:data:`ALPHA_LO` .. :data:`ALPHA_HI`) every model, table
    or linear, blends into the same normal-force (flat-plate) model (:data:`CD90`, :data:`XCP_PLATE`;
    :func:`frisbee_gym.physics.kernels.coefficients`).
    """

    name: str
    kind: Literal["linear", "table"]
    CLo: float
    CLa: float
    CDo: float
    CDa: float
    CMo: float
    CMa: float
    CRr: float
    CMq: float
    CRp: float
    CNr: float
    extra: tuple[float, ...] = (0.0,) * len(EXTRA_NAMES)

    def __post_init__(self) -> None:
        if self.kind not in ("linear", "table"):
            raise ValueError(f"AeroModel.kind must be 'linear' or 'table', got {self.kind!r}")
        for name in COEFFICIENT_NAMES:
            v = float(getattr(self, name))
            if not np.isfinite(v):
                raise ValueError(f"coefficient {name} must be finite, got {v!r}")
            object.__setattr__(self, name, v)
        if self.kind == "linear" and self.CLa == 0.0:
            raise ValueError("CLa must be non-zero (alpha0 = -CLo/CLa)")
        extra = tuple(float(x) for x in self.extra)
        if len(extra) != len(EXTRA_NAMES) or not np.all(np.isfinite(extra)):
            raise ValueError(f"extra must be {len(EXTRA_NAMES)} finite numbers")
        object.__setattr__(self, "extra", extra)

    @property
    def kind_code(self) -> int:
        return KIND_LINEAR if self.kind == "linear" else KIND_TABLE

    def coefficients(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in COEFFICIENT_NAMES}

    def replace(self, **changes: Any) -> AeroModel:
        """A copy with fields changed; extra-force terms may be given by name (``x_S_S=0.05``)."""
        extra = list(self.extra)
        for key in [k for k in changes if k in EXTRA_NAMES]:
            extra[EXTRA_NAMES.index(key)] = float(changes.pop(key))
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise ValueError(f"unknown AeroModel field(s): {sorted(unknown)}")
        changes.setdefault("extra", tuple(extra))
        return dataclasses.replace(self, **changes)


# Short flights, estimated (App. A code values; Table 3-2 prints CNr -7.1e-6, the code +7.1e-6).
_SHORT = dict(CLo=0.3331, CLa=1.9124, CDo=0.1769, CDa=0.685, CMo=-0.0821, CMa=0.4338, CRr=0.00171)
_SHORT_DAMPING = dict(CMq=-0.005, CRp=-0.0055, CNr=0.0000071)
# Long flight f2302 damping (App. A, Table 3-2).
_LONG_DAMPING = dict(CMq=-1.44e-2, CRp=-1.25e-2, CNr=-3.41e-5)
# Table 3-2 linear approximation of Potts & Crowther (2002).
_PC_LINEAR = dict(CLo=0.2, CLa=2.96, CDo=0.08, CDa=2.72, CMo=-0.02, CMa=0.13, CRr=-3e-3)


def get_model(name: str) -> AeroModel:
    """One of the thesis's coefficient presets, by name (see :data:`MODEL_NAMES`)."""
    if isinstance(name, AeroModel):
        return name
    if name == "hummel-short":
        return AeroModel(name=name, kind="linear", **_SHORT, **_SHORT_DAMPING)
    if name == "hummel-long":
        return AeroModel(name=name, kind="linear", **_SHORT, **_LONG_DAMPING)
    if name == "potts-crowther":
        return AeroModel(name=name, kind="table", **_PC_LINEAR, **_LONG_DAMPING)
    raise ValueError(f"unknown model {name!r}; choose one of {', '.join(MODEL_NAMES)}")


# ----------------------------------------------------------------------------------------------
# Potts & Crowther tables (App. A CL_data, CD_data, CM_data, CRr_data; see THESIS-NOTES.md)


def _load(name: str) -> np.ndarray:
    text = resources.files("frisbee_gym").joinpath("data", name).read_text()
    return np.loadtxt(text.splitlines(), comments="#")


#: AdvR rows of the CRr table as App. A lists them, and its alpha columns (rad).
CRR_ADVR = np.array([2.0, 1.04, 0.69, 0.35, 0.17, 0.0])
CRR_ALPHA = np.array([
    -0.0873, -0.0698, -0.0524, -0.0349, -0.0175, 0.0, 0.0175, 0.0349, 0.0524, 0.0698, 0.0873, 0.1047,
    0.1222, 0.1396, 0.1571, 0.1745, 0.1920, 0.2094, 0.2269, 0.2443, 0.2618, 0.5236,
])


@dataclass(frozen=True)
class SplineTables:
    """Piecewise-polynomial form of the P&C tables, in the arrays the numba kernels read.

    The three 1-D tables (0 CL, 1 CD, 2 CM) share one breakpoint grid, the union of their own knots,
    so that the kernels find the interval once for all three: ``t1x[k, :n1[k]]`` (equal rows) are the
    breakpoints and ``t1c[k, i, p]`` the coefficient of ``(x - x_i)^(3-p)`` on interval i. Each
    table's spline is built on its own knots first and then re-expanded about the extra breakpoints, which leaves every
    polynomial piece unchanged. ``t2x`` (alpha) and ``t2y`` (AdvR, ascending) are the CRr
    grid; ``t2c[i, j, p, q]`` the coefficient of ``dx^(3-p) dy^(3-q)`` on cell (i, j).
    """

    t1x: np.ndarray
    t1c: np.ndarray
    n1: np.ndarray
    t2x: np.ndarray
    t2y: np.ndarray
    t2c: np.ndarray

    def as_tuple(self) -> tuple[np.ndarray, ...]:
        return (self.t1x, self.t1c, self.n1, self.t2x, self.t2y, self.t2c)


def _cardinal(x: np.ndarray) -> np.ndarray:
    """Not-a-knot cubic cardinal splines on grid x: coefficients [p, interval, i]."""
    return CubicSpline(x, np.eye(len(x)), axis=0, bc_type="not-a-knot").c


def _on_grid(cs: CubicSpline, grid: np.ndarray) -> np.ndarray:
    """The pieces of cubic spline ``cs`` re-expanded about every point of ``grid`` (a refinement of
    its own knots): (len(grid) - 1, 4) coefficients of ``(x - grid[j])^(3-p)``."""
    out = np.empty((len(grid) - 1, 4))
    for j, u in enumerate(grid[:-1]):
        i = min(max(int(np.searchsorted(cs.x, u, side="right")) - 1, 0), len(cs.x) - 2)
        a, b, c, d = cs.c[:, i]
        h = u - cs.x[i]  # Taylor shift of the piece on interval i to the new left end u
        out[j] = (a, 3 * a * h + b, (3 * a * h + 2 * b) * h + c, ((a * h + b) * h + c) * h + d)
    return out


@lru_cache(maxsize=1)
def potts_crowther_tables() -> SplineTables:
    """The P&C tables as not-a-knot splines, exactly as MATLAB's ``interp1``/``interp2`` 'spline' build them."""
    raw = [_load(f"potts_crowther_{k}.txt") for k in ("CL", "CD", "CM")]
    grid = np.unique(np.concatenate([r[:, 0] for r in raw]))
    n = len(grid)
    for name, r in zip(("CL", "CD", "CM"), raw, strict=True):
        if abs(r[0, 0] - ALPHA_LO) > 1e-4 or abs(r[-1, 0] - ALPHA_HI) > 1e-4:
            raise ValueError(f"the {name} table spans {r[0, 0]:.4f}..{r[-1, 0]:.4f} rad, not the measured range")
    t1x = np.tile(grid, (3, 1))
    t1c = np.stack([_on_grid(CubicSpline(r[:, 0], r[:, 1], bc_type="not-a-knot"), grid) for r in raw])
    n1 = np.full(3, n, dtype=np.int64)
    z = _load("potts_crowther_CRr_6x22.txt")  # rows AdvR (2 ... 0), columns alpha
    if z.shape != (len(CRR_ADVR), len(CRR_ALPHA)):
        raise ValueError(f"CRr table has shape {z.shape}, expected 6x22")
    order = np.argsort(CRR_ADVR)
    y = CRR_ADVR[order]
    z = z[order]  # z[j_y, i_x]
    bx = _cardinal(CRR_ALPHA)  # [p, a, i]
    by = _cardinal(y)  # [q, b, j]
    t2c = np.einsum("ji,pai,qbj->abpq", z, bx, by)
    return SplineTables(
        t1x=np.ascontiguousarray(t1x), t1c=np.ascontiguousarray(t1c), n1=n1,
        t2x=CRR_ALPHA.copy(), t2y=np.ascontiguousarray(y), t2c=np.ascontiguousarray(t2c),
    )


@lru_cache(maxsize=1)
def dummy_tables() -> SplineTables:
    """Placeholder tables for linear models (the kernels never read them)."""
    return SplineTables(
        t1x=np.zeros((3, 4)), t1c=np.zeros((3, 1, 4)), n1=np.full(3, 2, dtype=np.int64),
        t2x=np.zeros(2), t2y=np.zeros(2), t2c=np.zeros((1, 1, 4, 4)),
    )


def tables_for(model: AeroModel) -> SplineTables:
    return potts_crowther_tables() if model.kind == "table" else dummy_tables()
