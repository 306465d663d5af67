"""The identification loop on synthetic measured flights where the truth is known (Sec. 3.3).

Truth: the hummel-long preset flying thesis-like releases (Sec. 3.3.2: about 13-14 m/s, 45-55 rad/s),
sampled at 100 Hz, 2 mm rms noise per axis (the thesis's 1-4 mm, Sec. 3.4.1), a stretch removed,
outliers planted. Expected rms at the noise: sqrt(3) x 2 mm = 3.46 mm for the 3-D error. Tolerances
on recovered parameters are multiples of the estimator's own standard deviations (a wrong
covariance or a biased fit fails them) plus a floor for the finite sample.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from frisbee_gym.identify.cli import main
from frisbee_gym.identify.data import write_flights
from frisbee_gym.identify.select import identify
from frisbee_gym.identify.synth import THESIS_LIKE, make_flights

NOISE = 0.002
RMS_NOISE = math.sqrt(3) * NOISE


def _data(seed, n_flights=2, **kw):
    return make_flights(THESIS_LIKE[:n_flights], noise_m=NOISE, seed=seed, n_outliers=3, rate_hz=100, t_max=2.0,
                        gap_fraction=0.2, **kw)


def test_control_set_adds_nothing():
    data, _ = _data(11)
    idn = identify(data, "hummel-long")
    assert idn.effects_added == []
    assert idn.after.rms_m < 1.15 * RMS_NOISE
    assert idn.before.rms_m == idn.after.rms_m  # nothing added: the best declared fit is before and after
    assert idn.diagnostics_after.white
    # the planted outliers (3 per flight, 0.3 m) are all caught
    assert sum(int(o.sum()) for o in idn.data.outliers) >= 6


@pytest.mark.slow
def test_wind_found_and_recovered():
    wind = (2.0, -1.5, 0.0)
    data, _ = _data(12, wind=wind)
    idn = identify(data, "hummel-long")
    assert idn.effects_added[0] == "wind"
    # 10 free coefficients absorb only part of the wind: the best declared fit stays well above the noise
    assert idn.before.rms_m > 1.3 * RMS_NOISE
    assert idn.after.rms_m < 1.15 * RMS_NOISE
    # the final fit is a converged minimum, so its std is meaningful: within 3 std (+1 cm/s) per axis
    assert idn.after.success
    p, s = idn.after.effects["wind"].params, idn.after.effects["wind"].std
    for k, w in zip(("wx", "wy", "wz"), wind, strict=True):
        assert abs(p[k] - w) < 3 * s[k] + 0.01, (k, p[k], s[k])


@pytest.mark.slow
# seeds 21 and 26 (3-3.5 min each) run in CI's robustness step (.ci/run), not in the README's test command,
# so that the default suite stays near 10 minutes on 2 cores
@pytest.mark.parametrize("seed", [13, pytest.param(21, marks=pytest.mark.robustness),
                                  pytest.param(26, marks=pytest.mark.robustness)])
def test_magnus_side_force_found_alone(seed):
    """Three flights: with the two of the other tests (spins 50 and 54 rad/s, speeds 13.5-14 m/s) a side
    force proportional to AdvR = d spin / 2v and one proportional to (v_ref/v)^2 are nearly collinear, and
    which of them wins is decided by the noise (magnus in 1 of 5 seeds, measured); a third release at
    46.5 rad/s separates them (magnus in 5 of 5: seeds 13, 21-24). Seed 13 also needs the generic residual's
    margin (select.TIE_MARGIN): its four free terms came within 2.8 EBIC of magnus and, without the
    margin, took its place (seen with a fresh install of the same pinned ranges). With seed 21 the forward
    rounds add the residual, spin_lift and magnus; the swap and the backward pass leave magnus alone.
    With seed 26 magnus's linearised score ranks it out of the round's refits; the swap puts it in the
    generic residual's place."""
    data, _ = _data(seed, n_flights=3, extra={"x_S_S": 0.08})
    idn = identify(data, "hummel-long")
    assert idn.effects_added == ["magnus"]
    assert idn.after.rms_m < 1.15 * RMS_NOISE
    p, s = idn.after.effects["magnus"].params["CS_S"], idn.after.effects["magnus"].std["CS_S"]
    assert abs(p - 0.08) < 5 * s + 0.01


