"""Shared fixtures: thesis initial states and small helpers."""

from __future__ import annotations

import numpy as np
import pytest

#: Flight f2302's estimated initial state (Table 3-3 / App. A second x0 set), thesis frame and order.
F2302 = np.array([-9.03e-01, -6.33e-01, -9.13e-01, 1.34e01, -4.11e-01, 1.12e-03,
                  -7.11e-02, 2.11e-01, -1.49e01, -1.48e00, 5.43e01, 5.03e00])


@pytest.fixture
def f2302() -> np.ndarray:
    return F2302.copy()
