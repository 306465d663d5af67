"""The least-squares estimator of Hummel (2003) Ch. 3: coefficients and per-flight initial conditions.

:func:`fit_flights` fits the chosen coefficients (:mod:`.params`), the parameters of any added effects
(:mod:`.effects`) and each flight's initial conditions (:mod:`.problem`) with the solver of
:mod:`.solver`, and returns a :class:`.result.FitResult`. Without given initial conditions it starts
from :func:`.initial.guess_initial` and stages the fit over growing time horizons (:func:`horizons`), so
that a poor guess of attitude and spin does not trap it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from frisbee_gym.physics import Air, Disc

from .data import FlightSet, noise_sigma
from .effects import Effect
from .initial import guess_initial
from .params import parse_fit
from .priors import Priors
from .problem import Problem
from .result import FitResult, fit_result
from .solver import SolveOutcome, solve

__all__ = ["FitResult", "fit_flights", "horizons"]


@dataclass(frozen=True)
class _Setup:
    """What every stage of one call of :func:`fit_flights` shares."""

    data: FlightSet
    model: object
    fit: tuple[str, ...]
    effects: tuple[Effect, ...]
    disc: Disc | None
    air: Air | None
    sigma: float
    rtol: float
    fit_ic: bool
    max_nfev: int
    chi2_tol: float
    priors: Priors | None
    prior_sigma: float | None = None

    def problem(self, *, fit: tuple[str, ...] | None = None, initial_thesis: np.ndarray, effect_start=None,
                coef_start=None, horizon: float | None = None, sigma: float | None = None) -> Problem:
        return Problem(self.data, self.model, fit=self.fit if fit is None else fit, effects=self.effects,
                       disc=self.disc, air=self.air, initial_thesis=initial_thesis, effect_start=effect_start,
                       rtol=self.rtol, fit_ic=self.fit_ic, horizon=horizon, coef_start=coef_start,
                       priors=self.priors, sigma=self.sigma if sigma is None else sigma)


class _Counter:
    """Evaluations added up over a fit's stages."""

    def __init__(self) -> None:
        self.nfev = self.njev = 0

    def add(self, nfev: int, njev: int) -> None:
        self.nfev += nfev
        self.njev += njev


