"""The flight core: Hummel's (2003) 12-state Newton-Euler disc model, batched and compiled.

Public frame: x downrange, y left, z up, origin on the ground below the release point (see
:mod:`frisbee_gym.physics.frames` for every sign convention). This package knows nothing of Gymnasium.
"""

from .coefficients import (
    COEFFICIENT_NAMES,
    EXTRA_BASIS,
    EXTRA_NAMES,
    MODEL_NAMES,
    N_PARAMS,
    PARAM_INDEX,
    PARAM_NAMES,
    AeroModel,
    get_model,
)
from .disc import Air, Disc
from .flight import (
    FLIGHT_INTEGRATOR,
    METHOD_NAMES,
    Flyer,
    ReleaseOutcome,
    aero_coefficients,
    aero_loads,
    param_matrix,
    simulate,
    simulate_batch,
)
from .frames import (
    Release,
    normal_up,
    pose_to_state,
    public_to_thesis,
    release_state,
    release_states,
    thesis_to_public,
)
from .result import BatchResult, FlightResult

__all__ = [
    "COEFFICIENT_NAMES", "EXTRA_BASIS", "EXTRA_NAMES", "MODEL_NAMES", "N_PARAMS", "PARAM_INDEX", "PARAM_NAMES",
    "FLIGHT_INTEGRATOR", "METHOD_NAMES",
    "AeroModel", "get_model", "Air", "Disc", "Flyer", "ReleaseOutcome", "aero_coefficients", "aero_loads",
    "param_matrix",
    "simulate", "simulate_batch", "Release", "normal_up", "pose_to_state", "public_to_thesis", "release_state",
    "release_states", "thesis_to_public", "BatchResult", "FlightResult",
]
