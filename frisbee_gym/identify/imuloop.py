"""The identification loop on sensor logs (issue 20): fit the declared model to several throws' IMU and
barometer logs, find what the residual holds, add the library's effects that pay for themselves, and
judge each one on throws the fit has not seen.

1. The declared fit (:func:`.imujoint.fit_sensor_flights`): the named coefficients and the board shared,
   each throw its own release; from the starts and by the fit's continuation over the rows, the lower
   chi^2 kept.
2. Each candidate of the library (:data:`.effects.LIBRARY`, the generic residual aside, and
   :data:`.effects.SENSOR_LIBRARY`: ``damping``, the wobble's damping derivatives, which a gyro sees)
   refitted from that solution. An effect seen in each throw's own frame (a wind: the logs carry no
   heading, so one air mass is a different vector in each throw's axes) gets a value per throw; a property
   of the disc (the Magnus force, spin-dependent lift, the damping) one value for all. A uniform wind is
   also refitted from each throw's :func:`air_frame_start` (the still-air fit moved to the vertical wind
   its barometer asks for, along the change of frame its IMU does not see), and a refit off its basin
   (:data:`OFF_BASIN`) again by the continuation over the rows; the lowest chi^2 kept. Each refit's extended BIC
   (:func:`.select.ebic` on the whitened chi^2) against the current model's.
3. The best candidate, if its EBIC is lower by :data:`TIE_MARGIN`, is then judged by leave-one-flight-out
   prediction where there are two or more throws (:func:`leave_one_out`): each throw in turn left out,
   the model fitted on the others, the left-out throw's release fitted on its first ``window_s`` with
   everything else held, and the rest of its log predicted. The effect is added only if the held-out
   chi^2 summed over the throws falls by :data:`LOFO_MARGIN` of the model's. An effect that a fit of all
   throws likes and that does not predict a throw left out is noise fitted, not an effect.
4. Rounds until no candidate is added (at most ``max_rounds``).

Every fit is in the whitened, scaled units of :class:`.imufit.FlightResidual`: chi^2 per degree of freedom
near 1 is the rest noise. A candidate whose parameters the logs cannot determine (a horizontal wind: in
the air's frame the flight is the same, and neither the IMU nor the barometer sees the ground's speed)
gains nothing and is not added; its std says so in the report.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from frisbee_gym.physics import PARAM_INDEX, Air, Disc, get_model, param_matrix, simulate_batch

from .effects import LIBRARY, SENSOR_LIBRARY, Effect
from .imu import rest_noise
from .imufit import RELEASE_NAMES, FlightResidual, bounds, guess_start, release_state
from .imujoint import SHARED_BOARD, JointSensorFit, fit_sensor_flights
from .select import SETTLE_CHI2, SETTLE_RESTARTS, TIE_MARGIN, ebic
from .sensorlog import CHANNELS, SensorFlight, SensorSpec

__all__ = ["CHANNELS", "LOFO_MARGIN", "SensorEffect", "SensorIdentification", "air_frame_start", "candidates",
           "identify_sensor_logs", "leave_one_out", "predict_held_out", "shift_to_wind"]

#: an effect must lower the held-out chi^2, summed over the throws left out, by this fraction of the
#: current model's to be added (a held-out prediction that is merely as good does not pay for the effect)
LOFO_MARGIN = 0.05
#: the columns of an ambient vector: seen in each throw's own axes, one value per throw
_PER_THROW_COLUMNS = frozenset({"wind_x", "wind_y", "wind_z"})
#: a candidate's refit that ends above this chi^2/dof (ten times the rest noise) is taken to be off its basin
#: and is run again by the continuation over the rows (:func:`_refit`); refits of a model near the noise
#: (the synthetic updraft's and control's, 1.2-1.8) are left as they were
OFF_BASIN = 10.0
#: :func:`air_frame_start` evaluates each throw's chi^2, a parabola in the vertical wind, at three winds
#: evenly spread over +-this (m/s), within what the release height's bounds allow
_WIND_Z_PROBE = 1.0


@dataclass(frozen=True)
class SensorEffect:
    """A library effect as the sensor loop fits it.

    Attributes:
        effect: the library's effect.
        per_throw: each throw has its own value (an ambient vector in the throw's axes).
    """

    effect: Effect

    @property
    def name(self) -> str:
        return self.effect.name

    @property
    def per_throw(self) -> bool:
        return bool(set(self.effect.columns) & _PER_THROW_COLUMNS)

    @property
    def columns(self) -> tuple[str, ...]:
        """Its fitted columns, then the columns it holds (``Effect.fixed``)."""
        return self.effect.columns + tuple(c for c, _ in self.effect.fixed)

    def limits(self) -> dict[str, tuple[float, float]]:
        b = self.effect.bound
        return {} if b is None else {c: (-b, b) for c in self.effect.columns}

    def typical(self) -> dict[str, float]:
        return dict(zip(self.effect.columns, self.effect.typical, strict=True))


def candidates() -> dict[str, SensorEffect]:
    """The library's named effects (the generic residual's sparse selection is the camera loop's), then those
    only an onboard log sees (:data:`.effects.SENSOR_LIBRARY`)."""
    return {name: SensorEffect(e) for name, e in {**LIBRARY, **SENSOR_LIBRARY}.items() if name != "residual"}


@dataclass(frozen=True)
class _Model:
    """The coefficients and effects of one model of the logs."""

    coefficients: tuple[str, ...]
    effects: tuple[SensorEffect, ...] = ()

    @property
    def shared(self) -> tuple[str, ...]:
        return self.coefficients + tuple(c for e in self.effects if not e.per_throw for c in e.columns)

    @property
    def own(self) -> tuple[str, ...]:
        return tuple(c for e in self.effects if e.per_throw for c in e.columns)

    @property
    def columns(self) -> tuple[str, ...]:
        """Every parameter-matrix column a prediction of this model sets: shared, own and held."""
        return self.shared + self.own + tuple(self.held())

    def held(self) -> dict[str, float]:
        return {c: v for e in self.effects for c, v in e.effect.fixed}

    def limits(self) -> dict[str, tuple[float, float]]:
        return {k: v for e in self.effects for k, v in e.limits().items()}

    def typical(self) -> dict[str, float]:
        return {k: v for e in self.effects for k, v in e.typical().items()}

    def with_effect(self, e: SensorEffect) -> _Model:
        return _Model(self.coefficients, (*self.effects, e))


@dataclass(frozen=True)
class _Settings:
    """What every fit of one loop shares."""

    spec: SensorSpec
    model: object
    disc: Disc | None
    air: Air | None
    max_nfev: int
    window_s: float
    log: object
    priors: tuple[tuple[str, tuple[float, float]], ...] = ()

    def fit(self, flights: Sequence[SensorFlight], m: _Model, starts: Sequence[Mapping[str, float]], **kw
            ) -> JointSensorFit:
        base = _base_columns(self)
        held = {**m.held(), **kw.pop("held", {})}
        full = [{**{c: base[c] for c in m.shared + m.own}, **st} for st in starts]
        return fit_sensor_flights(flights, spec=self.spec, starts=full, coefficients=tuple(c for c in m.shared
                                                                                           if c not in held),
                                  own_coefficients=m.own, model=self.model, disc=self.disc, air=self.air,
                                  max_nfev=self.max_nfev, held=held, typical=m.typical(), limits=m.limits(),
                                  priors=dict(self.priors), **kw)


def _base_columns(st: _Settings) -> dict[str, float]:
    """The declared model's value of every parameter-matrix column (an effect's start)."""
    model = get_model(st.model) if isinstance(st.model, str) else st.model
    P = param_matrix(model, st.disc or Disc(), st.air or Air())[0]
    return {name: float(P[k]) for name, k in PARAM_INDEX.items()}


def _n_residuals(fit: JointSensorFit) -> int:
    return fit.dof + fit.shared.size + fit.own.size


def _ebic(fit: JointSensorFit) -> float:
    n = _n_residuals(fit)
    return ebic(float(fit.chi2.sum()), n, fit.shared.size + fit.own.size)


@dataclass(frozen=True)
class HeldOut:
    """One throw predicted from its first seconds (:func:`predict_held_out`).

    Attributes:
        flight: its name.
        rms: (7,) rms misfit per channel over its whole flight, SI.
        chi2_rest: the whitened chi^2 of its rows after the window.
        flight_time_s: the predicted flight time, s.
        flight_time_log_s: the log's, from the release row to half a row past the impact row, s.
        values: its fitted release (and own parameters) with the model's held.
        chi2_window: the whitened chi^2 of the window's rows (what the window fit minimised).
    """

    flight: str
    rms: np.ndarray
    chi2_rest: float
    flight_time_s: float
    flight_time_log_s: float
    values: dict[str, float] = field(repr=False)
    chi2_window: float = math.nan


def predict_held_out(st: _Settings, flight: SensorFlight, m: _Model, model_fit: JointSensorFit,
                     start: Mapping[str, float]) -> HeldOut:
    """A throw the fit has not seen: its release (and its own effect parameters) fitted on its first
    ``st.window_s`` with the board, the coefficients, the shared effects and the row period held at
    ``model_fit``'s (the period: the median over its throws) and ``p0`` at its log's ground pressure
    (:func:`ground_pressure`, where it has rest rows after the impact), then its whole log predicted."""
    first = model_fit.flights[0]
    vals = model_fit.values(first)
    held = {n: vals[n] for n in SHARED_BOARD + m.shared}
    if "period" in model_fit.own_names:
        k = model_fit.own_names.index("period")
        held["period"] = float(np.median(model_fit.own[:, k]))
    ground = ground_pressure(flight)
    if ground is not None:
        held["p0"] = ground
    rows = max(int(round(st.window_s / held.get("period", float(np.mean(st.spec.sample_period))))), 8)
    win = st.fit([flight], m, [dict(start)], held=held, rows=rows, horizon_rows=())
    v = win.values(flight.name)
    fr = FlightResidual(flight, spec=st.spec, model=st.model, disc=st.disc, air=st.air, period=held.get("period"),
                        coefficients=m.columns)
    r_all = fr.residual(v)
    r_win = fr.residual(v, fr.r0 + rows)
    period = held.get("period", v.get("period"))
    return HeldOut(flight=flight.name, rms=fr.misfit(v)[1], chi2_rest=float(r_all @ r_all - r_win @ r_win),
                   flight_time_s=landing(fr, v)[0], flight_time_log_s=(fr.r1 - fr.r0 + 0.5) * period, values=v,
                   chi2_window=float(r_win @ r_win))


def ground_pressure(flight: SensorFlight) -> float | None:
    """The pressure at the ground (Pa): the barometer's mean over the rest rows after the impact (the disc
    lying on the ground), or None without such rows. A barometer sees only changes of height; held at
    this, a throw's first seconds fix its height, which otherwise only its landing does."""
    rows = [np.arange(a, b) for a, b in flight.rest if a > (flight.impact_row or 0)]
    if not rows:
        return None
    p = flight.data[np.concatenate(rows), 6]
    p = p[np.isfinite(p)]
    return float(np.mean(p)) if len(p) else None


