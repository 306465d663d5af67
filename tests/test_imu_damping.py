"""The sensor loop finds an undeclared wobble damping (``damping``, the effect the flatball-ins logs point to).

The real logs' wobble is a nutation that decays 4-6 x slower than Hummel's damping derivatives make it
(docs/identify.md, "The wobble is a nutation"). Here the two synthetic backhands of test_imu_joint (CNr = 2 x
Hummel's, CLo = 0.22, the real logs' rest noise) leave the hand wobbling (3 rad/s about one body axis) and fly
with CMq and CRp at 0.2 x Hummel's long-flight values. The declared model, with Hummel's damping, cannot hold
the wobble: each throw's own fit and the declared joint fit end far off (chi^2/dof 4.1e4). The loop must name
``damping``, recover the planted derivatives, and add nothing on the control set, the same wobbling throws
with Hummel's damping. Each set takes a few minutes, so both run in CI's robustness step
(``-m robustness -k damping``), not in the README's command.
"""

from __future__ import annotations

import pytest

from frisbee_gym.identify.imu import synthetic_sensor_log
from frisbee_gym.identify.imucli import log_starts
from frisbee_gym.identify.imuloop import LOFO_MARGIN, identify_sensor_logs
from frisbee_gym.identify.select import TIE_MARGIN
from frisbee_gym.identify.sensorlog import FLATBALL_INS
from tests.test_imu_joint import MOUNT, NOISE, PERIOD, PLANTED, RELEASES

pytestmark = pytest.mark.robustness

#: the planted damping, a fraction of Hummel's long-flight CMq and CRp (the logs' nutation: 0.17-0.25)
SCALE = 0.2
#: the hand's wobble at release, body-axis rad/s (the logs' first rows: 4-13 rad/s)
WOBBLE = ((3.0, 0.0), (0.0, -3.0))


def _loop(scale: float):
    releases = [(*r, *w) for r, w in zip(RELEASES, WOBBLE, strict=True)]
    model = PLANTED.replace(CMq=scale * PLANTED.CMq, CRp=scale * PLANTED.CRp)
    flights = synthetic_sensor_log(releases, mount=MOUNT, spec=FLATBALL_INS, sample_period=PERIOD, noise=NOISE,
                                   model=model, imu_delay=0.5 / FLATBALL_INS.imu_rate_hz, seed=3).flights
    starts = log_starts(flights, FLATBALL_INS, coefficients=("CNr", "CLo"), model="hummel-long", disc=None,
                        air=None, workers=1)
    return identify_sensor_logs(flights, spec=FLATBALL_INS, starts=starts, coefficients=("CNr", "CLo"),
                                max_nfev=100), model


def test_an_undeclared_wobble_damping_is_named_and_recovered():
    idn, planted = _loop(SCALE)
    assert idn.effects_added == ["damping"]
    first = idn.rounds[0]
    assert first.leader == "damping" and first.added
    # measured 2026-12-25: damping +16690 EBIC against wind +2820, spin_lift +1805, shear +489, magnus -4
    assert first.drops["damping"] > 2 * max(d for n, d in first.drops.items() if n != "damping")
    # the throws left out are predicted from their first 0.5 s (measured 2.72e8 -> 5.98e4)
    assert first.lofo_after < (1.0 - LOFO_MARGIN) * first.lofo_before
    # and nothing more: a second round's candidates all lose (measured -37 to -6)
    assert idn.rounds[1].leader is None
    fit = idn.after
    # from 4.13e4 per dof to the noise (measured 1.291; 1.29 from the truth)
    assert fit.chi2.sum() / fit.dof < 1.5
    v, s = fit.values("s1"), fit.std("s1")
    for name in ("CMq", "CRp", "CNr", "CLo"):
        # measured within 0.5, 0.4, 1.5 and 1.8 std (CMq -0.002868, CRp -0.002510 against -0.00288, -0.0025)
        assert abs(v[name] - getattr(planted, name)) < 3 * s[name], name


def test_nothing_is_added_on_the_wobbling_control_set_damping_declared():
    idn, _ = _loop(1.0)
    assert idn.effects_added == []
    # measured: wind -33.7, shear -24.7, magnus -7.4, spin_lift -14.7, damping -14.7
    assert max(idn.rounds[0].drops.values()) < TIE_MARGIN
    assert idn.before.chi2.sum() / idn.before.dof < 1.5
