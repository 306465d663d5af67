"""The library of candidate effects: small parameterised terms the thesis's 10-coefficient model lacks.

Every effect maps its parameters linearly onto columns of the flight core's per-flight parameter matrix
(:data:`frisbee_gym.physics.PARAM_INDEX`), so one batched simulation flies all perturbed flights of a
Jacobian. The extra aerodynamic force of the flight core (docs/api-contract.md) is

    F_extra = q A (dCD e_D + dCL e_L + dCS e_S),   q = rho |v_rel|^2 / 2,
    dC_k = sum_j c_kj phi_j,  phi = [1, alpha, alpha^2, S, S alpha, S^2, v_ref/v, (v_ref/v)^2],

with S = d omega_spin / (2 |v_rel|) the spin parameter (the thesis's AdvR), v_ref = 10 m/s, e_D along
-v_rel, e_L the lift direction and e_S = e_L x v_rel/|v_rel| (to the left of a level flight).

Named effects (parameter names as they appear in the report):

* ``wind``: a steady uniform wind, the velocity the air moves with, public frame (m/s)::

      v_rel = v - (wx, wy, wz)                                   -> columns wind_x, wind_y, wind_z

* ``shear``: a horizontal wind that grows with height, the neutral log law of the surface layer
  (the flight core's :func:`frisbee_gym.physics.kernels.wind_scale`), given by its value at
  :data:`SHEAR_ZREF` = 1.5 m (about the release height, where the shotshaper authors quote theirs)
  with the roughness length held at :data:`SHEAR_Z0` = 0.1 m::

      v_rel = v - (wx, wy, 0) ln(1 + z/z0) / ln(1 + zref/z0)     -> columns wind_x, wind_y
                                                                    (wind_z0 = z0, wind_zref = zref)

  z0 is held, not fitted: it enters through a logarithm, so over the 0-10 m a throw spans a factor
  of 3 in z0 changes the profile's shape little while it trades against the wind's size; two
  throws cannot separate them, and a free z0 near 0 makes the profile singular at the ground. 0.1 m
  is long grass (Stull 1988, Fig. 9.6) and the authors' own value. No vertical component: the
  surface layer's mean wind is horizontal. ``wind`` and ``shear`` share their columns, so at most
  one of them is in a model; which one the data prefer is decided by the same EBIC as any effect.

* ``magnus``: the Robins-Magnus side force the thesis neglects (Sec. 3.3.1, 3.4.1), proportional to
  the spin parameter::

      F_S = q A CS_S S e_S                                       -> column x_S_S

* ``spin_lift``: lift and drag depending on the spin parameter (Potts & Crowther's small effect)::

      dCL = CL_S S,  dCD = CD_S S                                -> columns x_L_S, x_D_S

* ``damping`` (sensor logs only, :data:`SENSOR_LIBRARY`): the pitch and roll damping derivatives CMq and
  CRp freed from the declared model's. A camera's track hardly sees them; an onboard gyro sees the wobble
  they damp, a nutation that decays at ``q A d (|CMq| + |CRp|) / (2 Id)`` (docs/identify.md, "The wobble
  is a nutation": the flatball-ins logs' decays 4-6 x slower than Hummel's long-flight values give)::

      M_roll = q A d CRp w_roll,  M_pitch = q A d CMq w_lat      -> columns CMq, CRp (values)

* ``residual``: a generic, data-driven residual force for effects in no library: a sparse
  combination of the 24 extra-force terms (SINDy-like: sequential selection over the library of terms
  in alpha, speed and spin, each term kept only where an information criterion says it explains the
  residual). Its parameters are named by their columns, e.g. ``x_D_vinv`` (a drag growing as 1/v, a
  Reynolds-number effect) or ``x_S_1`` (a constant side-force coefficient). Terms that the fitted
  coefficients already span (``x_L_1`` = CLo, ``x_L_a`` = CLa, ``x_D_1`` = CDo, ``x_D_a2`` ~ CDa)
  and the named effects' own columns are left out of its library.
"""

from __future__ import annotations

from dataclasses import dataclass

from frisbee_gym.physics import EXTRA_NAMES, PARAM_INDEX, get_model


@dataclass(frozen=True)
class Effect:
    """A candidate effect: named parameters, each added to one column of the parameter matrix.

    Attributes:
        name: the effect's name (``wind``, ``magnus``, ``spin_lift``, ``residual``).
        params: the parameter names in the report.
        columns: the parameter-matrix column each parameter adds to (``PARAM_INDEX`` names).
        typical: a typical magnitude per parameter (finite-difference step and scaling).
        units: unit of each parameter.
        equation: the effect's equation, in words and symbols.
    """

    name: str
    params: tuple[str, ...]
    columns: tuple[str, ...]
    typical: tuple[float, ...]
    units: tuple[str, ...]
    equation: str
    #: parameter-matrix columns the effect sets to a fixed value (``(column, value)``), e.g. the
    #: roughness length of ``shear``
    fixed: tuple[tuple[str, float], ...] = ()
    #: |parameter| <= bound in a fit (None: free); the winds: 15 m/s, a strong breeze, so that a
    #: direction the data do not see (a vertical wind against an unseen vz) cannot run away
    bound: float | None = None

    def __post_init__(self) -> None:
        if not (len(self.params) == len(self.columns) == len(self.typical) == len(self.units)):
            raise ValueError(f"effect {self.name}: params, columns, typical, units differ in length")
        for c in (*self.columns, *(c for c, _ in self.fixed)):
            if c not in PARAM_INDEX:
                raise ValueError(f"effect {self.name}: unknown parameter column {c!r}")

    def conflicts(self, other: Effect) -> bool:
        """True if the two effects write the same parameter-matrix columns (e.g. wind and shear)."""
        mine = set(self.columns) | {c for c, _ in self.fixed}
        return bool(mine & (set(other.columns) | {c for c, _ in other.fixed}))

    @property
    def k(self) -> int:
        return len(self.params)