def shift_to_wind(v: Mapping[str, float], wind_z: float, *, flight_time_s: float, air: Air) -> dict[str, float]:
    """A throw's parameters ``v`` (fitted in still air) with a uniform vertical wind ``wind_z`` (m/s) added so
    that nothing its IMU sees changes: in the air's frame a uniform wind is a change of frame, so the
    release velocity gains the wind (``speed`` and ``aoa`` at the same attitude). The release ``height``
    loses ``wind_z x flight_time_s`` (the flight's landing time), so that it still lands then, and ``p0`` the
    pressure of that height, so that the barometer's first reading holds. What changes is the barometer's
    slope, by ``-rho g wind_z`` Pa/s. The horizontal wind, which no onboard sensor sees, is left at zero."""
    gam = math.radians(v["pitch"] - v["aoa"])
    vx, vz = v["speed"] * math.cos(gam), v["speed"] * math.sin(gam) + wind_z
    dh = wind_z * flight_time_s
    return {**v, "speed": math.hypot(vx, vz), "aoa": v["pitch"] - math.degrees(math.atan2(vz, vx)),
            "height": v["height"] - dh, "p0": v["p0"] - air.density * air.gravity * dh, "wind_x": 0.0,
            "wind_y": 0.0, "wind_z": wind_z}


