"""Compiled (numba) equations of motion and the batched adaptive integrators.

Nothing here allocates per right-hand-side call; vectors are kept as scalar triples.

Two formulations of the same physics share :func:`aero` (the thesis's force and moment model, written
once, covariant, so it is evaluated in whichever frame the state is kept in):

* ``FORM_QUAT`` (default): public frame (x downrange, y left, z up); state
  ``[x y z vx vy vz qw qx qy qz wx wy wz]``, unit quaternion body->world (body z = disc normal, up) and
  world angular velocity. Singularity-free: no angle is divided by a cosine.
* ``FORM_EULER``: the thesis's 12-state Euler-angle form, literally App. B ``discfltEOM.m``, in the
  thesis frame (x forward, y right, z down), state ``[x y z vx vy vz phi theta phid thetad gammad gamma]``.
  It divides by cos(theta) and is singular at theta = +-90 deg; it exists as the independent check.

Two integrators:

* ``METHOD_DP5``: adaptive Dormand-Prince 5(4) on either formulation (the default; accurate at tight
  tolerances).
* ``METHOD_ARK3``: an additive (IMEX) Runge-Kutta method, Kennedy & Carpenter's ARK3(2)4L[2]SA, on the
  *gyroscopic split* of the quaternion form (:func:`rhs_split`). A spinning disc has a fast, lightly
  damped nutation mode (Ia/Id x spin, ~95 rad/s for the common throw) that caps any explicit method's
  step at ~0.04 s whatever the tolerance. The split integrates the one term that carries it, the
  rotation of the in-plane angular velocity about the disc normal, implicitly (a closed-form 3x3
  solve), and everything else explicitly, so the step is set by accuracy alone. It is the fast choice at
  the loose tolerances that RL and batch work use (landing point within 1 cm at ``rtol=1e-2``,
  docs/benchmarks.md).

The kernels, by job (each module's functions are re-exported here, so ``kernels.fly_batch_serial`` etc.
keep working):

* :mod:`.records`: :class:`KernelModel`, :class:`Integration`, the form, method and kind codes, and the
  parameter columns.
* :mod:`.aerodynamics`: the coefficients (:func:`coefficients`) with the post-stall model, the wind
  profile (:func:`wind_scale`) and the force and moment model (:func:`aero`).
* :mod:`.rhs`: the right-hand sides :func:`rhs_quat`, :func:`rhs_euler` and :func:`rhs_split`.
* :mod:`.stepping`: step-size control, dense output, the apex and the landing (shared by both methods).
* :mod:`.integrators`: :func:`fly` (DP5) and :func:`fly_ark` (ARK3) with their tableaux.
* :mod:`.drivers`: the batch (:func:`fly_batch_serial`, :func:`fly_batch_parallel`) and the single-flight
  fast paths (:func:`fly_state`, :func:`fly_state_flat`, :func:`fly_release`).
* :mod:`.loads`: :func:`loads_quat` and :func:`coefficient_curves` along given states or angles.

Every function is compiled with :func:`frisbee_gym.physics.jit.njit_cached`, whose disk cache is keyed on
all the sources a kernel imports (these modules, ``coefficients.py``, ``frames.py``), so an edit of any of
them recompiles what it reaches (DEVELOPERS.md, "The numba cache").
"""

from .aerodynamics import aero, coefficients, wind_scale
from .drivers import fly_batch_parallel, fly_batch_serial, fly_release, fly_state, fly_state_flat
from .integrators import ARK_AE, ARK_AI, ARK_B, ARK_C, ARK_D, ARK_G, fly, fly_ark
from .loads import coefficient_curves, loads_quat
from .records import (
    FORM_EULER,
    FORM_QUAT,
    KIND_EXTRA,
    METHOD_ARK3,
    METHOD_DP5,
    N_SPLIT,
    Integration,
    KernelModel,
)
from .rhs import from_split, rhs_euler, rhs_quat, rhs_split, to_split

__all__ = [
    "ARK_AE", "ARK_AI", "ARK_B", "ARK_C", "ARK_D", "ARK_G", "FORM_EULER", "FORM_QUAT", "KIND_EXTRA", "METHOD_ARK3",
    "METHOD_DP5", "N_SPLIT", "Integration", "KernelModel", "aero", "coefficient_curves", "coefficients", "fly",
    "fly_ark", "fly_batch_parallel", "fly_batch_serial", "fly_release", "fly_state", "fly_state_flat", "from_split",
    "loads_quat", "rhs_euler", "rhs_quat", "rhs_split", "to_split", "wind_scale",
]
