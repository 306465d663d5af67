"""The estimator itself: its batched Jacobian against an independent formulation, and recovery of
coefficients and initial conditions where the truth is known."""

from __future__ import annotations

import math

import numpy as np

from frisbee_gym.identify.effects import WIND
from frisbee_gym.identify.fit import fit_flights, horizons
from frisbee_gym.identify.params import IC_TYPICAL, parse_fit
from frisbee_gym.identify.problem import Problem
from frisbee_gym.identify.synth import THESIS_LIKE, make_flights, truth_coefficients
from frisbee_gym.physics import get_model, param_matrix, public_to_thesis, simulate, thesis_to_public


def test_batched_jacobian_matches_central_differences_of_the_euler_formulation():
    """Columns of the one-call forward-difference Jacobian (quaternion kernel) against central
    differences of separate simulations in the thesis's Euler-angle form (App. B): two formulations,
    two difference schemes. Agreement to 2 % of the column norm (forward-difference truncation)."""
    data, truth = make_flights(THESIS_LIKE[:2], noise_m=0.0, seed=0, rate_hz=50, t_max=1.0)
    s0 = public_to_thesis(truth.initial)
    prob = Problem(data, "hummel-long", fit=("CDo", "CMa"), effects=(WIND,), initial_thesis=s0, rtol=1e-9)
    J = prob.jacobian(np.zeros(prob.n_u))
    model = get_model("hummel-long")
    t = data.flights[0].t

    def fly(params_row, s12):
        r = simulate(thesis_to_public(s12), model=model, params=params_row[None, :], t_eval=t, ground=False,
                     rtol=1e-11, atol=1e-11, formulation="euler")
        return r.position

    base = param_matrix(model)[0]
    m0 = 3 * len(t)
    checks = [(0, "CDo", 0.05 * 0.1769), (1, "CMa", 0.05 * 0.4338), (2, "wind_x", 1.0)]
    from frisbee_gym.physics import PARAM_INDEX

    for col, name, typ in checks:
        h = 1e-3 * typ
        p_plus, p_minus = base.copy(), base.copy()
        p_plus[PARAM_INDEX[name]] += h
        p_minus[PARAM_INDEX[name]] -= h
        d = (fly(p_plus, s0[0]) - fly(p_minus, s0[0])).ravel() / (2 * h) * prob.g_typ[col]
        np.testing.assert_allclose(J[:m0, col], d, atol=0.02 * np.linalg.norm(d) / math.sqrt(len(d)))
    # an initial condition: theta of flight 0 (thesis index 7)
    j = 7
    h = 1e-3 * IC_TYPICAL[j]
    sp, sm = s0[0].copy(), s0[0].copy()
    sp[j] += h
    sm[j] -= h
    d = (fly(base, sp) - fly(base, sm)).ravel() / (2 * h) * IC_TYPICAL[j]
    col = prob.n_global + list(prob.ic_free).index(j)
    np.testing.assert_allclose(J[:m0, col], d, atol=0.02 * np.linalg.norm(d) / math.sqrt(len(d)))
    # flight 1 does not depend on flight 0's initial conditions
    assert np.all(J[m0:, col] == 0)


def test_recovers_coefficients_and_initial_conditions():
    """All 10 coefficients and 22 initial conditions from two 1.5 s flights at 2 mm noise, the fit
    starting from guessed initial conditions. Every coefficient lands within 4.5 of its own reported
    standard deviations of the truth; the rms is at the noise (sqrt(3) x 2 mm, +-10 %); the release
    position and velocity come back to within 5 std."""
    data, truth = make_flights(THESIS_LIKE[:2], noise_m=0.002, seed=7, rate_hz=100, t_max=1.5)
    res = fit_flights(data, "hummel-long", fit=parse_fit("all"))
    assert res.success
    assert abs(res.rms_m / (math.sqrt(3) * 0.002) - 1) < 0.1
    tc = truth_coefficients(truth)
    for k, v in tc.items():
        assert abs(res.coefficients[k] - v) < 4.5 * res.coefficient_std[k] + 1e-12, (k, res.coefficients[k], v)
    s_true = public_to_thesis(truth.initial)
    for j in range(6):
        assert np.all(np.abs(res.initial_thesis[:, j] - s_true[:, j]) < 5 * res.initial_std[:, j] + 1e-4), j


def test_a_fit_that_runs_out_of_evaluations_says_so():
    """The declared model on flights with an undeclared wind cannot reach the noise. With a small cap,
    Levenberg-Marquardt stops on it, and the result must not claim convergence just because the robust
    polish after it changed chi^2 little. The same data with the wind effect and the default cap
    converge."""
    from frisbee_gym.identify.data import flag_outliers

    data, truth = make_flights(THESIS_LIKE[:2], noise_m=0.002, seed=41, rate_hz=50, t_max=1.5, wind=(2.0, -1.5, 0.0))
    data = flag_outliers(data)
    s0 = public_to_thesis(truth.initial)
    capped = fit_flights(data, "hummel-long", initial_thesis=s0, max_nfev=4)
    assert not capped.success and "max_nfev" in capped.message
    full = fit_flights(data, "hummel-long", effects=(WIND,), initial_thesis=s0)
    assert full.success and full.message.startswith("converged")