@pytest.mark.slow
def test_an_effect_outside_the_library_is_explained_to_the_noise(tmp_path):
    """A drag growing as 1/v (a Reynolds-number effect, about 20 % of the drag): no named effect has it.
    What the data determine is checked: the declared model cannot follow it (the rms stays above the noise,
    the residual is not white), and the loop's final model does (rms at the noise, white residual).

    Which term carries the extra drag the data do not determine: over 9-14 m/s the terms v_ref/v,
    (v_ref/v)^2, CDo, a small headwind and a spin-dependent drag are nearly collinear. On this set the
    loop explains it with a 0.3 m/s wind and ``spin_lift`` (the second added by 3.4 EBIC, a close
    decision the report lists), and its drag along the fitted trajectory is then 4.5-4.7 % rms off the
    truth's, where the declared fit's is 1.8-2.4 % off: the positions fit better, the drag does not. So the
    drag is printed, not bounded. The report keys and the plot are written."""
    from frisbee_gym.identify.report import build_report, plot_residuals, write_report
    from frisbee_gym.physics import aero_loads

    data, truth = _data(14, extra={"x_D_vinv": 0.05})
    idn = identify(data, "hummel-long")
    assert idn.effects_added
    assert idn.after.rms_m < 1.15 * RMS_NOISE < idn.before.rms_m
    assert idn.diagnostics_after.white and not idn.diagnostics_before.white
    for i in range(data.n_flights):
        ok = np.all(np.isfinite(idn.after.states[i]), axis=1)
        st = idn.after.states[i][ok]
        d_fit = aero_loads(st, idn.after.params[i][None, :], model="hummel-long")["drag"]
        d_true = aero_loads(st, truth.params[None, :], model=truth.model)["drag"]
        rel = d_fit / d_true - 1
        print(f"flight {i}: drag off the truth by {np.sqrt(np.mean(rel ** 2)):.3f} rms, "
              f"{np.max(np.abs(rel)):.3f} at worst; effects {idn.effects_added}")
        assert np.all(np.isfinite(rel))
    rep = build_report(idn, "hummel-long")
    write_report(rep, tmp_path / "r.json")
    assert json.loads((tmp_path / "r.json").read_text())["effects_added"] == idn.effects_added
    plot_residuals(idn, tmp_path / "r.png")
    assert (tmp_path / "r.png").stat().st_size > 1000


def test_cli_report_keys(tmp_path):
    """The CLI on a small COM CSV writes the report keys docs/identify.md lists ("Report")."""
    data, _ = make_flights(THESIS_LIKE[:1], noise_m=NOISE, seed=2, rate_hz=50, t_max=1.0)
    csv = tmp_path / "f.csv"
    write_flights(csv, data.names, [f.t for f in data.flights], [f.position for f in data.flights])
    rep_path = tmp_path / "r.json"
    assert main([str(csv), "--quiet", "--fit", "none", "--effects", "none", "--report", str(rep_path)]) == 0
    rep = json.loads(rep_path.read_text())
    for key in ("rms_before_m", "rms_after_m", "effects_added", "effects", "coefficients", "n_flights",
                "n_samples"):
        assert key in rep
    assert rep["n_flights"] == 1 and rep["n_samples"] == len(data.flights[0].t)
    assert rep["effects_added"] == [] and rep["rms_after_m"] == rep["rms_before_m"]
    assert abs(rep["rms_after_m"] / RMS_NOISE - 1) < 0.25  # 50 samples: rms known to ~10 %
    # the noise level is the rms of the planted noise per sample over x, y, z (Gaussian: rms = robust)
    assert abs(rep["noise_level_m"] / RMS_NOISE - 1) < 0.25
    assert rep["rms_over_noise_level"] == pytest.approx(rep["rms_after_m"] / rep["noise_level_m"])


