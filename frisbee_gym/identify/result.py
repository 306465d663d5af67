"""The estimator's answer, :class:`FitResult`, and its uncertainties.

Parameter uncertainties: ``cov = s^2 (J^T J)^-1`` (pseudo-inverse) with ``s^2`` the residual variance
over inliers, at the solution. They are the thesis's Sec. 3.6 statement that the variances scale with
the mean squared measurement noise (Hubbard and Alaways, 1989); they do not include model error. With
priors the posterior precision is ``J'J / s^2`` plus the priors' (:mod:`.priors`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from frisbee_gym.physics import COEFFICIENT_NAMES, PARAM_INDEX

from .params import IC_TYPICAL
from .problem import Problem
from .solver import SolveOutcome


@dataclass(frozen=True)
class EffectEstimate:
    """An added effect's fitted parameters.

    Attributes:
        name: the effect (``wind``, ``shear``, ``magnus``, ``spin_lift``, ``residual``).
        params: parameter name -> value (the winds: the air's velocity in the public frame, m/s).
        std: parameter name -> standard deviation.
    """

    name: str
    params: dict[str, float]
    std: dict[str, float]

    @property
    def wald(self) -> float:
        """The Wald statistic sum (value / std)^2 of its parameters: chi^2 with k degrees of freedom
        under "no effect"; below about 2k the data do not tell the effect from zero."""
        return math.fsum((v / max(self.std[k], 1e-300)) ** 2 for k, v in self.params.items())


@dataclass
class FitResult:
    """The estimator's answer (cf. ``scipy.optimize.OptimizeResult``)."""

    coefficients: dict[str, float]
    coefficient_std: dict[str, float]
    fitted: tuple[str, ...]
    effects: dict[str, EffectEstimate]
    initial_thesis: np.ndarray  # (N, 12) thesis-state initial conditions at each flight's t0
    initial_std: np.ndarray  # (N, 12)
    t0: np.ndarray  # (N,) time of each flight's first used sample
    residuals: list[np.ndarray]  # per flight (M_i, 3), model - measured, NaN where not used
    states: list[np.ndarray]  # per flight (M_i, 13) model states at the sample times
    params: np.ndarray  # (N, P) the parameter matrix of the solution
    rms_m: float  # sqrt(mean |p_model - p_measured|^2) over used samples
    ssr: float  # sum of squared residuals over the used samples' observed coordinates (m^2)
    n_residuals: int  # observed coordinates used (3 per sample for full tracks)
    n_parameters: int
    nfev: int
    njev: int
    success: bool
    message: str
    wall_s: float
    sigma_m: float  # per-axis residual standard deviation (m)
    jac: np.ndarray | None = field(default=None, repr=False)
    u: np.ndarray | None = field(default=None, repr=False)
    #: ssr plus the priors' rows (sigma^2 x the prior's chi^2): the MAP objective; = ssr without priors
    cost: float = math.nan
    n_samples: int = 0  # used samples (any coordinate observed)
    #: posterior std / prior std per parameter with a prior (coefficients by name, release priors as
    #: "flight:key"): near 1 the data say nothing about it, well below 1 they determine it
    prior_ratio: dict[str, float] = field(default_factory=dict)
    at_bound: list[str] = field(default_factory=list)  # coefficients that ended on a physical bound
    #: the residual scale (m) the priors' rows were weighted with (None without priors): a restart given
    #: it as ``prior_sigma`` minimises the same objective, so that its cost compares with this one's
    prior_sigma_m: float | None = None

    def __post_init__(self) -> None:
        if math.isnan(self.cost):
            self.cost = self.ssr

    def cost_at(self, prior_sigma: float | None) -> float:
        """The MAP cost with the priors' rows weighted by ``prior_sigma`` instead of ``prior_sigma_m`` (the
        rows scale with it): fits whose priors were weighted differently compared on one objective."""
        if self.prior_sigma_m is None or prior_sigma is None:
            return self.cost
        return self.ssr + (prior_sigma / self.prior_sigma_m) ** 2 * (self.cost - self.ssr)

    def effect_start(self) -> dict[str, dict[str, float]]:
        """The effects' fitted parameters as a later fit's ``effect_start``."""
        return {name: dict(e.params) for name, e in self.effects.items()}


def fit_result(prob: Problem, outcome: SolveOutcome, *, wall_s: float = 0.0) -> FitResult:
    """The :class:`FitResult` of ``prob`` at ``outcome.u``: residuals, states, the posterior covariance."""
    u = outcome.u
    r_all = prob.residual(u)
    J_all = prob.jacobian(u)
    n, k = prob.n_res, prob.n_u
    r, J = r_all[:n], J_all[:n]
    # exactly rounded sums: the order of the flights (or of a BLAS kernel's lanes) cannot move them
    ssr = math.fsum(r * r)
    cost = math.fsum(r_all * r_all)
    s2 = ssr / max(n - k, 1)
    # posterior precision J'J / s^2 + the priors' (diagonal in u); without priors cov = s^2 (J'J)^+
    P = J.T @ J / s2
    if len(prob.prior_c):
        P[prob.prior_idx, prob.prior_idx] += (prob.prior_scale / prob.prior_std) ** 2
    # scale to unit diagonal before inverting (conditioning), pseudo-inverse for unobservable directions
    d = np.sqrt(np.maximum(np.diag(P), 1e-300))
    cov_u = np.linalg.pinv(P / np.outer(d, d), rcond=1e-12) / np.outer(d, d)
    std_u = np.sqrt(np.maximum(np.diag(cov_u), 0.0))
    prior_ratio = {nm: float(std_u[j] * sc / sd) for nm, j, sc, sd in
                   zip(prob.prior_names, prob.prior_idx, prob.prior_scale, prob.prior_std, strict=True)}
    lo, hi = prob.u_bounds()
    tol = 1e-4  # scaled units: 1e-4 of the parameter's typical size
    at_bound = [prob.g_label[j][1] for j in range(prob.n_global)
                if u[j] - lo[j] < tol or hi[j] - u[j] < tol]
    params, s12 = prob.unpack(u)
    coeffs = {name: float(params[0, PARAM_INDEX[name]]) for name in COEFFICIENT_NAMES}
    cstd = {name: 0.0 for name in COEFFICIENT_NAMES}
    eff_params: dict[str, dict[str, float]] = {}
    eff_std: dict[str, dict[str, float]] = {}
    for kk, (kind, pname, col) in enumerate(prob.g_label):
        val = float(params[0, PARAM_INDEX[col]] - (prob.base[PARAM_INDEX[col]] if kind != "coef" else 0.0))
        sd = float(std_u[kk] * prob.g_typ[kk])
        if kind == "coef":
            cstd[pname] = sd
        else:
            eff_params.setdefault(kind, {})[pname] = val + (prob.base[PARAM_INDEX[col]] if kind in ("wind", "shear")
                                                            else 0.0)
            eff_std.setdefault(kind, {})[pname] = sd
    effects = {k: EffectEstimate(name=k, params=eff_params[k], std=eff_std[k]) for k in eff_params}
    ic_std = np.zeros((prob.n_flights, 12))
    if prob.n_ic:
        ic_std[:, prob.ic_free] = (std_u[prob.n_global:].reshape(prob.n_flights, prob.n_ic)
                                   * IC_TYPICAL[prob.ic_free])
    states = prob.states(u)
    residuals, st_list = [], []
    for i, f in enumerate(prob.data.flights):
        rr = np.full((len(f.t), 3), np.nan)
        ss = np.full((len(f.t), 13), np.nan)
        rr[prob.used[i]] = states[i, : prob.m_used[i], :3] - prob.meas[i]
        ss[prob.used[i]] = states[i, : prob.m_used[i]]
        residuals.append(rr)
        st_list.append(ss)
    return FitResult(
        coefficients=coeffs, coefficient_std=cstd, fitted=prob.fit, effects=effects, initial_thesis=s12,
        initial_std=ic_std, t0=prob.t0, residuals=residuals, states=st_list, params=params,
        rms_m=math.sqrt(ssr / max(sum(prob.m_used), 1)), ssr=ssr, n_residuals=n, n_parameters=k,
        nfev=outcome.nfev, njev=outcome.njev, success=outcome.success, message=outcome.message, wall_s=wall_s,
        sigma_m=math.sqrt(s2), jac=J, u=u, cost=cost, n_samples=sum(prob.m_used), prior_ratio=prior_ratio,
        at_bound=at_bound, prior_sigma_m=prob.sigma if len(prob.prior_c) else None,
    )