def test_map_posterior_combines_data_and_prior():
    """A Gaussian prior is one more residual row: for one coefficient the posterior variance is
    1 / (1 / var_data + 1 / var_prior) (two independent Gaussian measurements), and the ratio
    posterior std / prior std says which coefficients the data determine (CLa on two 1.5 s flights)
    and which they do not (CNr, the spin damping, invisible in 1.5 s of COM positions)."""
    from frisbee_gym.identify.data import flag_outliers
    from frisbee_gym.identify.params import COEFFICIENT_NAMES
    from frisbee_gym.identify.priors import Priors, coefficient_prior
    from frisbee_gym.identify.result import fit_result
    from frisbee_gym.identify.solver import SolveOutcome

    data, truth = make_flights(THESIS_LIKE[:2], noise_m=0.002, seed=3, rate_hz=100, t_max=1.5)
    data = flag_outliers(data)
    s0 = public_to_thesis(truth.initial)

    def at_truth(fit, priors, fit_ic=True):
        prob = Problem(data, "hummel-long", fit=fit, initial_thesis=s0, priors=priors, sigma=0.002, fit_ic=fit_ic)
        return fit_result(prob, SolveOutcome(u=np.zeros(prob.n_u), nfev=0, njev=0, success=True, message="at truth"))

    plain = at_truth(("CDo",), None, fit_ic=False).coefficient_std["CDo"]
    sd = 3.0 * plain
    post = at_truth(("CDo",), Priors(coefficients={"CDo": (0.2, sd)}), fit_ic=False)
    expect = 1.0 / math.sqrt(1.0 / plain ** 2 + 1.0 / sd ** 2)
    assert abs(post.coefficient_std["CDo"] / expect - 1) < 1e-6
    assert abs(post.prior_ratio["CDo"] - expect / sd) < 1e-6
    assert post.cost > post.ssr  # the prior's row counts in the MAP objective, not in the data's rms

    full = at_truth(COEFFICIENT_NAMES, Priors(coefficients=coefficient_prior("hummel-long", 1.0)))
    assert full.prior_ratio["CLa"] < 0.2
    assert full.prior_ratio["CNr"] > 0.9


def test_bounds_keep_an_undetermined_coefficient_physical():
    """The spin damping CNr is invisible in 1.5 s of COM positions. Started at an unphysical spin-up
    value (> 0, outside COEFF_BOUNDS), the fit starts just inside the bound and ends inside it."""
    from frisbee_gym.identify.params import COEFF_BOUNDS

    data, truth = make_flights(THESIS_LIKE[:2], noise_m=0.002, seed=7, rate_hz=50, t_max=1.5)
    res = fit_flights(data, "hummel-long", initial_thesis=public_to_thesis(truth.initial), coef_start={"CNr": 1e-3})
    lo, hi = COEFF_BOUNDS["CNr"]
    assert lo <= res.coefficients["CNr"] <= hi
    assert abs(res.rms_m / (math.sqrt(3) * 0.002) - 1) < 0.15


def test_vz_release_prior_acts_on_the_public_vertical_speed():
    """``--prior-release vz=MEAN:STD`` is on the public vertical release speed (up > 0, the thesis's
    -vz): a prior far narrower than the data's own information pulls the fitted release onto its mean,
    with the right sign, on each flight."""
    from frisbee_gym.identify.priors import Priors

    data, truth = make_flights(THESIS_LIKE[:2], noise_m=0.002, seed=5, rate_hz=50, t_max=1.0)
    s0 = public_to_thesis(truth.initial)
    vz_true = truth.initial[:, 5]
    target = float(np.mean(vz_true)) + 0.5
    res = fit_flights(data, "hummel-long", fit=(), initial_thesis=s0, priors=Priors(release={"vz": (target, 1e-4)}))
    np.testing.assert_allclose(-res.initial_thesis[:, 5], target, atol=0.01)


def test_a_release_on_its_bound_keeps_the_bound():
    """A staged fit's release that ends on a bound (a wobble rate held at 30 rad/s) starts the next stage
    on it: the bound stays (zero room on that side), it does not open as for a start outside."""
    from frisbee_gym.identify.params import IC_BOUNDS, IC_FREE

    data, truth = make_flights(THESIS_LIKE[:1], noise_m=0.002, seed=5, rate_hz=50, t_max=1.0)
    s0 = public_to_thesis(truth.initial)
    s0[0, 9] = IC_BOUNDS[9][1]  # thetad on its upper bound
    s0[0, 8] = IC_BOUNDS[8][1] + 5.0  # phid outside its upper bound: that side stays open
    prob = Problem(data, "hummel-long", fit=(), initial_thesis=s0)
    lo, hi = prob.u_bounds()
    free = list(np.nonzero(IC_FREE)[0])
    assert hi[free.index(9)] == 0.0 and np.isfinite(lo[free.index(9)])
    assert hi[free.index(8)] == np.inf


def test_all_paths_tries_every_long_horizon_and_keeps_the_lowest():
    # a 5-s flight (released 10 m up): the staged start continues over 2, 2.5, 3.1 and 3.9 s; with
    # all_paths the whole-flight fit runs from each of those solutions and keeps the lowest cost, a tie
    # going to the last horizon's (here the last one is already the best: the same fit as one path)
    data, _ = make_flights([(12.0, 50.0, 8.0, 0.0, 8.0, 10.0)], noise_m=0.01, seed=5, rate_hz=20, t_max=8.0)
    assert horizons(data) == (0.5, 1.0, 2.0, 2.5, 3.125, 3.906, None)
    one = fit_flights(data, "hummel-long")
    every = fit_flights(data, "hummel-long", all_paths=True)
    assert every.cost <= one.cost
    assert every.nfev > one.nfev  # the three other paths were fitted too
    np.testing.assert_array_equal(every.initial_thesis, one.initial_thesis)