def air_frame_start(st: _Settings, flight: SensorFlight, m: _Model, v: Mapping[str, float]) -> dict[str, float]:
    """The start of a uniform wind's refit for one throw: :func:`shift_to_wind` of its still-air fit ``v``
    at the vertical wind its barometer asks for. Along that family the IMU's residual does not change (to
    the integrator's tolerance, tests/test_imu_wind_frame.py) and the barometer's and the landing's are
    linear in ``wind_z``, so the chi^2 is a parabola: three probes (:data:`_WIND_Z_PROBE`) give its
    minimum in closed form, no solver path involved. (Refitted from ``wind_z = 0`` at the still-air
    release, the wind's basin is narrow: on the synthetic updraft logs a start 0.2 m/s off the truth, the
    release held, ends 1e4 x the noise; issue 19.)"""
    air = st.air or Air()
    fr = FlightResidual(flight, spec=st.spec, model=st.model, disc=st.disc, air=air, coefficients=m.columns)
    v = {**m.held(), **{c: 0.0 for c in ("wind_x", "wind_y", "wind_z")}, **v}
    # the still-air fit's own landing (not the log's), so that the shifted flight lands when it does and
    # the IMU's rows, held after a landing, do not change
    t_land = landing(fr, v)[0]
    if not (math.isfinite(t_land) and t_land > 0):  # no landing to keep: the declared solution, wind 0
        return {**v, "wind_z": 0.0}
    lo, hi = bounds(("spin", "height"), st.spec, spin=v["spin"])
    # the heights the bounds allow bound the wind (height - wind_z t_land within them)
    w_lo, w_hi = (v["height"] - hi[1]) / t_land, (v["height"] - lo[1]) / t_land
    probes = np.linspace(max(-_WIND_Z_PROBE, w_lo), min(_WIND_Z_PROBE, w_hi), 3)
    if not probes[2] - probes[0] > 1e-6:
        return shift_to_wind(v, 0.0, flight_time_s=t_land, air=air)
    chi2 = []
    for w in probes:
        r = fr.residual(shift_to_wind(v, float(w), flight_time_s=t_land, air=air))
        chi2.append(math.fsum(r * r))
    a, b, _ = np.polyfit(probes, chi2, 2)
    w = float(np.clip(-b / (2 * a), w_lo, w_hi)) if a > 0 else 0.0
    return shift_to_wind(v, w, flight_time_s=t_land, air=air)


