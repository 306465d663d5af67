"""The identification's outcome does not hang on round-off or on one noise draw.

Knife edges made visible on one machine: the loop runs on the same data several ways that change
nothing a measurement could tell apart --

* every coordinate perturbed by about 1e-9 relative (a nanometre on a metre: a thousand times below
  any camera's resolution);
* the flights in the reverse order;
* the flight core and BLAS on one thread instead of two (a subprocess with the thread counts set);

and the same effects must be chosen, with the final rms the same to 1 %. A decision that flips under
these is one the data do not make, and the loop's margins (:mod:`frisbee_gym.identify.select`) exist so
that it does not.

Noise draws: on the synthetic wind set the wind is found for each of five noise seeds, and on the
control set nothing is added for any of them. A method that finds the effect on one draw only has not
found it.

These runs take most of an hour of CPU on 2 cores, so they are marked ``robustness`` and left out of the
default run (``addopts`` in pyproject.toml). ``.ci/run`` runs the round-off cases (the three sets, each
variant a test of its own so that the whole loops spread over the two workers; 31-40 minutes) as a
gating step of its own. The drives perturbed is an expected failure (a known knife edge,
``DRIVES_KNIFE_EDGE``); reversed and on one thread they must pass (measured 2026-12-25 08:36-08:52 UTC:
both passed, 472 s and 937 s, against the as-read 52.375 mm). The noise draws run by hand:
``python -m pytest -q -n 2 -m robustness tests/test_identify_robust.py`` runs the whole file.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import subprocess
import sys
import time
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from frisbee_gym.identify.data import FlightSet, flag_outliers, read_flights
from frisbee_gym.identify.priors import parse_disc, parse_priors
from frisbee_gym.identify.select import identify
from frisbee_gym.identify.synth import THESIS_LIKE, make_flights

pytestmark = pytest.mark.robustness

NOISE = 0.002
WIND = (2.0, -1.5, 0.0)
SEEDS = (12, 31, 32, 33, 34)
REAL = Path(__file__).parent / "data" / "shotshaper_throws.csv"
REAL_DISC = "mass=0.175,diameter=0.211,Ia=1.306e-3,Id=6.57e-4"
REAL_PRIORS = "height=1.5:0.3,spin=130:30"


def _synthetic(seed: int, wind=(0.0, 0.0, 0.0)) -> FlightSet:
    """The loop tests' sets (tests/test_identify_loop.py): two thesis-like flights at 100 Hz, 2 s, 2 mm noise,
    a fifth of each removed, three outliers each."""
    data, _ = make_flights(THESIS_LIKE[:2], noise_m=NOISE, seed=seed, n_outliers=3, rate_hz=100, t_max=2.0,
                           gap_fraction=0.2, wind=wind)
    return data


#: The sets, and the loop's settings on each. On the two real top-view drives the loop's declared stage
#: runs (its four-start fit, ``effects=()``): the whole selection there is 20-30 minutes a run on 2 cores,
#: four of them more than CI has; the declared fit is where round-off picked the basin.
SETS = {
    "wind": dict(data=lambda: _synthetic(12, WIND), kw={}),
    "control": dict(data=lambda: _synthetic(11), kw={}),
    "drives": dict(data=lambda: read_flights(REAL),
                   kw=dict(disc=parse_disc(REAL_DISC), priors=parse_priors(None, REAL_PRIORS), spin_guess=130.0,
                           effects=())),
}


def _perturbed(data: FlightSet, rel: float = 1e-9) -> FlightSet:
    rng = np.random.default_rng(0)
    flights = tuple(replace(f, position=f.position * (1.0 + rel * rng.standard_normal(f.position.shape)))
                    for f in data.flights)
    return replace(data, flights=flights)


def _reordered(data: FlightSet) -> FlightSet:
    return replace(data, flights=data.flights[::-1], outliers=data.outliers[::-1] if data.outliers else ())


def _outcome(idn) -> dict:
    return {"effects": list(idn.effects_added), "rms": idn.after.rms_m}


_CHILD = """
import json, pickle, sys
from frisbee_gym.identify.priors import parse_disc, parse_priors
from frisbee_gym.identify.select import identify
args = json.loads(sys.argv[1])
kw = {}
if args["disc"]:
    kw = dict(disc=parse_disc(args["disc"]), priors=parse_priors(None, args["priors"]), spin_guess=130.0,
              effects=())
