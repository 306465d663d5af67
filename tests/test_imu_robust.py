"""The sensor-log loop's outcome does not hang on round-off (issue 19's knife-edge checks, on the synthetic
updraft and control logs of tests/test_imu_loop.py).

The loop, each throw's start from its own fit as ``frisbee-gym identify`` runs it, on the same logs three
ways that change nothing a sensor could tell apart:

* every value perturbed by about 1e-9 relative, each barometer reading once for the rows that hold it;
* the throws in the reverse order;
* the flight core and BLAS on one thread (a subprocess with the thread counts set);

and the same effects must be chosen, with the final chi^2 per degree of freedom the same to 1 %. Until
2026-12-25 the checks perturbed every row of the barometer apart, which made each row a reading of its own
(the loop finds readings where the logged pressure changes), and the loop's basin seemed to
hang on round-off, when it was the checks' perturbation that broke the logs' hold (docs/identify.md,
"Instrumented disc").

Marked ``robustness`` (about 80 s a loop on one core): ``.ci/run`` runs it in the robustness step.
"""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from frisbee_gym.identify.imucli import log_starts
from frisbee_gym.identify.imuloop import identify_sensor_logs
from frisbee_gym.identify.sensorlog import FLATBALL_INS
from tests.test_imu_loop import UPDRAFT, _logs

pytestmark = pytest.mark.robustness

SETS = {"updraft": UPDRAFT, "control": 0.0}
VARIANTS = ("perturbed", "reversed", "one-thread")


def _outcome(flights) -> dict:
    starts = log_starts(flights, FLATBALL_INS, coefficients=("CNr", "CLo"), model="hummel-long", disc=None,
                        air=None, workers=1)
    idn = identify_sensor_logs(flights, spec=FLATBALL_INS, starts=starts, coefficients=("CNr", "CLo"),
                               max_nfev=100)
    return {"effects": list(idn.effects_added), "chi2_dof": float(idn.after.chi2.sum() / idn.after.dof)}


_CHILD = """
import json, pickle, sys
from tests.test_imu_robust import _outcome
with open(sys.argv[1], "rb") as fh:
    flights = pickle.load(fh)
print(json.dumps(_outcome(flights)))
"""


def _one_thread(flights, tmp_path: Path) -> dict:
    path = tmp_path / "flights.pkl"
    path.write_bytes(pickle.dumps(flights))
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               MKL_NUM_THREADS="1")
    root = Path(__file__).parent.parent
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(root), env.get("PYTHONPATH")]))
    out = subprocess.run([sys.executable, "-c", _CHILD, str(path)], env=env, capture_output=True, text=True,
                         check=True, cwd=root)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _variant(flights, how: str, tmp_path: Path) -> dict:
    if how == "one-thread":
        return _one_thread(flights, tmp_path)
    if how == "reversed":
        return _outcome(flights[::-1])
    rng = np.random.default_rng(0)
    return _outcome(tuple(perturbed(f, rng) for f in flights))


def perturbed(flight, rng: np.random.Generator, rel: float = 1e-9):
    """``flight`` with every value times ``1 + rel N(0, 1)``: each IMU value on its own, each barometer
    reading once for all the rows that hold it (a held value is a copy: perturbing its rows apart would
    make each row a reading of its own, which no logger writes)."""
    data = flight.data * (1.0 + rel * rng.standard_normal(flight.data.shape))
    p = flight.data[:, 6]
    ok = np.isfinite(p)
    reading = np.cumsum(np.concatenate([[True], np.diff(p[ok]) != 0]))  # the reading each finite row holds
    data[ok, 6] = p[ok] * (1.0 + rel * rng.standard_normal(reading[-1]))[reading - 1]
    return replace(flight, data=data)


@pytest.fixture(scope="module")
def as_read():
    return {}


@pytest.mark.parametrize("how", VARIANTS)
@pytest.mark.parametrize("name", list(SETS))
def test_the_sensor_loop_survives_round_off(name, how, as_read, tmp_path):
    flights = _logs(SETS[name]).flights
    if name not in as_read:
        as_read[name] = _outcome(flights)
    base = as_read[name]
    other = _variant(flights, how, tmp_path)
    assert other["effects"] == base["effects"], (name, how, other, base)
    assert abs(other["chi2_dof"] / base["chi2_dof"] - 1.0) < 0.01, (name, how, other, base)