def predict_from_log(st: _Settings, flight: SensorFlight, m: _Model, model_fit: JointSensorFit, *,
                     n_phases: int = 12) -> HeldOut:
    """:func:`predict_held_out` from the log alone (:func:`.imufit.guess_start`, the spin from the gyro, p0
    from the barometer), from ``n_phases`` spin phases; the window fit of lowest chi^2 predicts."""
    g = guess_start(flight, st.spec)
    r0 = flight.release_row
    base = _base_columns(st)
    air = st.air or Air()
    g.update(spin=float(np.nan_to_num(flight.data[r0 + 1, 5], nan=50.0)), wobble_x=0.0, wobble_y=0.0,
             p0=float(flight.data[r0, 6]) + air.density * air.gravity * g["height"],
             period=float(np.mean(st.spec.sample_period)), **{c: base[c] for c in m.own})
    best = None
    for k in range(n_phases):
        h = predict_held_out(st, flight, m, model_fit, {**g, "phase": 2 * math.pi * k / n_phases})
        if best is None or h.chi2_window < best.chi2_window:
            best = h
    return best


def landing(fr: FlightResidual, v: Mapping[str, float]) -> tuple[float, float]:
    """The time from the release to the centre of mass reaching the ground (s) and the range there (m,
    horizontal, from the release point) of the model at ``v``."""
    P = fr.P_base.copy()
    for c in fr.coefficients:
        P[:, PARAM_INDEX[c]] = v[c]
    y0 = release_state(*(v[n] for n in RELEASE_NAMES))
    out = simulate_batch(y0[None, :], model=fr.model, params=P, t_end=30.0, ground=True, rtol=1e-8, atol=1e-8)
    xy = out.final_state[0, :2] - y0[:2]
    return float(out.flight_time_s[0]), float(np.hypot(*xy))


def leave_one_out(st: _Settings, flights: Sequence[SensorFlight], m: _Model, fit: JointSensorFit
                  ) -> list[HeldOut]:
    """Each throw left out in turn: ``m`` fitted on the others (from ``fit``'s solution), the left-out one
    predicted from its first seconds (:func:`predict_held_out`)."""
    out = []
    for i, f in enumerate(flights):
        rest = [g for j, g in enumerate(flights) if j != i]
        sub = st.fit(rest, m, [fit.values(g.name) for g in rest], horizon_rows=())
        out.append(predict_held_out(st, f, m, sub, fit.values(f.name)))
    return out


@dataclass
class SensorRound:
    """One round of the selection: each candidate's EBIC drop and the leader's held-out test."""

    drops: dict[str, float]
    leader: str | None
    lofo_before: float | None = None
    lofo_after: float | None = None
    added: bool = False