def test_cli_warns_when_the_fit_is_far_from_the_data(tmp_path, capsys):
    """A flight in a 10 m/s headwind fitted with the coefficients held and no effect allowed cannot be
    followed (the release alone cannot make up a wind that doubles the drag): the CLI says the fit is far
    from the data, converged or not. The same command on the still-air flight says nothing. Measured:
    272.6 mm, 71 x the noise level of 3.9 mm, against 3.29 mm in still air."""
    for wind, warned in (((-10.0, 0.0, 0.0), True), ((0.0, 0.0, 0.0), False)):
        data, _ = make_flights(THESIS_LIKE[:1], noise_m=NOISE, seed=2, rate_hz=50, t_max=1.5, wind=wind)
        csv = tmp_path / "f.csv"
        write_flights(csv, data.names, [f.t for f in data.flights], [f.position for f in data.flights])
        rep_path = tmp_path / "r.json"
        assert main([str(csv), "--quiet", "--fit", "none", "--effects", "none", "--report", str(rep_path)]) == 0
        err = capsys.readouterr().err
        rep = json.loads(rep_path.read_text())
        assert ("x the noise level" in err) == warned, (rep["rms_after_m"], err)
        assert (rep["rms_after_m"] > 10 * rep["noise_level_m"]) == warned


def test_alpha_range_shrinks_the_coefficient_error():
    """Sec. 3.4.1: a wider alpha range across flights pins the alpha derivatives. At the truth, the
    estimator's covariance for CLa and CDa (all 10 coefficients and the initial conditions free) shrinks
    when flights at other angles of attack join a flight at one angle."""
    from frisbee_gym.identify.data import flag_outliers
    from frisbee_gym.identify.params import COEFFICIENT_NAMES
    from frisbee_gym.identify.problem import Problem
    from frisbee_gym.identify.result import fit_result
    from frisbee_gym.identify.solver import SolveOutcome
    from frisbee_gym.physics import public_to_thesis

    def stds(releases):
        data, truth = make_flights(releases, noise_m=NOISE, seed=3, rate_hz=100, t_max=1.5)
        prob = Problem(flag_outliers(data), "hummel-long", fit=COEFFICIENT_NAMES,
                       initial_thesis=public_to_thesis(truth.initial))
        res = fit_result(prob, SolveOutcome(u=np.zeros(prob.n_u), nfev=0, njev=0, success=True, message="at truth"))
        return res.coefficient_std

    narrow = stds([THESIS_LIKE[0], THESIS_LIKE[0][:2] + (11.5, 0.0, 5.5, 1.0)])
    wide = stds([THESIS_LIKE[0], THESIS_LIKE[4]])
    assert wide["CLa"] < 0.7 * narrow["CLa"]
    assert wide["CDa"] < 0.7 * narrow["CDa"]


def _top(seed, **kw):
    """A top-view copy (x, y; z only at the last sample) of a two-flight set at 50 Hz: the truth is
    known, only what is seen changes. Expected rms at the noise: sqrt(2) x 2 mm (horizontal)."""
    from frisbee_gym.identify.synth import top_view

    data, truth = make_flights(THESIS_LIKE[:2], noise_m=NOISE, seed=seed, n_outliers=2, rate_hz=50, t_max=2.0,
                               **kw)
    return top_view(data), truth


@pytest.mark.slow  # 626 s at a load average of 7 on 2 cores (the top view's fits crawl): see the report
def test_top_view_control_adds_nothing():
    """Partial data must not create false effects: on a top view of a control set nothing is added,
    the rms is the horizontal noise, and before = after (the best declared fit is both)."""
    data, _ = _top(11)
    idn = identify(data, "hummel-long")
    assert idn.effects_added == []
    assert idn.after.rms_m < 1.15 * math.sqrt(2) * NOISE
    assert idn.before.rms_m == idn.after.rms_m
    assert sum(int(o.sum()) for o in idn.data.outliers) >= 4


