"""The solver of the joint fit: Levenberg-Marquardt with an active set for the physical bounds, then a
robust polish.

1. Levenberg-Marquardt (MINPACK, plain least squares, unbounded: the fast path) to the minimum.
2. If it left the physical bounds (:meth:`.problem.Problem.u_bounds`), the parameters that left are
   held on their bounds (an active set) and LM runs again on the others from its solution, until none
   leaves. A bounded trust-region reflective (TRF) fit from LM's solution moved inside is tried as well,
   and the lower of the two kept: an active set can hold a parameter that a later step would bring
   back inside.
3. The robust polish: TRF with the Huber loss, ``f_scale`` = 3 sigma, so samples beyond 3 sigma count
   linearly; it moves only what LM moved.

Every stage stops when chi^2 = SSR / sigma^2 changes by less than ``chi2_tol``. Gross outliers are removed
before (:func:`.data.flag_outliers`); the Huber polish keeps the smaller ones from biasing the fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from threadpoolctl import threadpool_limits

from .problem import Problem

__all__ = ["SolveOutcome", "solve"]


@dataclass(frozen=True)
class SolveOutcome:
    """What :func:`solve` returns.

    Attributes:
        u: the solution in scaled variables.
        nfev: residual evaluations.
        njev: Jacobian evaluations (one batched simulation each).
        success: whether the fit converged (not stopped by its evaluation cap).
        message: why it stopped.
    """

    u: np.ndarray
    nfev: int
    njev: int
    success: bool
    message: str


@dataclass(frozen=True)
class _Stage:
    """One least-squares stage's answer: the solution, evaluations, status and the held mask."""

    u: np.ndarray
    nfev: int
    success: bool
    message: str
    held: np.ndarray


class _Jacobian:
    """The problem's Jacobian, counted, with the progress bar's rms on each call."""

    def __init__(self, prob: Problem, bar) -> None:
        self.prob, self.bar, self.calls = prob, bar, 0

    def __call__(self, u: np.ndarray) -> np.ndarray:
        self.calls += 1
        if self.bar is not None:
            self.bar.update(1)
            rms_mm = 1e3 * math.sqrt(3 * float(np.mean(self.prob.residual(u) ** 2)))
            self.bar.set_postfix(rms_mm=f"{rms_mm:.2f}")
        return self.prob.jacobian(u)


def _restricted(base: np.ndarray, free: np.ndarray):
    """The full vector from its ``free`` entries, the others held at ``base``."""
    def full(v: np.ndarray) -> np.ndarray:
        w = base.copy()
        w[free] = v
        return w
    return full


def _lm(prob: Problem, jac: _Jacobian, u0: np.ndarray, free: np.ndarray, ftol: float, max_nfev: int):
    """Levenberg-Marquardt over the ``free`` entries of u, the others held at ``u0``."""
    full = _restricted(u0, free)
    sol = least_squares(lambda v: prob.residual(full(v)), u0[free], jac=lambda v: jac(full(v))[:, free],
                        method="lm", x_scale="jac", ftol=ftol, xtol=1e-10, gtol=1e-12, max_nfev=max_nfev)
    return full(sol.x), sol


def _active_set(prob: Problem, jac: _Jacobian, lo: np.ndarray, hi: np.ndarray, ftol: float, max_nfev: int
                ) -> tuple[_Stage, np.ndarray]:
    """LM, then LM again with each parameter that left its bound held there, until none leaves (each
    round holds at least one more parameter, so at most n_u rounds). Returns the stage and LM's first,
    unbounded solution.

    (A bounded TRF fit from LM's solution alone crawled: on the wind set it stopped 100 chi^2 above the
    minimum, "converged", with the wind 5 std off.)"""
    held = np.zeros(prob.n_u, dtype=bool)
    u, sol = _lm(prob, jac, np.zeros(prob.n_u), ~held, ftol, max_nfev)
    u_lm, nfev = u, sol.nfev
    while True:
        out = ((u < lo) | (u > hi)) & ~held
        if not np.any(out):
            break
        held |= out
        u = np.clip(u, lo, hi)
        if not np.any(~held):
            break
        u, sol = _lm(prob, jac, u, ~held, ftol, max_nfev)
        nfev += sol.nfev
    u = np.clip(u, lo, hi)  # the held parameters sit on their bounds; nothing leaves them
    return _Stage(u=u, nfev=nfev, success=sol.status > 0, message=str(sol.message), held=held), u_lm


def _bounded_alternative(prob: Problem, jac: _Jacobian, stage: _Stage, u_lm: np.ndarray, lo: np.ndarray,
                         hi: np.ndarray, ftol: float, max_nfev: int) -> _Stage:
    """The bounded TRF fit from LM's solution moved inside the bounds; the lower of it and the active
    set's solution. (In a continuation's short horizons the active set held the real drives' fit 15 x
    above its minimum; on the wind set the active set wins.)"""
    pad = 1e-3 * (hi - lo).clip(max=1.0)
    alt = least_squares(prob.residual, np.clip(u_lm, lo + pad, hi - pad), jac=jac, method="trf", bounds=(lo, hi),
                        x_scale="jac", ftol=ftol, xtol=1e-10, gtol=1e-12, max_nfev=max_nfev)
    r_act = prob.residual(stage.u)
    if float(alt.fun @ alt.fun) < float(r_act @ r_act):
        return _Stage(u=alt.x, nfev=stage.nfev + alt.nfev, success=alt.status > 0, message=str(alt.message),
                      held=np.zeros(prob.n_u, dtype=bool))
    return _Stage(u=stage.u, nfev=stage.nfev + alt.nfev, success=stage.success, message=stage.message,
                  held=stage.held)