def fit_flights(data: FlightSet, model="hummel-long", *, fit: tuple[str, ...] | str | None = None,
                effects: tuple[Effect, ...] = (), initial_thesis: np.ndarray | None = None,
                effect_start: dict[str, dict[str, float]] | None = None, disc: Disc | None = None,
                air: Air | None = None, noise_m: float | None = None, fit_ic: bool = True,
                max_nfev: int = 60, rtol: float = 1e-6, chi2_tol: float = 0.1, spin_guess: float = 50.0,
                coef_start: dict[str, float] | None = None, progress: bool = False, desc: str = "fit",
                priors: Priors | None = None, horizon: float | None = None, all_paths: bool = False,
                prior_sigma: float | None = None) -> FitResult:
    """Fit the Ch. 3 model (+ effects) and per-flight initial conditions to measured flights.

    Args:
        data: the flights (outlier masks, if set by :func:`.data.flag_outliers`, exclude samples).
        model: preset name or :class:`~frisbee_gym.physics.AeroModel` to start from (a ``table`` model
            starts from its Table 3-2 linear approximation; the estimator fits the linear form).
        fit: coefficients to estimate (see :func:`.params.parse_fit`); the others stay at the model's values.
        effects: candidate effects to include, their parameters estimated too.
        initial_thesis: (N, 12) starting initial conditions. Default: :func:`.initial.guess_initial`,
            refined by fitting the initial conditions alone (coefficients held) on growing time horizons
            (:func:`horizons`: 0.5 s, 1 s, all). Flights longer than 3.3 s (horizons of 2 s and more)
            continue instead: the initial conditions alone up to 1 s, then everything (coefficients,
            effects) on each longer horizon from the shorter one's solution, then all.
        effect_start: starting values of effect parameters, ``{effect: {param: value}}``.
        disc: the disc's mass properties and size (default the thesis's Ultrastar).
        air: density, gravity (and a known wind, held).
        noise_m: per-axis noise for the robust loss scale; default from the data (:func:`.data.noise_sigma`).
        fit_ic: estimate the initial conditions too (default True).
        max_nfev: cap on residual evaluations of the main fit.
        rtol: integrator tolerance (1e-6 keeps the integration error near 1e-5 m, far below the noise).
        chi2_tol: converged when two iterations in a row lower chi^2 = SSR / sigma^2 by less than this.
        spin_guess: starting spin, rad/s, when the initial conditions are guessed.
        coef_start: starting coefficient values (default the model's), e.g. a previous fit's.
        progress: show a tqdm bar of iterations.
        desc: the progress bar's label.
        priors: Gaussian priors (:class:`.priors.Priors`): the fit is then a MAP estimate.
        horizon: fit only the samples within this many seconds of each flight's first one.
        all_paths: for long flights, run the whole-flight fit from every longer horizon's solution of the
            staged start (2 s and up), not only from the last, and keep the lowest cost (a tie within 1e-9
            going to the later horizon): where the whole flight's samples enter (a top view's landing
            rows) the step from one horizon alone can pick the basin by round-off. Each path's fit
            rescales its priors as ``prior_sigma`` says; the paths are compared on one objective, the
            first path's (:meth:`.result.FitResult.cost_at`).
        prior_sigma: the residual scale (m) the priors' rows are weighted with, held (the result's
            ``prior_sigma_m``: a restart given it minimises the same objective, so that costs compare).
            Default: the data's noise, and, where the fit stays above 1.5 x the noise (model error), a
            second fit with the priors weighted by the fit's own residual scale s_fit.

    Returns:
        A :class:`.result.FitResult`.
    """
    t_start = time.perf_counter()
    fit = parse_fit(fit) if not isinstance(fit, tuple) else fit
    sigma = noise_m if noise_m is not None else noise_sigma(data, data.outliers or None)
    setup = _Setup(data=data, model=model, fit=fit, effects=tuple(effects), disc=disc, air=air,
                   sigma=max(float(sigma), 1e-5), rtol=rtol, fit_ic=fit_ic, max_nfev=max_nfev, chi2_tol=chi2_tol,
                   priors=priors, prior_sigma=prior_sigma)
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=None, desc=desc, unit="iter", leave=False)
    count = _Counter()
    try:
        paths = [(initial_thesis, effect_start, coef_start)]
        if initial_thesis is None:
            paths = _staged_start(setup, coef_start, effect_start, horizon, spin_guess, bar, count)
            if not all_paths:
                paths = paths[-1:]
        best = None
        for start in reversed(paths):  # the last horizon's first: a tie keeps it
            prob, out = _first_solve(setup, *start, horizon, bar, count)
            prob, out = _rescaled(setup, prob, out, start[2], horizon, bar, count)
            r = prob.residual(out.u)
            cost, ssr = math.fsum(r * r), math.fsum(r[:prob.n_res] ** 2)  # FitResult.cost and .ssr
            ref = prob.sigma if best is None else best[3]
            cost = ssr + (ref / prob.sigma) ** 2 * (cost - ssr)  # on the first path's objective (cost_at)
            if best is None or cost < best[2] * (1 - 1e-9):
                best = (prob, out, cost, ref)
        prob, out = best[0], best[1]
    finally:
        if bar is not None:
            bar.close()
    return fit_result(prob, SolveOutcome(u=out.u, nfev=count.nfev, njev=count.njev, success=out.success,
                                         message=out.message), wall_s=time.perf_counter() - t_start)


def _first_solve(setup: _Setup, initial_thesis, effect_start, coef_start, horizon, bar, count: _Counter
                 ) -> tuple[Problem, SolveOutcome]:
    """Everything free from the given start, the priors' rows weighted by ``setup.prior_sigma`` (default
    the data's noise)."""
    prob = setup.problem(initial_thesis=initial_thesis, effect_start=effect_start, coef_start=coef_start,
                         horizon=horizon, sigma=setup.prior_sigma)
    out = solve(prob, sigma=setup.sigma, max_nfev=setup.max_nfev, chi2_tol=setup.chi2_tol, bar=bar)
    count.add(out.nfev, out.njev)
    return prob, out


