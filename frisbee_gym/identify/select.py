"""Effect selection (:func:`identify`): find what the declared model lacks, add it, refit.

Each round refits the promising candidate effects (the library's named effects and the generic
residual force, whose terms a forward selection on the linearised signatures picks, SINDy-style) and
scores each fit with the extended Bayesian information criterion

    EBIC = n ln(SSR / n) + k ln n + 2 ln C,

n the number of residuals, k the number of parameters, C the number of candidate models of that size
considered (Chen & Chen 2008: guards against picking the best of many by chance).

Every decision has a stated margin, so that round-off cannot flip it (an identification whose outcome
hangs on the last bits of a sum is not a result):

* an effect is added only if it lowers EBIC by more than :data:`ADD_MARGIN` (Kass & Raftery 1995: a BIC
  difference of 2-6 is "positive" evidence), and only if a refit *without* it, started from its
  solution, does not come within that margin (an improvement that only came from converging better
  elsewhere brings in nothing);
* candidates whose EBIC lies within :data:`TIE_MARGIN` of the lowest are a tie, and a tie goes to the
  simplest: a named effect before the generic residual (a catch-all of free terms), fewer parameters,
  then library order. So a more complex candidate must beat a simpler one by "strong" evidence (a BIC
  difference of 6-10) to be chosen; the tied rivals are reported, since the data do not tell them apart
  (a 2-s top view: a uniform wind from the surface layer's log profile, 2.3 EBIC apart);
* a candidate is refitted when its linearised chi^2 drop could pay its EBIC penalty and is at least
  :data:`REFIT_FRACTION` of the best candidate's, not by rank, so that two near-equal scores do not
  decide which one is tried;
* sums over residuals are exactly rounded (:func:`math.fsum`), so the order of the flights does not
  change a decision.

Rounds repeat until no candidate passes. Then a named effect may take the generic residual's place
(within the margin), and a backward pass drops any added effect that the later ones made redundant
(EBIC no more than :data:`ADD_MARGIN` higher without it). On data the declared model explains to the
noise, no candidate gains more than chance and nothing is added. Each round's record keeps the margin
its decision was made by.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from frisbee_gym.physics import Air, Disc

from .data import FlightSet, flag_outliers, in_name_order, noise_sigma
from .diagnose import Diagnostics, diagnose, forward_select, signature_scores
from .effects import LIBRARY, Effect, residual_effect, residual_library
from .fit import fit_flights
from .initial import VZ_STARTS, with_vertical_speed
from .params import parse_fit
from .priors import Priors
from .problem import Problem
from .result import FitResult

#: EBIC units by which an added effect must lower the criterion (and beat the refit without it).
ADD_MARGIN = 2.0
#: Candidates within this many EBIC units of the lowest are tied and the simplest of them is chosen: a more
#: complex one (the generic residual against any named effect) needs "strong" evidence to win.
TIE_MARGIN = 6.0
#: A named candidate is refitted when its linearised chi^2 drop is at least this fraction of the best one's.
REFIT_FRACTION = 0.25
#: A warm refit that reaches this fraction of the chi^2 drop its linearised score promised is taken to be in
#: its basin: no fresh start, no start from the leader's solution.
PROMISE_KEPT = 0.5
#: Candidates within this many EBIC units of the round's leader are refitted from its solution as well.
CROSS_MARGIN = 2 * TIE_MARGIN
#: Evaluation cap when the final model's fit is continued because it ran out of evaluations.
FINAL_MAX_NFEV = 300
#: A fit is restarted from its own solution (Levenberg-Marquardt's damping and scaling reset) until a
#: restart lowers chi^2 by less than this, at most :data:`SETTLE_RESTARTS` times: a fit stopped in a
#: narrow valley by its evaluation cap or by a crawl (chi^2 falling by < chi2_tol an iteration) is not yet
#: a minimum, and where it stops would otherwise depend on round-off.
SETTLE_CHI2 = 1.0
SETTLE_RESTARTS = 3
#: the declared fit's priors' scale is iterated to its fit's own residual scale until it changes by less
#: than this fraction, at most :data:`SCALE_ROUNDS` times (:func:`_settled_self_consistent`)
SCALE_RTOL = 0.01
SCALE_ROUNDS = 4

_ORDER = {name: k for k, name in enumerate(LIBRARY)}


def _silent(_: str) -> None:
    return None


def ebic(ssr: float, n: int, k: int, n_models: int = 1) -> float:
    """Extended BIC of a Gaussian least-squares fit (see the module docstring)."""
    return n * math.log(max(ssr, 1e-300) / n) + k * math.log(n) + 2.0 * math.log(max(n_models, 1))


@dataclass(frozen=True)
class SelectionContext:
    """What every fit of one identification shares: the data, the declared model and the user's knowledge.

    Attributes:
        data: the flights, outliers flagged.
        model: the declared model (preset name or AeroModel).
        fit: the coefficients fitted.
        sigma: the data's per-axis noise (m).
        disc: the disc (None: the thesis's Ultrastar).
        air: the air (None: standard, still).
        priors: Gaussian priors (None: none).
        spin_guess: starting spin of a fresh start, rad/s.
        progress: show progress bars.
        say: callable taking a line of text.
        prior_sigma: the residual scale (m) the priors' rows are weighted with in every fit (None: each
            fit's own, :func:`.fit.fit_flights`); :func:`identify` holds the declared fit's, so that the
            selection's costs are of one objective.
    """

    data: FlightSet
    model: object
    fit: tuple[str, ...]
    sigma: float
    disc: Disc | None = None
    air: Air | None = None
    priors: Priors | None = None
    spin_guess: float = 50.0
    progress: bool = False
    say: Callable[[str], None] = _silent
    prior_sigma: float | None = None

    def fit_from(self, res: FitResult, effects, effect_start: dict, desc: str, **kw) -> FitResult:
        """The fit with ``effects`` started from solution ``res`` (its initial conditions and coefficients)."""
        return fit_flights(self.data, self.model, fit=self.fit, effects=tuple(effects),
                           initial_thesis=res.initial_thesis, effect_start=effect_start, noise_m=self.sigma,
                           coef_start=res.coefficients, progress=self.progress, desc=desc, disc=self.disc,
                           air=self.air, priors=self.priors, **{"prior_sigma": self.prior_sigma, **kw})

    def fit_fresh(self, effects, effect_start: dict, desc: str, **kw) -> FitResult:
        """The fit with ``effects`` staged from the data, coefficients at the declared values."""
        return fit_flights(self.data, self.model, fit=self.fit, effects=tuple(effects), effect_start=effect_start,
                           noise_m=self.sigma, progress=self.progress, desc=desc, spin_guess=self.spin_guess,
                           disc=self.disc, air=self.air, priors=self.priors,
                           **{"prior_sigma": self.prior_sigma, **kw})

    def problem_at(self, res: FitResult, effects, effect_start: dict) -> Problem:
        """A Problem positioned at the solution ``res`` (u = 0 there)."""
        return Problem(self.data, self.model, fit=self.fit, effects=tuple(effects),
                       initial_thesis=res.initial_thesis, effect_start=effect_start, coef_start=res.coefficients,
                       disc=self.disc, air=self.air, priors=self.priors,
                       sigma=self.sigma if self.prior_sigma is None else self.prior_sigma)

    def ebic_of(self, res: FitResult, n_models: int = 1) -> float:
        """EBIC of a fit (its MAP cost: with priors, their rows count)."""
        return ebic(res.cost, res.n_residuals, res.n_parameters, n_models)


@dataclass
class Trial:
    """One candidate effect in one selection round.

    Attributes:
        effect: its name (``residual`` for the generic residual).
        score: the linearised chi^2 drop (:func:`.diagnose.signature_scores`; None for the generic residual).
        refit: whether it was refitted (only promising candidates are).
        res: the refit.
        ebic: its EBIC (inf when not refitted).
        cols: the generic residual's extra-force columns.
        eff: the effect.
        n_models: the number of candidate models of its size (EBIC's C).
        wald: Wald statistic of its own parameters.
    """

    effect: str
    score: float | None
    refit: bool = False
    res: FitResult | None = None
    ebic: float = math.inf
    cols: list[str] | None = None
    eff: Effect | None = None
    n_models: int = 1
    wald: float | None = None

    def record(self) -> dict:
        """What the report keeps of it: the score, and for a refit its EBIC, columns and Wald statistic."""
        if not self.refit:
            return {"score": self.score}
        return {"score": self.score, "ebic": self.ebic, "cols": self.cols, "wald": self.wald}

    def simplicity(self) -> tuple[int, int, int]:
        """The tie-break key: named before generic, fewer parameters, library order."""
        k = self.eff.k if self.eff is not None else 0
        return (self.effect == "residual", k, _ORDER.get(self.effect, len(_ORDER)))


@dataclass(frozen=True)
class SelectionRound:
    """One round of the forward selection.

    Attributes:
        round: its number, from 1.
        ebic_current: EBIC of the model it started from.
        trials: the candidates, refitted or not.
        signatures: the linearised scores of every candidate (:func:`.diagnose.signature_scores`).
        chosen: the effect added, or None.
        rivals: the candidates tied with the best one (within :data:`TIE_MARGIN`): the data do not tell
            them apart.
        margin: EBIC units by which the decision was made: for an addition, how far the chosen effect's
            EBIC lay below ``ebic_current - ADD_MARGIN`` (and below the null refit's); for a stop, how
            far the best candidate lay above it (inf when nothing was refitted).
        note: why it stopped or what it added, in words.
    """

    round: int
    ebic_current: float
    trials: tuple[Trial, ...]
    signatures: dict
    chosen: str | None
    margin: float
    note: str
    rivals: tuple[str, ...] = ()

    def record(self) -> dict:
        """The report's form (docs/identify.md, "Report")."""
        return {"round": self.round, "ebic_current": self.ebic_current,
                "candidates": {t.effect: t.record() for t in self.trials}, "signatures": self.signatures,
                "chosen": self.chosen, "rivals": list(self.rivals), "decision_margin": self.margin,
                "note": self.note}


@dataclass
class Identification:
    """What :func:`identify` found.

    Attributes:
        before: the best fit of the declared model the loop found.
        after: the final model's fit (= before when nothing was added).
        effects_added: the effects of the final model, in the order they were added.
        data: the flights, outliers flagged.
        sigma_m: the data's per-axis noise (m).
        diagnostics_before: residual diagnostics of ``before``.
        diagnostics_after: residual diagnostics of ``after``.
        rounds: the forward selection's rounds.
        model: the declared model's name.
        fit: the coefficients fitted.
        dropped: effects the swap and backward pass removed again, in order: ``{"effect", "ebic_with",
            "ebic_without"}`` (and ``"replaced_by"`` for a swap).
    """

    before: FitResult
    after: FitResult
    effects_added: list[str]
    data: FlightSet
    sigma_m: float
    diagnostics_before: Diagnostics
    diagnostics_after: Diagnostics
    rounds: list[SelectionRound]
    model: str
    fit: tuple[str, ...]
    dropped: list[dict] = field(default_factory=list)


@dataclass
class _State:
    """The loop's current model: its fit, its effects, and their parameters as the next start."""

    current: FitResult
    chosen: list[tuple[str, Effect]] = field(default_factory=list)
    declared: list[FitResult] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [n for n, _ in self.chosen]

    @property
    def effects(self) -> tuple[Effect, ...]:
        return tuple(e for _, e in self.chosen)

    @property
    def start(self) -> dict[str, dict[str, float]]:
        return self.current.effect_start()


def identify(data: FlightSet, model="hummel-long", *, fit=None, effects: tuple[str, ...] | None = None,
             max_rounds: int = 4, progress: bool = False, log=None, spin_guess: float = 50.0,
             disc: Disc | None = None, air: Air | None = None, priors: Priors | None = None) -> Identification:
    """The whole loop: fit the declared model, diagnose, add effects that pay for themselves, refit.

    Args:
        data: measured flights. They are taken in the order of their names (:func:`.data.in_name_order`):
            the outcome does not depend on the file's order, and the result's ``data`` is in that order.
        model: the declared model (preset name or AeroModel) the fit starts from.
        fit: coefficient subset (see :func:`.params.parse_fit`).
        effects: ``None`` = automatic selection from the whole library; ``()`` = none; a tuple of names
            = add exactly these (no selection).
        max_rounds: at most this many effects are added automatically.
        progress: show progress bars.
        log: callable taking a line of text (progress messages), or None.
        spin_guess: starting spin, rad/s (clockwise from above > 0).
        disc: the disc's mass properties and size (default the thesis's Ultrastar).
        air: density, gravity (and a known wind, held).
        priors: Gaussian priors on coefficients and releases: every fit is then a MAP estimate.

    Returns:
        An :class:`Identification`.
    """
    say = log or _silent
    data = flag_outliers(in_name_order(data))  # the file's order of flights is no information
    n_out = sum(int(o.sum()) for o in data.outliers)
    sigma = max(noise_sigma(data, data.outliers), 1e-5)
    say(f"{data.n_flights} flights, {data.n_samples} samples, {n_out} outliers flagged, "
        f"noise {1e3 * sigma:.2f} mm per axis (from the data)")
    ctx = SelectionContext(data=data, model=model, fit=parse_fit(fit), sigma=sigma, disc=disc, air=air,
                           priors=priors, spin_guess=spin_guess, progress=progress, say=say)
    base = declared_fit(ctx)
    ctx = replace(ctx, prior_sigma=base.prior_sigma_m)  # one objective for every later fit: costs compare
    state = _State(current=base, declared=[base])
    rounds: list[SelectionRound] = []
    dropped: list[dict] = []
    if effects is not None:
        _declared_effects(ctx, state, effects)
    else:
        for rnd in range(max_rounds):
            r = selection_round(ctx, state, rnd + 1)
            if r is None:
                break
            rounds.append(r)
            say(r.note)
            if r.chosen is None:
                break
        dropped = _backward(ctx, state)
    if (state.chosen or effects is not None) and not state.current.success:
        _continue_final(ctx, state)
    # "before" is the best fit of the declared model the loop found (a null check can beat the first
    # one); with nothing added, that fit is also "after", so that before = after
    before = min(state.declared, key=lambda r: r.cost)
    if not state.chosen and before.cost < state.current.cost:
        state.current = before
    return Identification(before=before, after=state.current, effects_added=state.names, data=data, sigma_m=sigma,
                          diagnostics_before=diagnose(before, data, sigma=sigma),
                          diagnostics_after=diagnose(state.current, data, sigma=sigma), rounds=rounds,
                          model=model if isinstance(model, str) else model.name, fit=ctx.fit, dropped=dropped)


def declared_fit(ctx: SelectionContext) -> FitResult:
    """The declared model's first fit: :func:`.fit.fit_flights`' staged start (or its continuation over
    the time horizon for long flights, every horizon's path), then the same fit from that solution with
    every flight's vertical speed changed by each of :data:`.initial.VZ_STARTS`. Each start's fit weights
    its priors as :func:`.fit.fit_flights` does (by the noise, then by its own residual scale: a
    continuation in the priors' weight); the starts are compared on one objective, the staged fit's
    (:meth:`.result.FitResult.cost_at`), the lowest kept (a tie within 1e-9 going to the earlier start) and
    settled on that objective (:func:`settle`). Where the data see the vertical motion the starts meet
    again; where they do not (a top view), one start alone would pick the basin by round-off, and a
    start stopped by its evaluation cap would leave the rms where the optimiser happened to stop."""
    first = _logged_start(ctx, ctx.fit_fresh((), {}, "declared model", all_paths=True), "declared model")
    fits = [first]
    for dvz in VZ_STARTS[1:]:
        again = replace(first, initial_thesis=with_vertical_speed(first.initial_thesis, dvz))
        desc = f"declared model, vz {dvz:+g} m/s"
        fits.append(_logged_start(ctx, ctx.fit_from(again, (), {}, desc), desc))
    ref = first.prior_sigma_m
    low = min(r.cost_at(ref) for r in fits)
    res = next(r for r in fits if r.cost_at(ref) <= low * (1 + 1e-9))
    kept = _settled_self_consistent(ctx, res, ref)
    ctx.say(f"declared model: rms {1e3 * kept.rms_m:.2f} mm from {len(fits)} starts, settled (the staged one: "
            f"{1e3 * first.rms_m:.2f} mm; the best start: {1e3 * res.rms_m:.2f} mm)")
    return kept


def _prior_scale(ctx: SelectionContext, res: FitResult) -> float:
    """The residual scale a fit's priors are weighted with (:func:`.fit.fit_flights`): its own residual
    scale where that is above 1.5 x the noise (model error), else the noise."""
    return res.sigma_m if res.sigma_m > 1.5 * ctx.sigma else ctx.sigma


def _settled_self_consistent(ctx: SelectionContext, res: FitResult, scale: float | None) -> FitResult:
    """``res`` settled (:func:`settle`) on the objective with the priors weighted by ``scale``, then again by
    the settled fit's own residual scale (:func:`_prior_scale`), until that scale changes by less than
    :data:`SCALE_RTOL` (at most :data:`SCALE_ROUNDS` rounds). So the objective is the one whose minimum
    has the residual scale it weights the priors with, not the one a start's basin happened to give: the
    drives' staged starts ended at 60.7, 67.9 or 78.7 mm as round-off decided, weighting the priors by
    44, 74 or 71 mm."""
    if scale is None:  # no priors: one objective already
        return settle(ctx, res, (), {}, "declared model")
    for _ in range(SCALE_ROUNDS):
        res = settle(ctx, res, (), {}, "declared model", prior_sigma=scale)
        new = _prior_scale(ctx, res)
        if abs(new - scale) <= SCALE_RTOL * scale:
            break
        scale = new
    # where no restart on the last objective beat the fit of an earlier one, the fit is kept but stated
    # on the last objective: its scale is the one every later fit holds (identify), so the selection's
    # objective is the self-consistent one (the perturbed drives kept 70.7 mm, as read 43.9 mm, their
    # fits' own scales 44.3 and 43.8 mm)
    if res.prior_sigma_m != scale:
        res = replace(res, cost=res.cost_at(scale), prior_sigma_m=scale)
    return res


def _logged_start(ctx: SelectionContext, res: FitResult, desc: str) -> FitResult:
    """One start of the declared fit, said (its rms and how it ended). The starts are not settled
    (:func:`settle`): on long flights that costs several times the declared fit (docs/identify.md)."""
    ctx.say(f"  {desc}: rms {1e3 * res.rms_m:.2f} mm, {res.message}")
    return res


def settle(ctx: SelectionContext, res: FitResult, effects: tuple[Effect, ...], effect_start: dict,
           desc: str, *, prior_sigma: float | None = None) -> FitResult:
    """``res`` restarted from its own solution until a restart gains less than :data:`SETTLE_CHI2` in
    chi^2 (at most :data:`SETTLE_RESTARTS` restarts); the lowest cost is kept. Each restart minimises one
    objective, the priors weighted by ``prior_sigma`` (default ``res``'s own), and the costs are compared
    on it (:meth:`.result.FitResult.cost_at`), so the restarts descend. Decisions compare minima, not the
    places where two optimiser runs happened to stop."""
    scale = res.prior_sigma_m if prior_sigma is None else prior_sigma
    for k in range(SETTLE_RESTARTS):
        again = ctx.fit_from(res, effects, effect_start, f"{desc}, restart {k + 1}", max_nfev=FINAL_MAX_NFEV,
                             prior_sigma=scale)
        gain = (res.cost_at(scale) - again.cost_at(scale)) / ctx.sigma ** 2
        if gain > 0:
            res = again
        if gain < SETTLE_CHI2:
            break
    return res


def _kept_promise(ctx: SelectionContext, state: _State, res: FitResult, promised: float | None) -> bool:
    """Whether a refit is at the noise or reached :data:`PROMISE_KEPT` of its linearised chi^2 drop."""
    if res.ssr / res.n_residuals < 1.5 * ctx.sigma ** 2:
        return True
    return promised is not None and (state.current.cost - res.cost) / ctx.sigma ** 2 >= PROMISE_KEPT * promised


def _refit(ctx: SelectionContext, state: _State, chosen: list[tuple[str, Effect]], desc: str,
           promised: float | None = None) -> FitResult:
    """The model ``chosen`` from the current solution (warm) and, unless that fit kept its promise
    (:func:`_kept_promise`), also staged from the data with the coefficients at the declared values
    (fresh), since a large effect can leave the warm start in the wrong basin; the lower cost is kept and
    settled (:func:`settle`)."""
    effs = tuple(e for _, e in chosen)
    warm = ctx.fit_from(state.current, effs, state.start, desc + " (warm)")
    ctx.say(f"  {desc} (warm): rms {1e3 * warm.rms_m:.2f} mm")
    if not _kept_promise(ctx, state, warm, promised):
        fresh = ctx.fit_fresh(effs, state.start, desc + " (fresh)")
        ctx.say(f"  {desc} (fresh): rms {1e3 * fresh.rms_m:.2f} mm")
        warm = warm if warm.cost <= fresh.cost else fresh
    res = settle(ctx, warm, effs, state.start, desc)
    if res is not warm:
        ctx.say(f"  {desc} (settled): rms {1e3 * res.rms_m:.2f} mm")
    return res


def _declared_effects(ctx: SelectionContext, state: _State, names: tuple[str, ...]) -> None:
    """``effects=`` given: add exactly these (the generic residual's terms by forward selection)."""
    chosen: list[tuple[str, Effect]] = []
    for name in names:
        if name != "residual":
            chosen.append((name, LIBRARY[name]))
            continue
        prob = ctx.problem_at(state.current, tuple(e for _, e in chosen), state.start)
        cols = residual_library(ctx.fit)
        _, by_col, r = signature_scores(prob, np.zeros(prob.n_u), {c: residual_effect((c,)) for c in cols}, ctx.sigma)
        sel = forward_select(by_col, r, cols, len(r), ctx.sigma)
        if sel:
            chosen.append(("residual", residual_effect(tuple(sel))))
    if chosen:
        state.current = _refit(ctx, state, chosen, "with " + ",".join(n for n, _ in chosen))
        state.chosen = chosen


def _candidates(ctx: SelectionContext, state: _State) -> tuple[dict[str, Effect], tuple[str, ...]]:
    """The named effects not yet in the model nor in conflict with it, and the generic residual's terms."""
    left = {n: e for n, e in LIBRARY.items() if n not in state.names
            and not any(e.conflicts(c) for c in state.effects)}
    gen_cols = residual_library(ctx.fit) if "residual" not in state.names else ()
    return left, gen_cols


def _named_trials(ctx: SelectionContext, state: _State, left: dict[str, Effect], scores: dict, n: int,
                  n_models: int) -> list[Trial]:
    """Refit each named candidate whose linearised drop could pay half its EBIC penalty and is at least
    :data:`REFIT_FRACTION` of the best named candidate's."""
    top = max([scores[nm]["score"] for nm in left] or [0.0])
    trials = []
    for name, e in left.items():
        s = scores[name]["score"]
        if s < 0.5 * e.k * math.log(n) or s < REFIT_FRACTION * top:
            trials.append(Trial(effect=name, score=s))
            continue
        res = _refit(ctx, state, [*state.chosen, (name, e)], f"+{name}", promised=s)
        trials.append(Trial(effect=name, score=s, refit=True, res=res, ebic=ctx.ebic_of(res, n_models), eff=e,
                            n_models=n_models))
    return trials


def _generic_trial(ctx: SelectionContext, state: _State, by_col: dict, r: np.ndarray, gen_cols, top_named: float,
                   any_refit: bool, n_models: int) -> Trial | None:
    """The generic residual, if its forward-selected terms explain more than the best named effect (or
    no named effect was refitted)."""
    sel = forward_select(by_col, r, gen_cols, len(r), ctx.sigma)
    if not sel:
        return None
    A = np.stack([by_col[c] for c in sel], axis=1)
    fitted = A @ np.linalg.lstsq(A, r, rcond=1e-10)[0]
    drop = (math.fsum(r * r) - math.fsum((r - fitted) ** 2)) / ctx.sigma ** 2
    if not (drop > top_named or not any_refit):
        return None
    eff = residual_effect(tuple(sel))
    res = _refit(ctx, state, [*state.chosen, ("residual", eff)], "+residual")
    nm = math.comb(len(gen_cols), len(sel)) * n_models
    return Trial(effect="residual", score=None, refit=True, res=res, ebic=ctx.ebic_of(res, nm), cols=sel, eff=eff,
                 n_models=nm)


def _cross_start(ctx: SelectionContext, state: _State, fitted: list[Trial]) -> None:
    """A candidate can lose only because its fit stopped in a worse basin (the warm and fresh starts both
    missed). Refit the other candidates once more from the leader's solution, so the comparison is between
    effects, not between optimiser runs, and keep whichever of its fits is better: those within
    :data:`CROSS_MARGIN` of the leader, and those whose refit fell short of its promise."""
    if len(fitted) < 2:
        return
    lead = min(fitted, key=lambda t: (t.ebic, t.simplicity()))
    for t in fitted:
        if t is lead or (t.ebic > lead.ebic + CROSS_MARGIN and _kept_promise(ctx, state, t.res, t.score)):
            continue
        again = ctx.fit_from(lead.res, (*state.effects, t.eff), state.start,
                             f"+{t.effect} (from the leader's solution)")
        if again.cost < t.res.cost:
            t.res = again
            t.ebic = ctx.ebic_of(again, t.n_models)


def _pick(fitted: list[Trial]) -> tuple[Trial | None, tuple[str, ...]]:
    """The best refitted candidate, the simplest of those within :data:`TIE_MARGIN` of the lowest EBIC,
    and its tied rivals."""
    if not fitted:
        return None, ()
    low = min(t.ebic for t in fitted)
    tied = [t for t in fitted if t.ebic <= low + TIE_MARGIN]
    best = min(tied, key=Trial.simplicity)
    return best, tuple(t.effect for t in tied if t is not best)


def selection_round(ctx: SelectionContext, state: _State, number: int) -> SelectionRound | None:
    """One round: score every candidate at the current solution, refit the promising ones, pick one,
    check it against a refit without it, and add it if it pays by :data:`ADD_MARGIN`. Returns None when
    no candidate is left."""
    left, gen_cols = _candidates(ctx, state)
    cands: dict[str, Effect] = dict(left)
    cands.update({c: residual_effect((c,)) for c in gen_cols})
    if not cands:
        return None
    prob = ctx.problem_at(state.current, state.effects, state.start)
    scores, by_col, r = signature_scores(prob, np.zeros(prob.n_u), cands, ctx.sigma)
    n = len(r)
    e0 = ctx.ebic_of(state.current)
    n_models = len(left) + (1 if gen_cols else 0)
    trials = _named_trials(ctx, state, left, scores, n, n_models)
    if gen_cols:
        top_named = max([scores[nm]["score"] for nm in left] or [0.0])
        g = _generic_trial(ctx, state, by_col, r, gen_cols, top_named, any(t.refit for t in trials), n_models)
        if g is not None:
            trials.append(g)
    fitted = [t for t in trials if t.refit]
    _cross_start(ctx, state, fitted)
    for t in fitted:  # Wald statistic of the effect's own parameters, for the report
        t.wald = t.res.effects[t.effect].wald if t.effect in t.res.effects else 0.0
    best, rivals = _pick(fitted)
    sig = dict(scores)
    if best is None:
        return SelectionRound(round=number, ebic_current=e0, trials=tuple(trials), signatures=sig, chosen=None,
                              margin=math.inf, note=f"round {number}: no candidate worth a refit; stop")
    gain = e0 - best.ebic - ADD_MARGIN
    if gain <= 0:
        return SelectionRound(round=number, ebic_current=e0, trials=tuple(trials), signatures=sig, chosen=None,
                              margin=-gain, note=f"round {number}: no candidate lowers EBIC by more than "
                              f"{ADD_MARGIN:g} (best {best.effect}: {e0:.1f} -> {best.ebic:.1f}); stop")
    # likelihood-ratio check against a refit WITHOUT the effect from the trial's solution
    null = ctx.fit_from(best.res, state.effects, state.start, "null check")
    if not state.chosen:
        state.declared.append(null)
    e_null = ctx.ebic_of(null)
    over_null = e_null - best.ebic - ADD_MARGIN
    if over_null <= 0:
        if null.cost < state.current.cost:
            state.current = null
        return SelectionRound(round=number, ebic_current=e0, trials=tuple(trials), signatures=sig, chosen=None,
                              margin=-over_null, note=f"round {number}: {best.effect} only helped convergence "
                              f"(EBIC without it {e_null:.1f}, with it {best.ebic:.1f}); kept the better fit "
                              "without it; stop")
    state.chosen.append((best.effect, best.eff))
    state.current = best.res
    tie = f"; tied with {', '.join(rivals)}, which the data do not tell apart" if rivals else ""
    return SelectionRound(round=number, ebic_current=e0, trials=tuple(trials), signatures=sig, chosen=best.effect,
                          margin=min(gain, over_null), rivals=rivals,
                          note=f"round {number}: added {best.effect} (EBIC {e0:.1f} -> {best.ebic:.1f}, margin "
                          f"{min(gain, over_null):.1f}){tie}, rms {1e3 * best.res.rms_m:.2f} mm")


def _continue_final(ctx: SelectionContext, state: _State) -> None:
    """The final model's fit ran out of evaluations (LM crawling along a valley): continue it from where
    it stopped, with a larger cap, so the reported values and their std are those of a minimum."""
    more = ctx.fit_from(state.current, state.effects, state.start, "final fit, continued",
                        max_nfev=FINAL_MAX_NFEV)
    if more.cost <= state.current.cost:
        ctx.say(f"final fit continued: chi^2 {state.current.cost / ctx.sigma ** 2:.1f} -> "
                f"{more.cost / ctx.sigma ** 2:.1f} ({more.message})")
        state.current = more


def _swap_generic(ctx: SelectionContext, state: _State) -> dict | None:
    """If the generic residual was chosen, fit each unchosen named effect in its place (its linearised
    score may have ranked it out of a refit, or it lost by less than the margin); the best one replaces
    it when its EBIC is within :data:`TIE_MARGIN` of the residual's."""
    names = state.names
    if "residual" not in names:
        return None
    i = names.index("residual")
    e_cur = ctx.ebic_of(state.current)
    swap = None
    for name, eff in LIBRARY.items():
        trial = state.chosen[:i] + [(name, eff)] + state.chosen[i + 1:]
        if name in names or any(eff.conflicts(c) for _, c in trial if c is not eff):
            continue
        res = ctx.fit_from(state.current, (e for _, e in trial), state.start, f"residual -> {name}")
        e_s = ctx.ebic_of(res)
        if e_s < e_cur + TIE_MARGIN and (swap is None or e_s < swap[0]):
            swap = (e_s, name, trial, res)
    if swap is None:
        return None
    e_s, name, trial, res = swap
    ctx.say(f"swap: {name} in place of the generic residual (EBIC {e_cur:.1f} -> {e_s:.1f}), "
            f"rms {1e3 * res.rms_m:.2f} mm")
    state.chosen, state.current = trial, res
    return {"effect": "residual", "ebic_with": e_cur, "ebic_without": e_s, "replaced_by": name}


def _backward(ctx: SelectionContext, state: _State) -> list[dict]:
    """After the forward rounds: the swap (:func:`_swap_generic`), then backward elimination. An effect
    added early can be made redundant by later ones (a generic side force, then the named magnus force
    that explains it). Refit without each added effect in turn, from the current solution; drop the one
    whose removal gives the lowest EBIC if that is no more than :data:`ADD_MARGIN` higher than with it;
    repeat while two or more remain."""
    dropped = []
    swap = _swap_generic(ctx, state)
    if swap is not None:
        dropped.append(swap)
    while len(state.chosen) >= 2:
        e_full = ctx.ebic_of(state.current)
        best = None
        for i, (name, _) in enumerate(state.chosen):
            rest = state.chosen[:i] + state.chosen[i + 1:]
            res = ctx.fit_from(state.current, (e for _, e in rest), state.start, f"-{name}")
            e_r = ctx.ebic_of(res)
            if e_r <= e_full + ADD_MARGIN and (best is None or e_r < best[0]):
                best = (e_r, i, res)
        if best is None:
            break
        e_r, i, res = best
        name = state.chosen[i][0]
        ctx.say(f"backward: dropped {name} (EBIC {e_full:.1f} -> {e_r:.1f} without it), "
                f"rms {1e3 * res.rms_m:.2f} mm")
        dropped.append({"effect": name, "ebic_with": e_full, "ebic_without": e_r})
        state.chosen = state.chosen[:i] + state.chosen[i + 1:]
        state.current = res
    return dropped
