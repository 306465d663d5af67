"""Effect selection (:func:`identify`): find what the declared model lacks, add it, refit.

Each round refits the promising candidate effects (the library's named
effects and the generic residual force, whose terms a forward selection on the linearised signatures
picks, SINDy-style) and keeps the one that lowers the extended Bayesian information criterion

    EBIC = n ln(SSR / n) + k ln n + 2 ln C,

n the number of residuals, k the number of parameters, C the number of candidate models of that size
considered (Chen & Chen 2008: guards against picking the best of many by chance; the generic residual
must beat the best named effect by :data:`GENERIC_MARGIN`, "strong" evidence), provided a refit
without it, started from the trial's solution, does not do as well (so an improvement that only came
from converging better elsewhere brings in nothing). Rounds repeat until no candidate passes; the
residual whiteness is reported before and after. Then a named effect may take the generic residual's
place (within the margin), and a backward pass drops any added effect that the later ones made
redundant (EBIC no higher without it). On data the declared model
explains to the noise, no candidate gains more than chance and nothing is added.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from frisbee_gym.physics import Air, Disc

from .data import FlightSet, flag_outliers, noise_sigma
from .diagnose import Diagnostics, diagnose, forward_select, signature_scores
from .effects import LIBRARY, Effect, residual_effect, residual_library
from .fit import FitResult, Problem, fit_flights, parse_fit
from .priors import Priors

#: EBIC units by which the generic residual must beat the best named effect to be chosen instead of it.
GENERIC_MARGIN = 6.0

#: Evaluation cap when the final model's fit is continued because it ran out of evaluations.
FINAL_MAX_NFEV = 300


@dataclass
class Trial:
    """One candidate effect in one selection round."""

    effect: str
    #: the linearised chi^2 drop (:func:`.diagnose.signature_scores`; None for the generic residual)
    score: float | None
    #: whether it was refitted (only promising candidates are)
    refit: bool = False
    res: FitResult | None = None
    ebic: float = math.inf
    #: the generic residual's extra-force columns
    cols: list[str] | None = None
    eff: Effect | None = None
    #: the number of candidate models of its size (EBIC's C)
    n_models: int = 1
    #: Wald statistic of its own parameters
    wald: float | None = None

    def record(self) -> dict:
        """What the report keeps of it: the score, and for a refit its EBIC, columns and Wald statistic."""
        if not self.refit:
            return {"score": self.score}
        return {"score": self.score, "ebic": self.ebic, "cols": self.cols, "wald": self.wald}


def ebic(ssr: float, n: int, k: int, n_models: int = 1) -> float:
    """Extended BIC of a Gaussian least-squares fit (see the module docstring)."""
    return n * math.log(max(ssr, 1e-300) / n) + k * math.log(n) + 2.0 * math.log(max(n_models, 1))


@dataclass
class Identification:
    """What :func:`identify` found."""

    before: FitResult
    after: FitResult
    effects_added: list[str]
    data: FlightSet
    sigma_m: float
    diagnostics_before: Diagnostics
    diagnostics_after: Diagnostics
    rounds: list[dict]
    model: str
    fit: tuple[str, ...]
    #: effects the swap and backward pass removed again, in order: ``{"effect", "ebic_with", "ebic_without"}``
    #: (and ``"replaced_by"`` for a swap)
    dropped: list[dict] = field(default_factory=list)


def identify(data: FlightSet, model="hummel-long", *, fit=None, effects: tuple[str, ...] | None = None,
             max_rounds: int = 4, progress: bool = False, log=None, spin_guess: float = 50.0,
             disc: Disc | None = None, air: Air | None = None, priors: Priors | None = None) -> Identification:
    """The whole loop: fit the declared model, diagnose, add effects that pay for themselves, refit.

    Args:
        data: measured flights.
        model: the declared model (preset name or AeroModel) the fit starts from.
        fit: coefficient subset (see :func:`.fit.parse_fit`).
        effects: ``None`` = automatic selection from the whole library; ``()`` = none; a tuple of names
            = add exactly these (no selection).
        max_rounds: at most this many effects are added automatically.
        log: callable taking a line of text (progress messages), or None.
        spin_guess: starting spin, rad/s (clockwise from above > 0).
        disc: the disc's mass properties and size (default the thesis's Ultrastar).
        air: density, gravity (and a known wind, held).
        priors: Gaussian priors on coefficients and releases: every fit is then a MAP estimate.
    """
    say = log or (lambda s: None)
    fit_t = parse_fit(fit)
    data = flag_outliers(data)
    n_out = sum(int(o.sum()) for o in data.outliers)
    sigma = max(noise_sigma(data, data.outliers), 1e-5)
    say(f"{data.n_flights} flights, {data.n_samples} samples, {n_out} outliers flagged, "
        f"noise {1e3 * sigma:.2f} mm per axis (from the data)")
    opts = {"disc": disc, "air": air, "priors": priors}
    base = declared_fit(data, model, fit_t, sigma, opts, spin_guess=spin_guess, progress=progress, say=say)
    current, added, rounds, dropped = base, [], [], []
    best_declared = [base]  # every fit of the declared model the loop makes; "before" is the best
    start: dict[str, dict[str, float]] = {}

    def refit(names_cols: list[tuple[str, Effect]], desc: str) -> FitResult:
        # two starts: warm (the current solution) and fresh (staged from the data, coefficients at the
        # declared values): a large effect can leave the warm start in the wrong basin
        effs = tuple(e for _, e in names_cols)
        warm = fit_flights(data, model, fit=fit_t, effects=effs, initial_thesis=current.initial_thesis,
                           effect_start=start, noise_m=sigma, progress=progress, desc=desc + " (warm)",
                           coef_start=current.coefficients, **opts)
        if warm.ssr / warm.n_residuals < 1.5 * sigma ** 2:  # at the noise already
            return warm
        fresh = fit_flights(data, model, fit=fit_t, effects=effs, effect_start=start, noise_m=sigma,
                            progress=progress, desc=desc + " (fresh)", spin_guess=spin_guess, **opts)
        return warm if warm.cost <= fresh.cost else fresh

    chosen: list[tuple[str, Effect]] = []
    if effects is not None:
        for name in effects:
            if name == "residual":
                prob, u = _problem_of(opts, sigma, current, data, model, fit_t, chosen, start)
                cols = residual_library(fit_t)
                cand = {c: residual_effect((c,)) for c in cols}
                _, by_col, r = signature_scores(prob, u, cand, sigma)
                sel = forward_select(by_col, r, cols, len(r), sigma) or list(cols[:0])
                if sel:
                    chosen.append(("residual", residual_effect(tuple(sel))))
            else:
                chosen.append((name, LIBRARY[name]))
        if chosen:
            current = refit(chosen, "with " + ",".join(n for n, _ in chosen))
            added = [n for n, _ in chosen]
    else:
        for rnd in range(max_rounds):
            left = {n: e for n, e in LIBRARY.items() if n not in [c for c, _ in chosen]
                    and not any(e.conflicts(c) for _, c in chosen)}
            gen_cols = residual_library(fit_t) if "residual" not in [c for c, _ in chosen] else ()
            cands = dict(left)
            cands.update({c: residual_effect((c,)) for c in gen_cols})
            if not cands:
                break
            prob, u = _problem_of(opts, sigma, current, data, model, fit_t, chosen, start)
            scores, by_col, r = signature_scores(prob, u, cands, sigma)
            n = len(r)
            k0 = current.n_parameters
            e0 = ebic(current.cost, n, k0)
            trials = []
            n_models = len(left) + (1 if gen_cols else 0)
            # refit only the two named candidates with the largest linearised chi^2 drop, and only if
            # that drop could pay the EBIC penalty (with a margin for the linearisation)
            ranked = sorted(left, key=lambda nm: -scores[nm]["score"])
            gen_sel = forward_select(by_col, r, gen_cols, n, sigma) if gen_cols else []
            for name in ranked:
                e = left[name]
                if scores[name]["score"] < 0.5 * (e.k * math.log(n)) or name not in ranked[:2]:
                    trials.append(Trial(effect=name, score=scores[name]["score"]))
                    continue
                res = refit([*chosen, (name, e)], f"+{name}")
                trials.append(Trial(effect=name, score=scores[name]["score"], refit=True, res=res,
                                    ebic=ebic(res.cost, n, res.n_parameters, n_models), eff=e, n_models=n_models))
            if gen_cols:
                sel = gen_sel
                A = np.stack([by_col[c] for c in sel], axis=1) if sel else None
                gen_drop = (float(r @ r) - float(np.sum((r - A @ np.linalg.lstsq(A, r, rcond=1e-10)[0]) ** 2))
                            ) / sigma ** 2 if sel else 0.0
                top_named = max([scores[nm]["score"] for nm in left] or [0.0])
                if sel and (gen_drop > top_named or not any(t.refit for t in trials)):
                    eff = residual_effect(tuple(sel))
                    res = refit([*chosen, ("residual", eff)], "+residual")
                    nm = math.comb(len(gen_cols), len(sel)) * n_models
                    trials.append(Trial(effect="residual", score=None, refit=True, res=res,
                                        ebic=ebic(res.cost, n, res.n_parameters, nm), cols=sel, eff=eff, n_models=nm))
            # A candidate can lose only because its fit stopped in a worse basin (the warm and fresh
            # starts both missed). Refit every other candidate once more from the leader's solution
            # (its initial conditions and coefficients), so the comparison is between effects, not
            # between optimiser runs; keep whichever of its fits is better.
            fitted = [t for t in trials if t.refit]
            if len(fitted) > 1:
                lead = min(fitted, key=lambda t: t.ebic)
                for t in fitted:
                    if t is lead:
                        continue
                    again = _refit_from(opts, lead.res, data, model, fit_t, sigma,
                                        (*(e for _, e in chosen), t.eff), start, progress,
                                        f"+{t.effect} (from the leader's solution)")
                    if again.cost < t.res.cost:
                        t.res = again
                        t.ebic = ebic(again.cost, n, again.n_parameters, t.n_models)
            for t in trials:  # Wald statistic of the effect's own parameters, for the report
                if t.refit:
                    v = t.res.effects.get(t.effect, {"params": {}, "std": {}})
                    t.wald = sum((v["params"][q] / max(v["std"][q], 1e-300)) ** 2 for q in v["params"])
            fitted = [t for t in trials if t.refit]
            best = min(fitted, key=lambda t: t.ebic) if fitted else None
            if best is not None and best.effect == "residual":
                # the generic residual is a catch-all of free terms: it displaces a named (physical,
                # one- to three-parameter) effect only on strong evidence, an EBIC lower by more than
                # GENERIC_MARGIN (Kass & Raftery 1995: a BIC difference of 6-10 is "strong")
                named = [t for t in fitted if t.effect != "residual"]
                rival = min(named, key=lambda t: t.ebic) if named else None
                if rival is not None and rival.ebic < best.ebic + GENERIC_MARGIN:
                    best = rival
            if best is not None and best.ebic < e0:
                # likelihood-ratio check against a refit WITHOUT the effect from the trial's solution: an
                # improvement that only came from converging better elsewhere must not bring in an effect
                null = _refit_from(opts, best.res, data, model, fit_t, sigma, (e for _, e in chosen), start,
                                   progress, "null check")
                if not chosen:
                    best_declared.append(null)
                e_null = ebic(null.cost, n, null.n_parameters)
                if e_null <= best.ebic:
                    say(f"round {rnd + 1}: {best.effect} only helped convergence (EBIC without it "
                        f"{e_null:.1f}); kept the better fit without it")
                    if null.cost < current.cost:
                        current = null
                    best = None
            rounds.append({
                "round": rnd + 1, "ebic_current": e0,
                "candidates": {t.effect: t.record() for t in trials},
                "signatures": scores,
            })
            if best is None or best.ebic >= e0:
                say(f"round {rnd + 1}: no candidate lowers EBIC; stop")
                break
            name = best.effect
            eff = best.eff if best.eff is not None else LIBRARY.get(name)
            chosen.append((name, eff))
            current = best.res
            added.append(name)
            start = {k: dict(v["params"]) for k, v in current.effects.items()}
            say(f"round {rnd + 1}: added {name} (EBIC {e0:.1f} -> {best.ebic:.1f}), "
                f"rms {1e3 * current.rms_m:.2f} mm")
        current, chosen, dropped = _backward(opts, data, model, fit_t, sigma, current, chosen, start, progress, say)
        added = [name for name, _ in chosen]
    if (added or effects is not None) and not current.success:
        # the final model's fit ran out of evaluations (LM crawling along a valley): continue it from where
        # it stopped, with a larger cap, so the reported values and their std are those of a minimum
        more = _refit_from(opts, current, data, model, fit_t, sigma, (e for _, e in chosen),
                           {k: dict(v["params"]) for k, v in current.effects.items()}, progress,
                           "final fit, continued", max_nfev=FINAL_MAX_NFEV)
        if more.cost <= current.cost:
            say(f"final fit continued: chi^2 {current.cost / sigma ** 2:.1f} -> {more.cost / sigma ** 2:.1f} "
                f"({more.message})")
            current = more
    # "before" is the best fit of the declared model the loop found (a null check can beat the first
    # one); with nothing added, that fit is also "after", so that before = after
    base = min(best_declared, key=lambda r: r.cost)
    if not chosen and base.cost < current.cost:
        current = base
    diag0 = diagnose(base, data, sigma=sigma)
    diag1 = diagnose(current, data, sigma=sigma)
    return Identification(before=base, after=current, effects_added=added, data=data, sigma_m=sigma,
                          diagnostics_before=diag0, diagnostics_after=diag1, rounds=rounds,
                          model=model if isinstance(model, str) else model.name, fit=fit_t, dropped=dropped)


def declared_fit(data: FlightSet, model, fit_t: tuple[str, ...], sigma: float, opts: dict, *,
                 spin_guess: float = 50.0, progress: bool = False, say=None) -> FitResult:
    """The declared model's first fit (:func:`.fit.fit_flights`' staged start, or its continuation over
    the time horizon for long flights)."""
    say = say or (lambda s: None)
    res = fit_flights(data, model, fit=fit_t, noise_m=sigma, progress=progress, desc="declared model",
                      spin_guess=spin_guess, **opts)
    say(f"declared model: rms {1e3 * res.rms_m:.2f} mm ({res.nfev} evaluations, {res.wall_s:.1f} s)")
    return res


def _refit_from(opts: dict, res: FitResult, data, model, fit_t, sigma, effects, effect_start, progress, desc,
                **kw) -> FitResult:
    """The fit with ``effects`` started from solution ``res`` (its initial conditions and coefficients);
    ``opts`` (disc, air, priors) and ``kw`` go to :func:`.fit.fit_flights`."""
    return fit_flights(data, model, fit=fit_t, effects=tuple(effects), initial_thesis=res.initial_thesis,
                       effect_start=effect_start, noise_m=sigma, coef_start=res.coefficients, progress=progress,
                       desc=desc, **opts, **kw)


def _backward(opts, data, model, fit_t, sigma, current, chosen, start, progress, say):
    """After the forward rounds. First a swap: if the generic residual was chosen, each unchosen named
    effect is fitted in its place, and the best one replaces it when its EBIC is within
    :data:`GENERIC_MARGIN` of the residual's (the same preference as in the rounds, for named effects
    whose linearised score had ranked them out of a refit). Then backward elimination: an effect added
    early can be made redundant by later ones (a generic side force, then the named magnus force that
    explains it). Refit without each added effect in turn, from the current solution; drop the one whose
    removal gives the lowest EBIC if that is no higher than with it; repeat while two or more remain."""
    dropped = []
    names = [c for c, _ in chosen]
    if "residual" in names:
        # the generic residual was chosen while some named effect was never refitted (its linearised score
        # ranked it out) or lost by less than the margin: try each unchosen named effect in its place
        i = names.index("residual")
        n = current.n_residuals
        e_cur = ebic(current.cost, n, current.n_parameters)
        swap = None
        for name, eff in LIBRARY.items():
            trial = chosen[:i] + [(name, eff)] + chosen[i + 1:]
            if name in names or any(eff.conflicts(c) for _, c in trial if c is not eff):
                continue
            res = _refit_from(opts, current, data, model, fit_t, sigma, (e for _, e in trial), start, progress,
                              f"residual -> {name}")
            e_s = ebic(res.cost, n, res.n_parameters)
            if e_s < e_cur + GENERIC_MARGIN and (swap is None or e_s < swap[0]):
                swap = (e_s, name, trial, res)
        if swap is not None:
            e_s, name, trial, res = swap
            say(f"swap: {name} in place of the generic residual (EBIC {e_cur:.1f} -> {e_s:.1f}), "
                f"rms {1e3 * res.rms_m:.2f} mm")
            dropped.append({"effect": "residual", "ebic_with": e_cur, "ebic_without": e_s, "replaced_by": name})
            chosen = trial
            current = res
    while len(chosen) >= 2:
        n = current.n_residuals
        e_full = ebic(current.cost, n, current.n_parameters)
        best = None
        for i, (name, _) in enumerate(chosen):
            rest = chosen[:i] + chosen[i + 1:]
            res = _refit_from(opts, current, data, model, fit_t, sigma, (e for _, e in rest), start, progress,
                              f"-{name}")
            e_r = ebic(res.cost, n, res.n_parameters)
            if e_r <= e_full and (best is None or e_r < best[0]):
                best = (e_r, i, res)
        if best is None:
            break
        e_r, i, res = best
        name = chosen[i][0]
        say(f"backward: dropped {name} (EBIC {e_full:.1f} -> {e_r:.1f} without it), rms {1e3 * res.rms_m:.2f} mm")
        dropped.append({"effect": name, "ebic_with": e_full, "ebic_without": e_r})
        chosen = chosen[:i] + chosen[i + 1:]
        current = res
    return current, chosen, dropped


def _problem_of(opts: dict, sigma: float, res: FitResult, data: FlightSet, model, fit_t, chosen, start
                ) -> tuple[Problem, np.ndarray]:
    """A Problem positioned at the solution ``res`` (u = 0 there)."""
    prob = Problem(data, model, fit=fit_t, effects=tuple(e for _, e in chosen), initial_thesis=res.initial_thesis,
                   effect_start=start, coef_start=res.coefficients, disc=opts.get("disc"), air=opts.get("air"),
                   priors=opts.get("priors"), sigma=sigma)
    return prob, np.zeros(prob.n_u)