def _huber_chi2(r: np.ndarray, f_scale: float, s2: float) -> float:
    """The Huber objective of residuals r, in chi^2 units (what scipy's ``loss="huber"`` minimises, x 2)."""
    a = np.abs(r)
    return float(np.sum(np.where(a <= f_scale, a * a, f_scale * (2.0 * a - f_scale)))) / s2


def _polish(prob: Problem, jac: _Jacobian, stage: _Stage, sigma: float, chi2_tol: float, max_nfev: int,
            lo: np.ndarray, hi: np.ndarray) -> SolveOutcome:
    """The robust polish (Huber TRF) of the parameters LM moved; kept if it lowers the Huber objective
    and stays inside the bounds (it runs unbounded: a bounded TRF scales its steps differently even far
    from the bounds)."""
    s2 = sigma ** 2
    f_scale = 3.0 * sigma
    hist = [_huber_chi2(prob.residual(stage.u), f_scale, s2)]

    def callback(intermediate_result):
        hist.append(2.0 * float(intermediate_result.cost) / s2)
        if hist[-2] - hist[-1] < chi2_tol:
            raise StopIteration

    free = ~stage.held
    full = _restricted(stage.u, free)
    sol = least_squares(lambda v: prob.residual(full(v)), stage.u[free], jac=lambda v: jac(full(v))[:, free],
                        method="trf", loss="huber", f_scale=f_scale, x_scale="jac",
                        max_nfev=max(max_nfev - stage.nfev, 5), xtol=1e-12, ftol=1e-12, gtol=1e-12,
                        callback=callback)
    x = full(sol.x)
    inside = bool(np.all(x >= lo) and np.all(x <= hi))
    u = x if (2.0 * sol.cost / s2 <= hist[0] + 1e-9 and inside) else stage.u
    # A robust polish that stops on a small change cannot vouch for a main fit that ran out of
    # evaluations: LM can crawl along a curved valley (wind against the initial conditions), where one
    # step changes chi^2 little. Such a fit stays "not converged".
    if not stage.success:
        success, message = False, f"not converged: Levenberg-Marquardt reached max_nfev = {max_nfev}"
    elif sol.status == -2 or sol.status > 0:
        success, message = True, f"converged: chi^2 = SSR/sigma^2 changes by < {chi2_tol:g}"
    else:
        success, message = False, f"not converged: the robust polish stopped ({sol.message})"
    return SolveOutcome(u=u, nfev=stage.nfev + sol.nfev, njev=jac.calls, success=success, message=message)


def one_blas_thread() -> threadpool_limits:
    """A context in which BLAS and LAPACK run on one thread. The fits' decompositions are of a few
    thousand rows by tens of columns, which threads do not speed up, and on a loaded or oversubscribed
    host (pytest -n 2, two threads each) OpenBLAS's threads made them 50x slower (a 960 x 34 SVD: 50 ms
    against 1 ms); one thread also takes the BLAS thread count out of the rounding of every fit."""
    return threadpool_limits(limits=1, user_api="blas")


def solve(prob: Problem, *, sigma: float, max_nfev: int, chi2_tol: float, bar=None, robust: bool = True
          ) -> SolveOutcome:
    """Minimise the problem's residuals from u = 0 (its start), as the module docstring says.

    Args:
        prob: the problem.
        sigma: the data's per-axis noise (m): the chi^2 scale and the Huber loss's.
        max_nfev: cap on residual evaluations of each least-squares stage.
        chi2_tol: converged when chi^2 changes by less than this.
        bar: a tqdm bar to advance per Jacobian, or None.
        robust: run the Huber polish (False: the least-squares minimum alone).

    Returns:
        A :class:`SolveOutcome`.
    """
    if prob.n_u == 0:
        return SolveOutcome(u=np.zeros(0), nfev=0, njev=0, success=True, message="nothing to fit")
    with one_blas_thread():
        return _solve(prob, sigma=sigma, max_nfev=max_nfev, chi2_tol=chi2_tol, bar=bar, robust=robust)


def _solve(prob: Problem, *, sigma: float, max_nfev: int, chi2_tol: float, bar, robust: bool) -> SolveOutcome:
    jac = _Jacobian(prob, bar)
    ftol = min(max(chi2_tol / max(prob.n_res, 1), 1e-12), 1e-2)
    lo, hi = prob.u_bounds()
    stage, u_lm = _active_set(prob, jac, lo, hi, ftol, max_nfev)
    if np.any(stage.held):
        stage = _bounded_alternative(prob, jac, stage, u_lm, lo, hi, ftol, max_nfev)
    if not robust:
        return SolveOutcome(u=stage.u, nfev=stage.nfev, njev=jac.calls, success=stage.success,
                            message=stage.message)
    return _polish(prob, jac, stage, sigma, chi2_tol, max_nfev, lo, hi)
