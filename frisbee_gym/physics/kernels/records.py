"""The named records, codes and parameter columns that every kernel module reads."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..coefficients import COEFFICIENT_NAMES, EXTRA_START, PARAM_INDEX


class KernelModel(NamedTuple):
    """The coefficient model as the kernels read it: the kind code (``coefficients.KIND_*``, plus
    :data:`KIND_EXTRA` when extra-force terms are set) and the P&C tables
    (:class:`~frisbee_gym.physics.coefficients.SplineTables`; placeholders for linear models). The entry
    points take it whole and unpack it once per flight: the right-hand side gets the arrays one by one,
    as a tuple field read per evaluation costs a reference count each time (measured +30-40 % per
    evaluation)."""

    kind: int
    t1x: np.ndarray
    t1c: np.ndarray
    n1: np.ndarray
    t2x: np.ndarray
    t2y: np.ndarray
    t2c: np.ndarray


class Integration(NamedTuple):
    """How the kernels integrate: formulation (:data:`FORM_QUAT`/``FORM_EULER``), method
    (:data:`METHOD_DP5`/``METHOD_ARK3``), stop time (s), stop at the ground, tolerances, largest step (s)
    and the step cap."""

    form: int
    method: int
    t_end: float
    ground: bool
    rtol: float
    atol: float
    h_max: float
    max_steps: int


FORM_QUAT = 0
FORM_EULER = 1
#: Added to the model's kind code when any extra-force coefficient is non-zero (flight.py sets it);
#: without it aero() skips the 24 extra terms, which every preset leaves at zero.
KIND_EXTRA = 8
METHOD_DP5 = 0
METHOD_ARK3 = 1
#: internal state of the gyroscopic split (METHOD_ARK3), see :func:`rhs_split`
N_SPLIT = 15

# Parameter columns, by name from coefficients.PARAM_INDEX (compile-time constants to numba)
_CLO, _CLA, _CDO, _CDA, _CMO, _CMA, _CRR, _CMQ, _CRP, _CNR = (PARAM_INDEX[k] for k in COEFFICIENT_NAMES)
_M, _IA, _ID, _AREA, _DIAM, _RHO, _G, _WX, _WY, _WZ, _WZ0, _WZREF = (PARAM_INDEX[k] for k in (
    "mass", "Ia", "Id", "area", "diameter", "rho", "g", "wind_x", "wind_y", "wind_z", "wind_z0", "wind_zref"))
_X0 = EXTRA_START
