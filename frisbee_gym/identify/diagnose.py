"""Residual diagnostics: what the declared model leaves in the data.

Per flight and per axis of the aerodynamic frame along the fitted trajectory (e_D = -v_rel/|v_rel|, e_L
the lift direction, e_S = e_L x v_rel/|v_rel|, as the flight core defines them):

* rms and mean of the projected residual;
* whiteness: the Ljung-Box portmanteau statistic ``Q = n (n + 2) sum_k rho_k^2 / (n - k)`` over
  ``h = min(20, n/5)`` lags of the residual sequence (observed samples in time order), chi^2_h under
  white noise. The residual counts as white when every flight-axis p-value exceeds 0.01 / (number of
  tests) (Bonferroni);
* correlation with the signatures of candidate effects: the residual's projection onto the
  sensitivity of the positions to each effect's parameters, after removing what the already-fitted
  parameters can absorb. ``score = r' P r / sigma^2`` is the Lagrange-multiplier (score) statistic,
  the chi^2 drop a linearised refit with the effect would give; ``correlation = sqrt(r' P r / r' r)``.

The selection of effects built on these is :mod:`.select`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from frisbee_gym.physics import PARAM_INDEX, normal_up

from .data import FlightSet
from .effects import Effect
from .problem import Problem
from .result import FitResult

AXES = ("drag", "lift", "side")


def aero_axes(states: np.ndarray, params: np.ndarray) -> np.ndarray:
    """Unit vectors (n, 3, 3) [e_D, e_L, e_S] along public states (n, 13) with parameter row(s) params."""
    p = np.atleast_2d(params)
    wind = p[:, [PARAM_INDEX["wind_x"], PARAM_INDEX["wind_y"], PARAM_INDEX["wind_z"]]] * np.ones((len(states), 1))
    z0, zref = p[:, PARAM_INDEX["wind_z0"]], p[:, PARAM_INDEX["wind_zref"]]
    if np.any(z0 > 0):  # the log-law profile (frisbee_gym.physics.kernels.wind_scale) on the horizontal part
        h = np.maximum(states[:, 2], 0.0)
        scale = np.log1p(h / np.where(z0 > 0, z0, 1.0)) / np.log1p(zref / np.where(z0 > 0, z0, 1.0))
        wind[:, :2] *= np.where(z0 > 0, scale, 1.0)[:, None]
    v = states[:, 3:6] - wind
    ev = v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-12)
    n = normal_up(states)
    el = n - np.sum(n * ev, axis=1, keepdims=True) * ev
    el /= np.maximum(np.linalg.norm(el, axis=1, keepdims=True), 1e-12)
    es = np.cross(el, ev)
    return np.stack([-ev, el, es], axis=1)


def ljung_box(x: np.ndarray, lags: int | None = None) -> tuple[float, float, int]:
    """Ljung-Box Q, its chi^2 p-value and the number of lags, for the sequence x."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    n = len(x)
    h = lags if lags is not None else max(1, min(20, n // 5))
    if n < 10:
        return 0.0, 1.0, h
    x = x - x.mean()
    d = float(x @ x)
    if d <= 0:
        return 0.0, 1.0, h
    rho = np.array([float(x[k:] @ x[:-k]) / d for k in range(1, h + 1)])
    q = n * (n + 2) * float(np.sum(rho ** 2 / (n - np.arange(1, h + 1))))
    return q, float(stats.chi2.sf(q, h)), h


def residual_axes(res: FitResult, i: int, min_samples: int = 10) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Flight i's residual on the axes the diagnostics use: ``(names, projected (n, k), residual (n, 3))``.

    Where all three coordinates are observed at every used sample: the aerodynamic axes
    (drag, lift, side) along the fitted trajectory. Otherwise (a top or side view) the projection of
    an incomplete vector is undefined, so the public axes that are observed at ``min_samples`` or more
    samples (x, y for a top view; a lone landing z is left out), NaN where not observed."""
    rr = res.residuals[i]
    ok = np.any(np.isfinite(rr), axis=1)
    r = rr[ok]
    if np.all(np.isfinite(r)):
        axes = aero_axes(res.states[i][ok], res.params[i])
        return AXES, np.einsum("nij,nj->ni", axes, r), r
    keep = [a for a in range(3) if np.isfinite(r[:, a]).sum() >= min_samples]
    return tuple("xyz"[a] for a in keep), r[:, keep], r


@dataclass
class Diagnostics:
    per_flight: list[dict]  # one dict per flight: rms/mean/ljung-box p per axis
    white: bool
    min_p: float
    p_threshold: float


def diagnose(res: FitResult, data: FlightSet, *, sigma: float, alpha: float = 0.01) -> Diagnostics:
    """Residual diagnostics of a fit (see the module docstring)."""
    per, pvals = [], []
    for i, f in enumerate(data.flights):
        names, proj, r = residual_axes(res, i)
        d = {"flight": f.name, "n": int(len(r)), "axes": list(names),
             "rms_m": float(np.sqrt(np.mean(np.nansum(r ** 2, axis=1))))}
        for k, ax in enumerate(names):
            x = proj[:, k][np.isfinite(proj[:, k])]
            # winsorise at 4 sigma so that a stray outlier does not decide the whiteness test
            q, p, h = ljung_box(np.clip(x, -4 * sigma, 4 * sigma))
            d[ax] = {"rms_m": float(np.sqrt(np.mean(x ** 2))), "mean_m": float(np.mean(x)),
                     "ljung_box_q": q, "p_white": p, "lags": h}
            pvals.append(p)
        per.append(d)
    thr = alpha / max(len(pvals), 1)
    min_p = float(min(pvals)) if pvals else 1.0
    return Diagnostics(per_flight=per, white=min_p > thr, min_p=min_p, p_threshold=thr)


def signature_scores(prob: Problem, u: np.ndarray, candidates: dict[str, Effect], sigma: float
                     ) -> tuple[dict[str, dict[str, float]], dict[str, np.ndarray], np.ndarray]:
    """Score statistic and correlation of the residual with each candidate's signature.

    Returns (scores, orthogonalised signature columns per column name, residual)."""
    cols, typ, fixed, owner = [], [], [], []
    for name, e in candidates.items():
        for c, t in zip(e.columns, e.typical, strict=True):
            cols.append(PARAM_INDEX[c])
            typ.append(t)
            fixed.append(tuple((PARAM_INDEX[fc], v) for fc, v in e.fixed))
            owner.append((name, _sig_key(name, c)))
    r = prob.residual(u)
    J = prob.jacobian(u, extra_cols=tuple(cols), extra_typ=tuple(typ), extra_fixed=tuple(fixed))
    Jf, Jc = J[:, : prob.n_u], J[:, prob.n_u:]
    # remove what the fitted parameters can absorb
    if Jf.shape[1]:
        Qf, _ = np.linalg.qr(Jf / np.maximum(np.linalg.norm(Jf, axis=0), 1e-300))
        Jc = Jc - Qf @ (Qf.T @ Jc)
    by_col = {c: Jc[:, k] for k, (_, c) in enumerate(owner)}
    rr = float(r @ r)
    scores = {}
    for name, e in candidates.items():
        A = np.stack([by_col[_sig_key(name, c)] for c in e.columns], axis=1)
        coef, *_ = np.linalg.lstsq(A, r, rcond=1e-10)
        expl = float(np.sum((A @ coef) ** 2))
        scores[name] = {"score": expl / sigma ** 2, "correlation": math.sqrt(max(expl, 0.0) / max(rr, 1e-300))}
    return scores, by_col, r


def _sig_key(name: str, column: str) -> str:
    """Key of a candidate's signature column: the column itself for the generic residual's one-term
    candidates (named by their column), ``effect:column`` for named effects (wind and shear share a
    column but not its signature)."""
    return column if name == column else f"{name}:{column}"


def forward_select(by_col: dict[str, np.ndarray], r: np.ndarray, columns: tuple[str, ...], n: int,
                    sigma: float, max_terms: int = 4) -> list[str]:
    """SINDy-like sparse selection: add the term with the largest chi^2 drop while the drop beats
    the EBIC penalty ln n + 2 ln(number of remaining terms)."""
    chosen: list[str] = []
    remaining = list(columns)
    resid = r.copy()
    while remaining and len(chosen) < max_terms:
        best, best_drop = None, 0.0
        for c in remaining:
            A = np.stack([by_col[x] for x in (*chosen, c)], axis=1)
            coef, *_ = np.linalg.lstsq(A, r, rcond=1e-10)
            drop = (float(r @ r) - float(np.sum((r - A @ coef) ** 2))) / sigma ** 2
            prev = (float(r @ r) - float(resid @ resid)) / sigma ** 2
            if drop - prev > best_drop:
                best, best_drop = c, drop - prev
        if best is None or best_drop < math.log(n) + 2 * math.log(len(remaining)):
            break
        chosen.append(best)
        remaining.remove(best)
        A = np.stack([by_col[x] for x in chosen], axis=1)
        coef, *_ = np.linalg.lstsq(A, r, rcond=1e-10)
        resid = r - A @ coef
    return chosen