#: What a top-view user knows about the releases that the camera does not see, as stated priors: the
#: thrower's height and vertical launch speed and the spin, each with a width (the truth: heights 1.0
#: and 0.9 m, vz 1.46 and 1.41 m/s, spin 50 and 54 rad/s, THESIS_LIKE[:2]).
TOP_PRIORS = "height=1.0:0.1,vz=1.5:0.5,spin=50:15"


@pytest.mark.slow
def test_top_view_control_with_release_priors_adds_nothing():
    """The release priors of the top-view wind test create no effect on the control set."""
    from frisbee_gym.identify.priors import parse_priors

    data, _ = _top(11)
    idn = identify(data, "hummel-long", priors=parse_priors(None, TOP_PRIORS))
    assert idn.effects_added == []
    assert idn.after.rms_m < 1.15 * math.sqrt(2) * NOISE


@pytest.mark.slow
def test_top_view_wind_is_not_told_from_the_release():
    """The top view of a wind set, with the stated release priors: what a 2-s top view determines.

    * The declared model, its vertical release free (the declared fit starts from four vertical speeds),
      follows the wind set to the horizontal noise: a top view cannot tell a (2, -1.5) m/s wind from a
      different vertical release, even with the thrower's priors. (From one start the fit stopped at
      3.40 mm or, the data perturbed by 1e-9, 3.63 mm, and the old loop added wind or spin_lift by
      round-off; from four starts it reaches 2.85 and 2.67 mm.)
    * So the loop may add a wind or nothing; it adds nothing else, and the final fit is at the noise.
      Nor is the wind's size determined: from the four-start declared fit the loop added ``shear`` at
      (0.80 +- 0.44, -0.02 +- 0.26) m/s, the part of the wind the release did not take, while the 1e-9
      perturbed copy added nothing.
    """
    from frisbee_gym.identify.priors import parse_priors

    data, _ = _top(12, wind=(2.0, -1.5, 0.0))
    idn = identify(data, "hummel-long", priors=parse_priors(None, TOP_PRIORS))
    assert idn.before.rms_m < 1.15 * math.sqrt(2) * NOISE
    assert idn.after.rms_m < 1.15 * math.sqrt(2) * NOISE
    assert len(idn.effects_added) <= 1 and set(idn.effects_added) <= {"wind", "shear"}, idn.effects_added


def test_cli_holdout_reports_each_held_flight(tmp_path):
    """--holdout: the model fitted on one file predicts each flight of another from its first
    --holdout-window s; the report has the issue's keys per held flight. A synthetic flight from the
    same truth, held model = truth (nothing fitted): the prediction is at the noise and lands
    near the last sample (taken up to 20 ms, 0.25 m, before the touchdown)."""
    fit_set, _ = make_flights(THESIS_LIKE[:1], noise_m=NOISE, seed=2, rate_hz=50, t_max=1.5)
    held, _ = make_flights(THESIS_LIKE[1:2], noise_m=NOISE, seed=5, rate_hz=50, t_max=5.0)
    paths = []
    for name, d in (("fit", fit_set), ("held", held)):
        p = tmp_path / f"{name}.csv"
        write_flights(p, d.names, [f.t for f in d.flights], [f.position for f in d.flights])
        paths.append(p)
    rep_path = tmp_path / "r.json"
    assert main([str(paths[0]), "--quiet", "--fit", "none", "--effects", "none", "--holdout", str(paths[1]),
                 "--holdout-window", "0.8", "--report", str(rep_path)]) == 0
    h = json.loads(rep_path.read_text())["holdout"]["s1"]
    for key in ("rms_before_m", "rms_after_m", "landing_error_before_m", "landing_error_after_m"):
        assert key in h
    assert h["rms_after_m"] < 0.05 and h["landing_error_after_m"] < 0.5  # last sample: < 20 ms before touchdown