WIND = Effect(
    name="wind",
    params=("wx", "wy", "wz"),
    columns=("wind_x", "wind_y", "wind_z"),
    typical=(1.0, 1.0, 1.0),
    units=("m/s", "m/s", "m/s"),
    equation="steady wind: v_rel = v - (wx, wy, wz), public frame, the velocity the air moves with",
    bound=15.0,
)
#: Roughness length (m) and reference height (m) of the ``shear`` effect's log-law profile.
SHEAR_Z0 = 0.1
SHEAR_ZREF = 1.5
SHEAR = Effect(
    name="shear",
    params=("wx", "wy"),
    columns=("wind_x", "wind_y"),
    typical=(1.0, 1.0),
    units=("m/s", "m/s"),
    equation=f"log-law wind: v_rel = v - (wx, wy, 0) ln(1 + z/z0) / ln(1 + zref/z0), (wx, wy) the wind at "
    f"zref = {SHEAR_ZREF:g} m, roughness z0 = {SHEAR_Z0:g} m held",
    fixed=(("wind_z0", SHEAR_Z0), ("wind_zref", SHEAR_ZREF)),
    bound=15.0,
)
MAGNUS = Effect(
    name="magnus",
    params=("CS_S",),
    columns=("x_S_S",),
    typical=(0.05,),
    units=("1",),
    equation="Robins-Magnus side force F_S = q A CS_S S e_S, S = d omega_spin / (2 v)",
)
SPIN_LIFT = Effect(
    name="spin_lift",
    params=("CL_S", "CD_S"),
    columns=("x_L_S", "x_D_S"),
    typical=(0.05, 0.05),
    units=("1", "1"),
    equation="spin-dependent lift and drag: dCL = CL_S S, dCD = CD_S S",
)

LIBRARY: dict[str, Effect] = {e.name: e for e in (WIND, SHEAR, MAGNUS, SPIN_LIFT)}
EFFECT_NAMES: tuple[str, ...] = (*LIBRARY, "residual")

#: Hummel's long-flight damping derivatives (App. A, Table 3-2), the typical size of ``damping``'s parameters
_LONG = get_model("hummel-long")
DAMPING = Effect(
    name="damping",
    params=("CMq", "CRp"),
    columns=("CMq", "CRp"),
    typical=(abs(_LONG.CMq), abs(_LONG.CRp)),
    units=("s/rad", "s/rad"),
    equation="the pitch and roll damping derivatives freed from the declared model's: M = q A d (CRp w_roll, "
    "CMq w_lat), the moments that damp a wobble (its nutation decays at q A d (|CMq| + |CRp|) / (2 Id))",
    bound=0.1,
)
#: Effects only an onboard log sees, beside :data:`LIBRARY` (the sensor loop's candidates,
#: :func:`frisbee_gym.identify.imuloop.candidates`). Their columns hold values, not increments.
SENSOR_LIBRARY: dict[str, Effect] = {e.name: e for e in (DAMPING,)}


def residual_effect(columns: tuple[str, ...] | list[str]) -> Effect:
    """The generic data-driven residual force restricted to the given extra-force columns."""
    cols = tuple(columns)
    for c in cols:
        if c not in EXTRA_NAMES:
            raise ValueError(f"residual effect: {c!r} is not an extra-force term ({', '.join(EXTRA_NAMES)})")
    return Effect(
        name="residual",
        params=cols,
        columns=cols,
        typical=tuple(0.02 for _ in cols),
        units=tuple("1" for _ in cols),
        equation="generic extra force q A (dCD e_D + dCL e_L + dCS e_S), dC_k = sum_j c_kj phi_j over "
        + " + ".join(cols),
    )


def residual_library(fitted: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """Extra-force terms the generic residual may use, given the fitted coefficient names.

    Left out: terms the fitted coefficients span exactly or nearly (they would be unidentifiable), and
    the named effects' own columns (so a Magnus force is named ``magnus``, not ``residual``).
    """
    spanned = {"CLo": ("x_L_1",), "CLa": ("x_L_a",), "CDo": ("x_D_1",), "CDa": ("x_D_a2",)}
    drop = {c for name in fitted for c in spanned.get(name, ())}
    drop |= {c for e in LIBRARY.values() for c in e.columns}
    return tuple(c for c in EXTRA_NAMES if c not in drop)


def parse_effects(spec: str, *, known: tuple[str, ...] = EFFECT_NAMES) -> tuple[str, ...] | None:
    """``auto`` -> None (all candidates), ``none`` -> (), else a comma list of names in ``known``."""
    s = spec.strip().lower()
    if s == "auto":
        return None
    if s in ("none", ""):
        return ()
    names = tuple(x.strip() for x in s.split(",") if x.strip())
    for n in names:
        if n not in known:
            raise ValueError(f"unknown effect {n!r}; choose from {', '.join(known)}, or auto / none")
    return names