def _rescaled(setup: _Setup, prob: Problem, out: SolveOutcome, coef_start, horizon, bar, count: _Counter
              ) -> tuple[Problem, SolveOutcome]:
    """With priors, no held ``prior_sigma`` and a fit above the noise (model error: the residual is
    s_fit, not sigma), the fit repeated once from its solution with the priors' rows scaled by s_fit:
    weighted by the noise, a prior would count (s_fit / sigma)^2 times less than the posterior
    covariance (from s_fit) says it does, so the MAP estimate and its std agree."""
    if setup.prior_sigma is not None or not len(prob.prior_c):
        return prob, out
    s_fit = math.sqrt(float(np.sum(prob.data_residual(out.u) ** 2)) / max(prob.n_res - prob.n_u, 1))
    if s_fit <= 1.5 * setup.sigma:
        return prob, out
    prob = setup.problem(initial_thesis=prob.unpack(out.u)[1], effect_start=prob.effect_values(out.u),
                         coef_start={**(coef_start or {}), **prob.coefficient_values(out.u)}, horizon=horizon,
                         sigma=s_fit)
    out = solve(prob, sigma=setup.sigma, max_nfev=setup.max_nfev, chi2_tol=setup.chi2_tol, bar=bar)
    count.add(out.nfev, out.njev)
    return prob, out


def _staged_start(setup: _Setup, coef_start, effect_start, horizon, spin_guess, bar, count: _Counter):
    """The guessed start refined over growing horizons: the initial conditions (and the effects'
    parameters) alone with the coefficients held, then, for long flights, a continuation of the whole
    fit over the longer horizons. Returns a list of ``(initial_thesis, effect_start, coef_start)``, one
    per longer horizon (one in all for short flights), the last horizon's last."""
    rel = setup.priors.release if setup.priors else {}
    initial = guess_initial(setup.data, setup.model, disc=setup.disc, air=setup.air,
                            spin=rel.get("spin", (spin_guess, 0))[0], height=rel.get("height", (1.0, 0))[0])
    stages = horizons(setup.data, horizon)
    long = [h for h in stages if h is not None and h > 1.0] if setup.fit else []
    if long:
        stages = tuple(h for h in stages if h is not None and h <= 1.0)
    if setup.fit_ic:
        eff_start = dict(effect_start or {})
        for stage in stages:
            pre = setup.problem(fit=(), initial_thesis=initial, effect_start=eff_start, coef_start=coef_start,
                                horizon=stage)
            out = solve(pre, sigma=setup.sigma, max_nfev=40, chi2_tol=1.0, bar=bar, robust=False)
            count.add(out.nfev, out.njev)
            initial = pre.unpack(out.u)[1]
            if setup.effects:
                eff_start = pre.effect_values(out.u)
        effect_start = eff_start
    out = [(initial, effect_start, coef_start)] if not long else []
    for stage in long:  # continuation over the time horizon, coefficients and effects included
        part = fit_flights(setup.data, setup.model, fit=setup.fit, effects=setup.effects, initial_thesis=initial,
                           effect_start=effect_start, disc=setup.disc, air=setup.air, noise_m=setup.sigma,
                           fit_ic=setup.fit_ic, max_nfev=setup.max_nfev, rtol=setup.rtol, chi2_tol=setup.chi2_tol,
                           coef_start=coef_start, priors=setup.priors, horizon=stage,
                           prior_sigma=setup.prior_sigma)
        count.add(part.nfev, part.njev)
        initial, coef_start = part.initial_thesis, part.coefficients
        effect_start = part.effect_start()
        out.append((initial, effect_start, coef_start))
    return out


def horizons(data: FlightSet, horizon: float | None = None) -> tuple[float | None, ...]:
    """The growing time horizons of the staged start.

    0.5 s, 1 s, then, for flights longer than 3.3 s, from 2 s up by a factor of 1.25 while below 0.95 x
    the longest flight (2, 2.5, 3.1, 3.9, 4.9 s for the 6 s drives), then the whole flight (or
    ``horizon``). The fine steps matter on the real drives: each stage starts from the last one's
    solution carried a little further (doubling, 2 s then all 6 s, ended the joint fit 30 % higher).

    Args:
        data: the flights.
        horizon: the last horizon (None: the whole flight).

    Returns:
        The horizons in seconds, the last one ``horizon``.
    """
    longest = max(float(f.t[f.observed][-1] - f.t[f.observed][0]) for f in data.flights)
    if horizon is not None:
        longest = min(longest, horizon)
    out: list[float | None] = [h for h in (0.5, 1.0) if h < longest]
    if 0.6 * longest > 2.0:
        h = 2.0
        while h < 0.95 * longest:
            out.append(round(h, 3))
            h *= 1.25
    return (*out, horizon)
