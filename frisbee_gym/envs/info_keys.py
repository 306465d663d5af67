"""The landing's names in the envs' ``info``, and the old names kept one release as deprecated aliases.

The landing is ``range_m`` (x, downrange), ``lateral_m`` (y, left positive) and ``flight_time_s``
everywhere: :class:`~frisbee_gym.physics.FlightResult`, :class:`~frisbee_gym.physics.ReleaseOutcome`,
the info of ``FrisbeeThrow-v0`` (single and vector) and ``ArmThrow-v0``, and the CLI's JSON. Until the
next release the envs' info also carries each value under its old key (:data:`DEPRECATED_INFO_KEYS`,
listed in docs/envs.md); read the new keys.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

#: old info key -> the key that replaces it (both are in ``info`` until the next release).
DEPRECATED_INFO_KEYS: Mapping[str, str] = MappingProxyType(
    {"landing_x": "range_m", "landing_y": "lateral_m", "flight_time": "flight_time_s"}
)


def add_deprecated_aliases(info: dict[str, Any]) -> dict[str, Any]:
    """Copy each new landing key that ``info`` holds to its deprecated old key; returns ``info``."""
    for old, new in DEPRECATED_INFO_KEYS.items():
        if new in info:
            info[old] = info[new]
    return info
