"""System identification from measured flights (Hummel 2003, Ch. 3): closing the loop.

Fit the declared 10-coefficient model and each flight's initial conditions, diagnose the residual,
add the candidate effects that explain it (wind, Robins-Magnus side force, spin-dependent lift and
drag, a generic data-driven residual force), refit, and report. See docs/identify.md.

* :func:`read_flights` (:mod:`.data`): CSV in, validated :class:`FlightSet` out.
* :func:`fit_flights` (:mod:`.fit`): the least-squares estimator, a :class:`FitResult` out.
* :func:`identify` (:mod:`.diagnose`): the whole loop, an :class:`Identification` out.
* :func:`make_flights` (:mod:`.synth`): synthetic measured flights with known truth.
"""

from .data import DataError, Flight, FlightSet, flag_outliers, noise_sigma, read_flights, write_flights
from .diagnose import diagnose
from .effects import EFFECT_NAMES, LIBRARY, Effect
from .fit import fit_flights
from .result import FitResult
from .select import Identification, Trial, identify
from .synth import make_flights

__all__ = [
    "DataError", "Flight", "FlightSet", "flag_outliers", "noise_sigma", "read_flights", "write_flights",
    "Identification", "Trial", "diagnose", "identify", "EFFECT_NAMES", "LIBRARY", "Effect", "FitResult",
    "fit_flights", "make_flights",
]