@dataclass
class SensorIdentification:
    """What :func:`identify_sensor_logs` returns.

    Attributes:
        before: the declared model's joint fit.
        after: the final model's.
        effects_added: the effects added, in order.
        noise: (F, 7) each throw's rest noise per channel (the yardstick), SI.
        rounds: the selection's rounds.
        candidate_fits: the last round's refit of every candidate (its parameters' std says what the logs
            determine), by name.
        held_out_before: the declared model's leave-one-out predictions (None with one throw).
        held_out_after: the final model's.
        settings: what the loop's fits shared (for :func:`predict_from_log` on throws held out).
        model_before: the declared model's coefficients (and no effects).
        model_after: the final model's coefficients and effects.
    """

    before: JointSensorFit
    after: JointSensorFit
    effects_added: list[str]
    noise: np.ndarray
    rounds: list[SensorRound]
    candidate_fits: dict[str, JointSensorFit]
    held_out_before: list[HeldOut] | None = None
    held_out_after: list[HeldOut] | None = None
    settings: _Settings | None = field(default=None, repr=False)
    model_before: _Model | None = None
    model_after: _Model | None = None


def _refit(st: _Settings, flights: Sequence[SensorFlight], m: _Model, e: SensorEffect, current: JointSensorFit
           ) -> JointSensorFit:
    """The candidate ``e`` refitted from ``current``'s solution (its parameters at the declared model's
    values); a uniform wind also from each throw's :func:`air_frame_start`; and, where the best of those is
    off its basin (chi^2/dof > :data:`OFF_BASIN`), by the joint fit's continuation over the rows from the
    same start, as the declared fit is, and that settled (:func:`_settled`). The lowest chi^2 is kept.

    The continuation is what an effect on the wobble needs: freed at once over the whole flight, a lighter
    damping first meets the late rows, where the model's nutation is out of phase with the log's, and stays
    near the declared value; fitted over the first rows first it follows the wobble out (on the synthetic
    backhands with 0.2 x Hummel's damping planted: chi^2/dof 3.7e4 directly, 37.6 by the continuation)."""
    m_new = m.with_effect(e)
    start = [current.values(f.name) for f in flights]
    tries = [st.fit(flights, m_new, start, horizon_rows=())]
    if "wind_z" in e.columns and not e.effect.fixed:
        starts = [air_frame_start(st, f, m_new, v) for f, v in zip(flights, start, strict=True)]
        tries.append(st.fit(flights, m_new, starts, horizon_rows=()))
    best = min(tries, key=_chi2)
    if _chi2(best) > OFF_BASIN * best.dof:
        best = _settled(st, flights, m_new, min((best, st.fit(flights, m_new, start)), key=_chi2))
    return best


def _chi2(fit: JointSensorFit) -> float:
    """A joint fit's chi^2, summed exactly (so that the throws' order does not decide a comparison)."""
    return math.fsum(fit.chi2)


def _settled(st: _Settings, flights: Sequence[SensorFlight], m: _Model, fit: JointSensorFit) -> JointSensorFit:
    """``fit`` restarted from its own solution (the solver's damping and scaling afresh, all rows at once)
    while a restart gains more than :data:`.select.SETTLE_CHI2`, at most :data:`.select.SETTLE_RESTARTS`
    times; the lowest chi^2 kept. A continuation stops where its last stage's solver stops, not at a minimum:
    on the synthetic backhands with the damping planted, at chi^2/dof 37.6, where one restart reaches 1.305
    and the next 1.291 (the truth: 1.29)."""
    for _ in range(SETTLE_RESTARTS):
        again = st.fit(flights, m, [fit.values(f.name) for f in flights], horizon_rows=())
        gain = _chi2(fit) - _chi2(again)
        if gain > 0:
            fit = again
        if gain < SETTLE_CHI2:
            break
    return fit