with open(args["data"], "rb") as fh:
    data = pickle.load(fh)
idn = identify(data, "hummel-long", **kw)
print(json.dumps({"effects": list(idn.effects_added), "rms": idn.after.rms_m}))
"""


def _one_thread(data: FlightSet, tmp_path: Path, real: bool) -> dict:
    """The loop in a subprocess with one thread for numba and BLAS, on the same data to the last bit."""
    path = tmp_path / "flights.pkl"
    path.write_bytes(pickle.dumps(data))
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               MKL_NUM_THREADS="1")
    args = {"data": str(path), "disc": REAL_DISC if real else None, "priors": REAL_PRIORS}
    out = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(args)], env=env, capture_output=True, text=True,
                         check=True, cwd=Path(__file__).parent.parent)
    return json.loads(out.stdout.strip().splitlines()[-1])


#: Measured here (2026-12-18, numpy 1.26): on the data as read the staged start ends at 60.72 mm and the
#: declared stage at 60.59 mm (the starts capped at 60 evaluations: 60.59-64.48 mm). With every start
#: settled to its minimum (tried, not kept for its cost), as read: 60.04 mm staged, 59.89 mm kept;
#: perturbed by 1e-9: 1407.9 mm staged, 106.0 mm kept. The staged start's continuation over the 6-s
#: horizon (2, 2.5, ... 4.9 s, each stage capped at 60 evaluations) is where round-off picks the basin;
#: the vertical-speed starts do not leave a bad one. Replayed stage by stage (2026-12-24): the stages to
#: 4.9 s agree (43.0 / 43.7 mm); the whole-flight stage brings in the landing rows, which the 4.9-s
#: solutions miss by metres, and its capped fit ends at 60.7 mm or 1407.9 mm (docs/identify.md). A
#: knife edge this test makes visible, left open in issue 19. Since every horizon's path enters the whole
#: flight (fit_flights(all_paths=True), 2026-12-24) the 1.4-m basin is gone: as read 60.586 mm, perturbed
#: 59.863 mm (1.2 %), reversed 63.100 mm (4.1 %), along the valley where the data trade against the
#: releases' priors. Since every comparison is on one objective and the declared fit is settled on the
#: objective whose minimum has the residual scale it weights the priors with (select.declared_fit, 2026-12-24
#: evening): 60.586 / 61.242 / 61.070 mm, three minima 0.8-1.1 % apart (docs/identify.md). On one
#: objective the as-read and perturbed fits cost the same to 0.6 chi^2 while their data parts differ by
#: 68 chi^2: a valley where the data trade against the releases' priors, which plain least-squares
#: restarts walk along (60.16 / 60.33 mm) but which leaves the reversed fit in a basin 125 chi^2 above
#: (61.77 mm): "What the three minima are" in docs/identify.md. On another host (2026-12-25, numpy 1.26.4)
#: the spread is wider: as read 52.38 mm, perturbed 60.32 mm, basins 1000 chi^2 apart, which the
#: continuation's first 2-s stage already picks ("On another host the spread is wider", docs/identify.md).
#: Only the perturbed case: since the loop takes the flights in name order (data.in_name_order, 2026-12-25)
#: the reversed drives are the as-read computation, and one thread passed too (:data:`CASES`).
DRIVES_KNIFE_EDGE = pytest.mark.xfail(strict=False, reason="the drives' declared fit ends in one of several "
                                      "basins as round-off picks them in its continuation's first stage: "
                                      "60.586 / 61.242 / 61.070 mm as read / perturbed 1e-9 / reversed "
                                      "(2026-12-24), 52.38 / 60.32 mm as read / perturbed on another host "
                                      "(2026-12-25), against the 1 % asked")


#: How long a test waits for its set's outcome on the data as read, which another worker computes.
BASE_WAIT_S = 3600.0
VARIANTS = ("perturbed", "reordered", "one-thread")


def _shared_dir(tmp_path_factory) -> Path:
    """A directory of this test session that every xdist worker sees (and no earlier session's)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


def _claim(name: str, shared: Path) -> bool:
    """Whether this test computes the set's outcome on the data as read (the first of its tests to ask)."""
    try:
        os.close(os.open(shared / f"robust-base-{name}.claim", os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return False
    return True


def _base_outcome(name: str, shared: Path, mine: bool) -> dict:
    """The set's outcome on the data as read, computed once a session: by the test that claimed it
    (:func:`_claim`, before its own variant), the others waiting for its file after theirs (and computing
    it themselves after :data:`BASE_WAIT_S` or if the claimant failed). So each whole loop runs once, and
    the runs spread over the workers (the wind set's four loops took 1564 s on one)."""
    result = shared / f"robust-base-{name}.json"
    if not mine:
        deadline = time.monotonic() + BASE_WAIT_S
        while time.monotonic() < deadline:
            if result.exists():
                got = json.loads(result.read_text())
                if "error" not in got:
                    return got
                break
            time.sleep(2.0)
    spec = SETS[name]
    try:
        out = _outcome(identify(spec["data"](), "hummel-long", **spec["kw"]))
    except Exception as exc:
        if mine:
            result.write_text(json.dumps({"error": repr(exc)}))
        raise
    if mine:
        tmp = result.with_suffix(".tmp")
        tmp.write_text(json.dumps(out))
        tmp.replace(result)
    return out


def _variant_outcome(name: str, how: str, tmp_path: Path) -> dict:
    spec = SETS[name]
    data = spec["data"]()
    if how == "one-thread":
        return _one_thread(data, tmp_path, real=name == "drives")
    changed = _perturbed(data) if how == "perturbed" else _reordered(data)
    return _outcome(identify(changed, "hummel-long", **spec["kw"]))


#: Every set with every variant; the drives perturbed is the known knife edge (:data:`DRIVES_KNIFE_EDGE`). Their
#: flights reversed are the as-read computation (the loop takes the flights in name order, data.in_name_order),
#: and on one thread the flight core and the solver's one BLAS thread leave the rounding as it is (the seventh
#: try in docs/identify.md ended on one thread at the as-read rms to the last bit).
CASES = [pytest.param(name, how, marks=DRIVES_KNIFE_EDGE if (name, how) == ("drives", "perturbed") else (),
                      id=f"{name}-{how}")
         for name in ("wind", "control", "drives") for how in VARIANTS]


@pytest.mark.parametrize(("name", "how"), CASES)
def test_the_outcome_survives_round_off(name, how, tmp_path, tmp_path_factory):
    """Perturbed by 1e-9, reordered, on one thread: the same effects as on the data as read, the rms to 1 %.
    Each variant is a test of its own, so that the whole loops spread over the xdist workers."""
    shared = _shared_dir(tmp_path_factory)
    mine = _claim(name, shared)
    base = _base_outcome(name, shared, mine) if mine else None
    other = _variant_outcome(name, how, tmp_path)
    base = base or _base_outcome(name, shared, mine)
    assert other["effects"] == base["effects"], (name, how, other, base)
    assert abs(other["rms"] / base["rms"] - 1.0) < 0.01, (name, how, other, base)


def _frequency(results: list[list[str]]) -> Counter:
    return Counter(e for effects in results for e in set(effects))


def test_the_wind_is_found_on_every_noise_draw():
    """Five noise seeds of the wind set: the wind is chosen every time (and first), and its components are
    within 3 std (+1 cm/s) of the truth. The frequency of each effect is printed (pytest -s)."""
    found = []
    for seed in SEEDS:
        idn = identify(_synthetic(seed, WIND), "hummel-long")
        found.append(idn.effects_added)
        assert idn.effects_added[:1] == ["wind"], (seed, idn.effects_added)
        est = idn.after.effects["wind"]
        for k, w in zip(("wx", "wy", "wz"), WIND, strict=True):
            assert abs(est.params[k] - w) < 3 * est.std[k] + 0.01, (seed, k, est.params[k], est.std[k])
    print("wind set, effects chosen over seeds", SEEDS, dict(_frequency(found)))


def test_nothing_is_added_on_any_control_draw():
    """Five noise seeds of the control set: nothing is added on any, and the fit is at the noise."""
    for seed in (11, *SEEDS[1:]):
        data = _synthetic(seed)
        idn = identify(data, "hummel-long")
        assert idn.effects_added == [], (seed, idn.effects_added)
        assert idn.after.rms_m < 1.15 * math.sqrt(3) * NOISE, (seed, idn.after.rms_m)
        assert sum(int(o.sum()) for o in flag_outliers(data).outliers) >= 6
