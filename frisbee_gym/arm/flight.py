"""One released disc flown to landing with little Python around the compiled kernel.

:func:`frisbee_gym.physics.simulate_batch` validates its arguments and builds its arrays on every call,
which costs several times the ~40 us the kernel needs for one env flight. :class:`SingleFlight` does
that work once (parameter row, tables, tolerances, output arrays) and then makes the very call
``simulate_batch`` makes for N = 1 (``kernels.fly_batch_serial``, quaternion formulation, no sample
times), so the landing is bit-for-bit ``simulate_batch``'s (``tests/test_arm_release.py``).
It belongs in ``frisbee_gym.physics`` (as a prepared-call API); it lives here while the lead rewrites
the physics, and it uses only the kernels' call signatures, which that rewrite keeps.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from frisbee_gym.physics import AeroModel, get_model
from frisbee_gym.physics import flight as _flight
from frisbee_gym.physics import kernels as _kernels
from frisbee_gym.physics.coefficients import tables_for


class Landing(NamedTuple):
    """Where and when a flight ended: ``landed`` False when it reached ``t_end`` or failed."""

    landed: bool
    x: float
    y: float
    flight_time: float


class SingleFlight:
    """A prepared single-flight call: ``SingleFlight(model=..., t_end=..., method=..., rtol=..., atol=...)``.

    ``fly(y13)`` flies the public 13-state ``y13`` (finite, unit quaternion, z >= 0: the caller's
    contract, as :func:`frisbee_gym.arm.release.disc_release` guarantees) and returns a :class:`Landing`.
    The object holds output scratch arrays, so one instance serves one caller (an env) at a time.
    """

    def __init__(self, *, model: AeroModel | str = "potts-crowther", t_end: float = 15.0, method: str = "ark3",
                 rtol: float = 3e-3, atol: float = 3e-4) -> None:
        m = get_model(model) if isinstance(model, str) else model
        if method not in _flight.H_MAX_METHOD:
            raise ValueError(f"method must be one of {sorted(_flight.H_MAX_METHOD)}, got {method!r}")
        for name, v in (("t_end", t_end), ("rtol", rtol), ("atol", atol)):
            if not (math.isfinite(float(v)) and float(v) > 0):
                raise ValueError(f"{name} must be positive, got {v!r}")
        self._P = _flight.param_matrix(m)
        self._kind = _flight._kind(m, self._P)
        self._tabs = tables_for(m).as_tuple()
        self._method = _kernels.METHOD_ARK3 if method == "ark3" else _kernels.METHOD_DP5
        self._args = (float(t_end), True, float(rtol), float(atol), float(_flight.H_MAX_METHOD[method]),
                      _flight.MAX_STEPS)
        self._Y0 = np.empty((1, 13))
        self._te = np.zeros((1, 0))
        self._states = np.empty((1, 0, 13))
        self.final = np.empty((1, 13))
        self._summary = np.empty((1, 6))

    def fly(self, y13: np.ndarray) -> Landing:
        """Fly one disc from ``y13`` to the ground (or ``t_end``)."""
        self._Y0[0] = y13
        t_end, ground, rtol, atol, h_max, max_steps = self._args
        _kernels.fly_batch_serial(self._Y0, self._P, self._kind, *self._tabs, _kernels.FORM_QUAT, self._method,
                                  t_end, ground, rtol, atol, h_max, max_steps, self._te, self._states, self.final,
                                  self._summary)
        s = self._summary[0].tolist()
        f = self.final[0]
        return Landing(s[0] > 0.5 and not s[5] > 0.5, float(f[0]), float(f[1]), s[1])