def identify_sensor_logs(flights: Sequence[SensorFlight], *, spec: SensorSpec, starts: Sequence[Mapping[str, float]],
                         coefficients: tuple[str, ...] = (), effects: tuple[str, ...] | None = None,
                         model="hummel-long", disc: Disc | None = None, air: Air | None = None,
                         window_s: float = 0.5, max_rounds: int = 2, max_nfev: int = 60,
                         priors: Mapping[str, tuple[float, float]] | None = None, log=None) -> SensorIdentification:
    """The loop of the module docstring on several throws of one board and disc.

    Args:
        flights: the throws, each with ``release_row``, ``impact_row`` and a rest stretch.
        spec: the sensor's declared facts.
        starts: per throw, a start in its basin (e.g. its one-log fit's values, :func:`.imufit.fit_sensor_flight`).
        coefficients: the declared model's coefficients fitted, shared by every throw.
        effects: None: the selection from the library's effects; a tuple: only these candidates.
        model: the declared model (held but for ``coefficients``).
        disc: the disc (default the thesis's Ultrastar).
        air: the air (default standard, still).
        window_s: a held-out throw's first seconds its release is fitted on.
        max_rounds: at most this many effects are added.
        max_nfev: the solver's cap, each stage of each fit.
        priors: Gaussian priors ``name -> (mean, std)`` on coefficients and on every throw's own parameters
            (:func:`.imujoint.fit_sensor_flights`): every fit is then a MAP estimate.
        log: a callable taking a line of progress, or None.

    Returns:
        A :class:`SensorIdentification`.

    Raises:
        ValueError: an unknown effect name, no throws, or ``window_s`` not positive.
    """
    if not (window_s > 0):
        raise ValueError(f"window_s must be positive, got {window_s!r}")
    lib = candidates()
    names = tuple(lib) if effects is None else tuple(effects)
    unknown = [n for n in names if n not in lib]
    if unknown:
        raise ValueError(f"unknown effect {unknown[0]!r} for sensor logs; choose from {', '.join(lib)}")
    say = log or (lambda _s: None)
    st = _Settings(spec=spec, model=model, disc=disc, air=air, max_nfev=max_nfev, window_s=window_s, log=log,
                   priors=tuple((priors or {}).items()))
    m = _Model(tuple(coefficients))
    # from the starts directly and by the joint fit's continuation over the rows (for starts off their
    # basin); the lower chi^2 is kept (on the synthetic control set: 1.25 against 23 per dof)
    tries = [st.fit(flights, m, starts, horizon_rows=()), st.fit(flights, m, starts)]
    current = min(tries, key=lambda r: float(r.chi2.sum()))
    before = current
    say(f"declared model: chi2/dof {current.chi2.sum() / current.dof:.4g}")
    lofo_now = leave_one_out(st, flights, m, current) if len(flights) > 1 else None
    held_before = lofo_now
    rounds: list[SensorRound] = []
    cand_fits: dict[str, JointSensorFit] = {}
    for _ in range(max_rounds):
        left = [lib[n] for n in names if n not in {e.name for e in m.effects}
                and not any(lib[n].effect.conflicts(e.effect) for e in m.effects)]
        if not left:
            break
        refits = {e.name: _refit(st, flights, m, e, current) for e in left}
        cand_fits.update(refits)
        drops = {n: _ebic(current) - _ebic(r) for n, r in refits.items()}
        leader = max(drops, key=lambda n: (drops[n], -names.index(n)))
        rnd = SensorRound(drops=drops, leader=leader)
        rounds.append(rnd)
        say("candidates: " + ", ".join(f"{n} {d:+.1f}" for n, d in drops.items()))
        if drops[leader] < TIE_MARGIN:
            rnd.leader = None
            break
        m_new = m.with_effect(lib[leader])
        if lofo_now is not None:
            lofo_new = leave_one_out(st, flights, m_new, refits[leader])
            rnd.lofo_before = sum(h.chi2_rest for h in lofo_now)
            rnd.lofo_after = sum(h.chi2_rest for h in lofo_new)
            say(f"{leader}: held-out chi2 {rnd.lofo_before:.5g} -> {rnd.lofo_after:.5g}")
            if rnd.lofo_after > (1.0 - LOFO_MARGIN) * rnd.lofo_before:
                break
            lofo_now = lofo_new
        rnd.added = True
        m, current = m_new, refits[leader]
    noise = np.array([rest_noise(f).std for f in flights])
    return SensorIdentification(before=before, after=current, effects_added=[e.name for e in m.effects], noise=noise,
                                rounds=rounds, candidate_fits=cand_fits, held_out_before=held_before,
                                held_out_after=lofo_now, settings=st, model_before=_Model(tuple(coefficients)),
                                model_after=m)


def channel_table(values: np.ndarray) -> dict[str, float]:
    """A (7,) per-channel array as ``{channel: value}`` (:data:`CHANNELS`)."""
    return {c: float(x) for c, x in zip(CHANNELS, values, strict=True) if math.isfinite(float(x))}
