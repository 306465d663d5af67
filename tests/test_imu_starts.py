"""The throws' own fits that start the joint fit on sensor logs (``identify.imucli.log_starts``): with each
fit's starts spread over worker processes, they give the fits run in one process, to the last bit (each
start is one deterministic computation, with one BLAS thread, whatever process runs it, and the fit reads
the starts' results in their order, stopping where a single process stops)."""

from __future__ import annotations

import pytest

from frisbee_gym.identify.imu import synthetic_sensor_log
from frisbee_gym.identify.imucli import log_starts
from frisbee_gym.identify.sensorlog import FLATBALL_INS
from tests.test_imu_joint import MOUNT, NOISE, PERIOD, RELEASES


def _flights():
    return synthetic_sensor_log(RELEASES, mount=MOUNT, spec=FLATBALL_INS, sample_period=PERIOD, noise=NOISE,
                                model="hummel-long", imu_delay=0.5 / FLATBALL_INS.imu_rate_hz, seed=4).flights


def test_the_starts_do_not_depend_on_the_workers():
    # one throw is enough: the pool runs a fit's starts (four row periods, then the spin phases), and the
    # phases stop early here (the second of twelve reaches the noise, measured), which is where the order of
    # reading matters
    flights = _flights()[:1]
    kw = dict(coefficients=(), model="hummel-long", disc=None, air=None)
    lines: list[str] = []
    serial = log_starts(flights, FLATBALL_INS, workers=1, **kw)
    spread = log_starts(flights, FLATBALL_INS, workers=2, log=lines.append, **kw)
    assert spread == serial  # dicts of floats: equal keys, values equal bit for bit
    assert [ln.split(":")[0] for ln in lines] == [flights[0].name]
    assert serial[0]["speed"] == pytest.approx(RELEASES[0][0], abs=0.1)  # the fit found its throw


def test_bad_workers_are_named():
    with pytest.raises(ValueError, match="workers must be at least 1"):
        log_starts(_flights(), FLATBALL_INS, coefficients=(), model="hummel-long", disc=None, air=None, workers=0)
