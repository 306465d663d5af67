"""The least-squares estimator of Hummel (2003) Ch. 3: coefficients and per-flight initial conditions.

Unknowns (Sec. 3.3.3): the chosen subset of the 10 coefficients of the Ch. 3 model (eq. 3.3-3.8 form,
as the flight core runs it), the parameters of any added effects (:mod:`.effects`), and each flight's
initial conditions in the thesis's 12-state ``[x y z vx vy vz phi theta phid thetad gammad gamma]``
at its first observed sample. The spin angle gamma cannot be seen from centre-of-mass positions of an
axisymmetric disc and is held fixed, so each flight contributes 11 unknowns.

Residuals are model minus measured positions at every observed, non-outlier sample of every flight.
``scipy.optimize.least_squares`` (trust-region reflective, Huber loss with ``f_scale`` = 3 x the
data's own noise estimate) minimises them in scaled variables ``u = (p - p_start) / typical``. The
Jacobian is forward differences from **one** batched simulation per iteration: every perturbed
flight (each global parameter for all flights, each initial condition for its own flight) flies in a
single :func:`frisbee_gym.physics.simulate_batch` call, where the thesis ran 10 + 12n simulations.

Parameter uncertainties: ``cov = s^2 (J^T J)^-1`` (pseudo-inverse) with ``s^2`` the residual variance
over inliers, at the solution. They are the thesis's Sec. 3.6 statement that the variances scale with
the mean squared measurement noise (Hubbard and Alaways, 1989); they do not include model error.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from frisbee_gym.physics import (
    COEFFICIENT_NAMES,
    PARAM_INDEX,
    Air,
    Disc,
    get_model,
    param_matrix,
    public_to_thesis,
    simulate_batch,
    thesis_to_public,
)

from .data import FlightSet
from .effects import Effect
from .priors import RELEASE_KEYS, Priors

#: Typical magnitudes (scaling and finite-difference steps) of the coefficients.
COEFF_TYPICAL = dict(CLo=0.1, CLa=0.5, CDo=0.05, CDa=0.2, CMo=0.02, CMa=0.1, CRr=0.002, CMq=0.005,
                     CRp=0.005, CNr=1e-5)
IC_NAMES: tuple[str, ...] = ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "phid", "thetad", "gammad", "gamma")
IC_TYPICAL = np.array([0.1, 0.1, 0.1, 0.5, 0.5, 0.5, 0.05, 0.05, 1.0, 1.0, 5.0, 1.0])
IC_FREE = np.array([True] * 11 + [False])  # gamma is unobservable from COM tracks
#: Bounds on the initial conditions (thesis 12-state index -> (lo, hi)): the release between the
#: ground and 20 m (z is down in the thesis state), each velocity component below 60 m/s (a top
#: view does not see vz: without a bound it trades against a vertical wind), the disc tilted less
#: than 86 deg, wobble rates
#: below 30 rad/s (a few degrees of nutation at twice a 130 rad/s spin: about 13 rad/s), and the spin
#: below 400 rad/s either way (disc-golf drives: 120-150 rad/s). Data-free directions (the height and
#: wobble of a top view) cannot run away.
IC_BOUNDS: dict[int, tuple[float, float]] = {2: (-20.0, 0.0), 3: (-60.0, 60.0), 4: (-60.0, 60.0), 5: (-60.0, 60.0),
                                            6: (-1.5, 1.5), 7: (-1.5, 1.5), 8: (-30.0, 30.0), 9: (-30.0, 30.0),
                                            10: (-400.0, 400.0)}
FIT_PRESETS = {
    "all": COEFFICIENT_NAMES,
    "damping": ("CMq", "CRp", "CNr"),
    "none": (),
}
FD_STEP = 1e-4  # forward-difference step in scaled units (typical x 1e-4)
#: Physical bounds on the coefficients (code form, per radian): lift grows with alpha, the drag at zero
#: lift is positive and grows with alpha^2, and the pitch, roll and spin damping oppose their rates
#: (Hummel 2003 Table 3-2 signs). Wide enough that no measured disc (Ultrastar: CLa 1.9, CDo 0.18)
#: sits near one; they only stop a fit the data cannot constrain from going unphysical.
COEFF_BOUNDS: dict[str, tuple[float, float]] = {
    "CLa": (0.05, 20.0), "CDo": (0.005, 2.0), "CDa": (0.0, 20.0),
    "CMq": (-1.0, 0.0), "CRp": (-1.0, 0.0), "CNr": (-1e-2, 0.0),
}


def parse_fit(spec: str | list[str] | tuple[str, ...] | None) -> tuple[str, ...]:
    """``all`` (default), ``damping`` (CMq, CRp, CNr as the thesis did for long flights), ``none``, or a
    comma list of coefficient names."""
    if spec is None:
        return COEFFICIENT_NAMES
    if isinstance(spec, str):
        s = spec.strip()
        if s.lower() in FIT_PRESETS:
            return FIT_PRESETS[s.lower()]
        names = [x.strip() for x in s.split(",") if x.strip()]
    else:
        names = list(spec)
    for n in names:
        if n not in COEFFICIENT_NAMES:
            raise ValueError(f"unknown coefficient {n!r} in --fit; choose from {', '.join(COEFFICIENT_NAMES)} "
                             f"or {', '.join(FIT_PRESETS)}")
    return tuple(n for n in COEFFICIENT_NAMES if n in names)


@dataclass
class FitResult:
    """The estimator's answer (cf. ``scipy.optimize.OptimizeResult``)."""

    coefficients: dict[str, float]
    coefficient_std: dict[str, float]
    fitted: tuple[str, ...]
    effects: dict[str, dict[str, dict[str, float]]]  # name -> {"params": {...}, "std": {...}}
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

    def __post_init__(self) -> None:
        if math.isnan(self.cost):
            self.cost = self.ssr


class Problem:
    """Residuals and batched finite-difference Jacobian of the joint fit (one object per fit)."""

    def __init__(self, data: FlightSet, model, *, fit: tuple[str, ...], effects: tuple[Effect, ...] = (),
                 disc: Disc | None = None, air: Air | None = None, initial_thesis: np.ndarray,
                 effect_start: dict[str, dict[str, float]] | None = None, rtol: float = 1e-9,
                 atol: float | None = None, fit_ic: bool = True, horizon: float | None = None,
                 coef_start: dict[str, float] | None = None, priors: Priors | None = None,
                 sigma: float = 1.0):
        self.data = data
        self.model = _linear(model)
        self.disc = disc or Disc()
        self.air = air or Air()
        self.rtol, self.atol = rtol, (atol if atol is not None else rtol)
        self.fit = tuple(fit)
        self.effects = tuple(effects)
        base = param_matrix(self.model, self.disc, self.air, 1)[0].astype(float)
        for name, v in (coef_start or {}).items():
            base[PARAM_INDEX[name]] = float(v)
        for e in self.effects:
            for col, v in e.fixed:
                base[PARAM_INDEX[col]] = float(v)
        self.base = base
        # global parameters: (column index, typical, start value, label)
        g_cols, g_typ, g_start, g_label = [], [], [], []
        for name in self.fit:
            g_cols.append(PARAM_INDEX[name])
            g_typ.append(max(abs(base[PARAM_INDEX[name]]), COEFF_TYPICAL[name]))
            g_start.append(base[PARAM_INDEX[name]])
            g_label.append(("coef", name, name))
        for e in self.effects:
            start = (effect_start or {}).get(e.name, {})
            for pname, col, typ in zip(e.params, e.columns, e.typical, strict=True):
                g_cols.append(PARAM_INDEX[col])
                g_typ.append(typ)
                g_start.append(base[PARAM_INDEX[col]] + float(start.get(pname, 0.0)))
                g_label.append((e.name, pname, col))
        self.g_cols = np.array(g_cols, dtype=int)
        self.g_typ = np.array(g_typ, dtype=float)
        self.g_label = g_label
        self.n_global = len(g_cols)
        # physical bounds (COEFF_BOUNDS); a start on or beyond one is moved just inside
        self.g_lo = np.full(self.n_global, -np.inf)
        self.g_hi = np.full(self.n_global, np.inf)
        bound = {e.name: e.bound for e in self.effects}
        for k, (kind, pname, _) in enumerate(g_label):
            if kind == "coef" and pname in COEFF_BOUNDS:
                self.g_lo[k], self.g_hi[k] = COEFF_BOUNDS[pname]
            elif kind != "coef" and bound.get(kind) is not None:
                self.g_lo[k], self.g_hi[k] = -bound[kind], bound[kind]
        margin = 1e-6 * self.g_typ
        self.g_start = np.clip(np.array(g_start, dtype=float), self.g_lo + margin, self.g_hi - margin)
        # per-flight data
        self.n_flights = data.n_flights
        outl = data.outliers if data.outliers else tuple(np.zeros(len(f.t), bool) for f in data.flights)
        self.used = [f.observed & ~o for f, o in zip(data.flights, outl, strict=True)]
        self.t0 = np.array([f.t[u][0] for f, u in zip(data.flights, self.used, strict=True)])
        if horizon is not None:  # only the samples within ``horizon`` s of each flight's start
            self.used = [u & (f.t <= t0 + horizon) for f, u, t0 in zip(data.flights, self.used, self.t0,
                                                                        strict=True)]
        self.m_used = [int(u.sum()) for u in self.used]
        self.M = max(self.m_used)
        self.teval = np.full((self.n_flights, self.M), np.nan)
        for i, (f, u) in enumerate(zip(data.flights, self.used, strict=True)):
            self.teval[i, : self.m_used[i]] = f.t[u] - self.t0[i]
        self.t_end = float(np.nanmax(self.teval)) + 1e-6
        self.meas = [f.position[u] for f, u in zip(data.flights, self.used, strict=True)]
        self.s0 = np.array(initial_thesis, dtype=float).reshape(self.n_flights, 12)
        self.fit_ic = fit_ic
        self.ic_free = np.nonzero(IC_FREE)[0] if fit_ic else np.zeros(0, dtype=int)
        self.n_ic = len(self.ic_free)
        self.n_u = self.n_global + self.n_flights * self.n_ic
        self.obs = [f.observed_axes[u] for f, u in zip(data.flights, self.used, strict=True)]  # (m_i, 3)
        self.n_obs = [int(o.sum()) for o in self.obs]
        self.n_res = sum(self.n_obs)
        self.sigma = float(sigma)
        self.camera = data.camera  # the measurement model: positions are compared as the camera saw them
        self._prior_rows(priors or Priors())
        self._cache_key: bytes | None = None
        self._cache_pos: np.ndarray | None = None
        self._jac_key: tuple | None = None
        self._jac: np.ndarray | None = None
        self.n_sims = 0
        self.n_batches = 0

    # -- parameter vector <-> physical values
    def unpack(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = self.g_start + self.g_typ * u[: self.n_global]
        params = np.repeat(self.base[None, :], self.n_flights, axis=0)
        params[:, self.g_cols] = g[None, :]
        s12 = self.s0.copy()
        if self.n_ic:
            du = u[self.n_global:].reshape(self.n_flights, self.n_ic)
            s12[:, self.ic_free] += du * IC_TYPICAL[self.ic_free]
        return params, s12

    def _fly(self, params: np.ndarray, s12: np.ndarray, rows: np.ndarray) -> np.ndarray:
        y0 = thesis_to_public(s12)
        res = simulate_batch(y0, model=self.model, params=params, t_eval=self.teval[rows], t_end=self.t_end,
                             ground=False,
                             rtol=self.rtol, atol=self.atol)
        self.n_sims += len(rows)
        self.n_batches += 1
        return res.states

    def positions(self, u: np.ndarray) -> np.ndarray:
        key = u.tobytes()
        if key != self._cache_key:
            params, s12 = self.unpack(u)
            states = self._fly(params, s12, np.arange(self.n_flights))
            self._cache_key, self._cache_pos = key, self._seen(states[..., :3])
            self._cache_states = states
        return self._cache_pos

    def _seen(self, pos: np.ndarray) -> np.ndarray:
        """Model positions as the data's camera records them (:meth:`.camera.Camera.seen`)."""
        return pos if self.camera is None else self.camera.seen(pos)

    def states(self, u: np.ndarray) -> np.ndarray:
        self.positions(u)
        return self._cache_states

    def _prior_rows(self, priors: Priors) -> None:
        """Prior rows ``sigma (p - mean) / std`` as a linear map of u: ``rows = A u + c``."""
        idx, typ, mean, std, names = [], [], [], [], []
        for k, (kind, pname, _) in enumerate(self.g_label):
            if kind == "coef" and pname in priors.coefficients:
                m, sd = priors.coefficients[pname]
                idx.append(k)
                typ.append(self.g_typ[k])
                mean.append(m - self.g_start[k])
                std.append(sd)
                names.append(pname)
        if self.n_ic:
            free = list(self.ic_free)
            for key, (m, sd) in priors.release.items():
                for n_j, (j, sign) in enumerate(RELEASE_KEYS[key]):
                    if j not in free:
                        continue
                    for i in range(self.n_flights):
                        idx.append(self.n_global + i * self.n_ic + free.index(j))
                        typ.append(sign * IC_TYPICAL[j])
                        mean.append(m - sign * self.s0[i, j])
                        std.append(sd)
                        names.append(f"{self.data.flights[i].name}:{key}" + (f"{n_j + 1}" if n_j else ""))
        n = len(idx)
        self.prior_names = names
        self.prior_std = np.array(std, dtype=float)
        self.prior_A = np.zeros((n, self.n_u))
        self.prior_A[np.arange(n), idx] = self.sigma * np.array(typ, dtype=float) / self.prior_std if n else 0.0
        self.prior_c = -self.sigma * np.array(mean, dtype=float) / self.prior_std if n else np.zeros(0)
        self.prior_idx = np.array(idx, dtype=int)
        self.prior_scale = np.abs(np.array(typ, dtype=float))  # parameter units per u unit

    def _flatten(self, pos: np.ndarray) -> np.ndarray:
        parts = [(pos[i, : self.m_used[i]] - self.meas[i])[self.obs[i]] for i in range(self.n_flights)]
        return np.concatenate(parts)

    def data_residual(self, u: np.ndarray) -> np.ndarray:
        """Model minus measured at the used samples' observed coordinates (m)."""
        r = self._flatten(self.positions(u))
        if not np.all(np.isfinite(r)):  # a wild trial step: make it unattractive, never NaN
            r = np.where(np.isfinite(r), r, 1e3)
        return r

    def residual(self, u: np.ndarray) -> np.ndarray:
        """The data residual, then the priors' rows (the MAP objective is its sum of squares)."""
        if not len(self.prior_c):
            return self.data_residual(u)
        return np.concatenate([self.data_residual(u), self.prior_A @ u + self.prior_c])

    def u_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on u (the coefficients' physical bounds; everything else free)."""
        lo = np.full(self.n_u, -np.inf)
        hi = np.full(self.n_u, np.inf)
        lo[: self.n_global] = (self.g_lo - self.g_start) / self.g_typ
        hi[: self.n_global] = (self.g_hi - self.g_start) / self.g_typ
        free = list(self.ic_free)
        for j, (a, b) in IC_BOUNDS.items():
            if j not in free:
                continue
            k = self.n_global + np.arange(self.n_flights) * self.n_ic + free.index(j)
            # a start outside a bound keeps that side open rather than making the start infeasible; a start
            # on it (a previous stage's solution held there) keeps the bound
            s0 = self.s0[:, j]
            lo[k] = np.where(s0 >= a, (a - s0) / IC_TYPICAL[j], -np.inf)
            hi[k] = np.where(s0 <= b, (b - s0) / IC_TYPICAL[j], np.inf)
        return lo, hi

    def jacobian(self, u: np.ndarray, extra_cols: tuple[int, ...] = (), extra_typ: tuple[float, ...] = (),
                 extra_fixed: tuple[tuple[tuple[int, float], ...], ...] = ()) -> np.ndarray:
        """d residual / d u (n_res, n_u); with ``extra_cols`` also the columns of those parameter-matrix
        entries (signatures of candidate effects), appended on the right; ``extra_fixed[k]`` are
        ``(column, value)`` pairs set while extra column k is perturbed (an effect's fixed columns)."""
        key = (u.tobytes(), tuple(extra_cols), tuple(extra_fixed))
        if self._jac_key == key:
            return self._jac
        base_pos = self.positions(u)
        params, s12 = self.unpack(u)
        N, G = self.n_flights, self.n_global
        cols = list(self.g_cols) + list(extra_cols)
        typ = list(self.g_typ) + list(extra_typ)
        fit_n = len(cols)
        rows, P, S = [], [], []
        fixed = [()] * self.n_global + list(extra_fixed) + [()] * (len(extra_cols) - len(extra_fixed))
        for k in range(fit_n):
            p = params.copy()
            for c, v in fixed[k]:
                p[:, c] = v
            p[:, cols[k]] += FD_STEP * typ[k]
            P.append(p)
            S.append(s12)
            rows.append(np.arange(N))
        for j in self.ic_free:
            s = s12.copy()
            s[:, j] += FD_STEP * IC_TYPICAL[j]
            P.append(params)
            S.append(s)
            rows.append(np.arange(N))
        n_prior = len(self.prior_c)
        if not rows:
            return np.zeros((self.n_res + n_prior, 0))
        rows_a = np.concatenate(rows)
        pos = self._seen(self._fly(np.concatenate(P), np.concatenate(S), rows_a)[..., :3])
        n_tot = G + N * self.n_ic
        J = np.zeros((self.n_res + n_prior, n_tot + len(extra_cols)))
        offs = np.concatenate([[0], np.cumsum(self.n_obs)])
        b = 0
        for k in range(fit_n):
            d = (pos[b:b + N] - base_pos) / FD_STEP
            col = k if k < G else n_tot + (k - G)
            for i in range(N):
                J[offs[i]:offs[i + 1], col] = d[i, : self.m_used[i]][self.obs[i]]
            b += N
        for jj, _ in enumerate(self.ic_free):
            d = (pos[b:b + N] - base_pos) / FD_STEP
            for i in range(N):
                J[offs[i]:offs[i + 1], G + i * self.n_ic + jj] = d[i, : self.m_used[i]][self.obs[i]]
            b += N
        J[~np.isfinite(J)] = 0.0
        if n_prior:
            J[self.n_res:, :n_tot] = self.prior_A
        self._jac_key, self._jac = key, J
        return J


def _linear(model):
    m = get_model(model) if isinstance(model, str) else model
    return m.replace(kind="linear") if m.kind != "linear" else m


def fit_flights(data: FlightSet, model="hummel-long", *, fit: tuple[str, ...] | str | None = None,
                effects: tuple[Effect, ...] = (), initial_thesis: np.ndarray | None = None,
                effect_start: dict[str, dict[str, float]] | None = None, disc: Disc | None = None,
                air: Air | None = None, noise_m: float | None = None, fit_ic: bool = True,
                max_nfev: int = 60, rtol: float = 1e-6, chi2_tol: float = 0.1, spin_guess: float = 50.0,
                coef_start: dict[str, float] | None = None, progress: bool = False, desc: str = "fit",
                priors: Priors | None = None, horizon: float | None = None) -> FitResult:
    """Fit the Ch. 3 model (+ effects) and per-flight initial conditions to measured flights.

    Args:
        data: the flights (outlier masks, if set by :func:`.data.flag_outliers`, exclude samples).
        model: preset name or :class:`~frisbee_gym.physics.AeroModel` to start from (a ``table`` model
            starts from its Table 3-2 linear approximation; the estimator fits the linear form).
        fit: coefficients to estimate (see :func:`parse_fit`); the others stay at the model's values.
        effects: candidate effects to include, their parameters estimated too.
        initial_thesis: (N, 12) starting initial conditions. Default: :func:`guess_initial`, refined by
            fitting the initial conditions alone (coefficients held) on growing time horizons
            (:func:`horizons`: 0.5 s, 1 s, all) so that a poor guess of attitude and spin does not trap
            the fit. Flights longer than 3.3 s (horizons of 2 s and more) continue instead: the initial
            conditions alone up to 1 s, then everything (coefficients, effects) on each longer horizon
            from the shorter one's solution, then all. On the two shotshaper drives (6 s), with
            horizons growing by 1.25, that takes 70-80 s to 60 mm (at a load of two fits), against 57 s
            to 79.8 mm when they doubled and 415 s to 126 mm for the initial conditions alone up to all.
        effect_start: starting values of effect parameters, ``{effect: {param: value}}``.
        noise_m: per-axis noise for the robust loss scale; default from the data (:func:`.data.noise_sigma`).
        fit_ic: estimate the initial conditions too (default True).
        max_nfev: cap on residual evaluations of the main fit.
        rtol: integrator tolerance (1e-6 keeps the integration error near 1e-5 m, far below the noise).
        chi2_tol: converged when two iterations in a row lower chi^2 = SSR / sigma^2 by less than this.
        spin_guess: starting spin, rad/s, when the initial conditions are guessed.
        coef_start: starting coefficient values (default the model's), e.g. a previous fit's.
        progress: show a tqdm bar of iterations.
        priors: Gaussian priors (:class:`.priors.Priors`): the fit is then a MAP estimate.
        horizon: fit only the samples within this many seconds of each flight's first one.
    """
    from .data import noise_sigma

    t_start = time.perf_counter()
    fit = parse_fit(fit) if not isinstance(fit, tuple) else fit
    sigma = noise_m if noise_m is not None else noise_sigma(data, data.outliers or None)
    sigma = max(float(sigma), 1e-5)
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=None, desc=desc, unit="iter", leave=False)
    nfev = njev = 0
    try:
        if initial_thesis is None:
            rel = priors.release if priors else {}
            initial_thesis = guess_initial(data, model, disc=disc, air=air,
                                           spin=rel.get("spin", (spin_guess, 0))[0],
                                           height=rel.get("height", (1.0, 0))[0])
            stages = horizons(data, horizon)
            # long flights: the initial conditions alone up to 1 s, then everything on each longer horizon
            long = [h for h in stages if h is not None and h > 1.0] if fit else []
            if long:
                stages = tuple(h for h in stages if h is not None and h <= 1.0)
            if fit_ic:
                eff_start = dict(effect_start or {})
                for stage in stages:
                    # initial conditions (and the effects' parameters) with the coefficients held
                    pre = Problem(data, model, fit=(), effects=effects, disc=disc, air=air,
                                  initial_thesis=initial_thesis, effect_start=eff_start, rtol=rtol,
                                  horizon=stage, coef_start=coef_start, priors=priors, sigma=sigma)
                    u, a, b, _, _ = _solve(pre, sigma, 40, 1.0, bar, robust=False)
                    nfev, njev = nfev + a, njev + b
                    initial_thesis = pre.unpack(u)[1]
                    if effects:
                        eff_start = _effect_values(pre, u)
                effect_start = eff_start
            for stage in long:  # continuation over the time horizon, coefficients and effects included
                part = fit_flights(data, model, fit=fit, effects=effects, initial_thesis=initial_thesis,
                                   effect_start=effect_start, disc=disc, air=air, noise_m=sigma, fit_ic=fit_ic,
                                   max_nfev=max_nfev, rtol=rtol, chi2_tol=chi2_tol, coef_start=coef_start,
                                   priors=priors, horizon=stage)
                nfev, njev = nfev + part.nfev, njev + part.njev
                initial_thesis, coef_start = part.initial_thesis, part.coefficients
                effect_start = {k: dict(v["params"]) for k, v in part.effects.items()}
        prob = Problem(data, model, fit=fit, effects=effects, disc=disc, air=air, initial_thesis=initial_thesis,
                       effect_start=effect_start, rtol=rtol, fit_ic=fit_ic, coef_start=coef_start, priors=priors,
                       sigma=sigma, horizon=horizon)
        u, a, b, success, message = _solve(prob, sigma, max_nfev, chi2_tol, bar)
        nfev, njev = nfev + a, njev + b
        s_fit = math.sqrt(float(np.sum(prob.data_residual(u) ** 2)) / max(prob.n_res - prob.n_u, 1))
        if len(prob.prior_c) and s_fit > 1.5 * sigma:
            # model error: the residual is s_fit, not the noise. Weighted by the noise, the prior would
            # count (s_fit / sigma)^2 times less than the posterior covariance (from s_fit) says it does;
            # refit once with the priors' rows scaled by s_fit, so the MAP estimate and its std agree
            prob = Problem(data, model, fit=fit, effects=effects, disc=disc, air=air,
                           initial_thesis=prob.unpack(u)[1], effect_start=_effect_values(prob, u), rtol=rtol,
                           fit_ic=fit_ic, coef_start={**(coef_start or {}), **_coef_values(prob, u)},
                           priors=priors, sigma=s_fit, horizon=horizon)
            u, a, b, success, message = _solve(prob, sigma, max_nfev, chi2_tol, bar)
            nfev, njev = nfev + a, njev + b
    finally:
        if bar is not None:
            bar.close()
    return _result(prob, u, nfev, njev, success, message, time.perf_counter() - t_start)


def horizons(data: FlightSet, horizon: float | None = None) -> tuple[float | None, ...]:
    """The growing time horizons of the staged start: 0.5 s, 1 s, then, for flights longer than 3.3 s,
    from 2 s up by a factor of 1.25 while below 0.95 x the longest flight (2, 2.5, 3.1, 3.9, 4.9 s for
    the 6 s drives), then the whole flight (or ``horizon``).

    The fine steps matter on the real drives: each stage starts from the last one's solution carried a
    little further. Doubling (2 s, then all 6 s) ended the joint fit at 79.8 mm and steps of 1.5 at
    71.7 mm, both at the evaluation cap; steps of 1.25 reach 59.7-63.0 mm (numpy 1.26 and 2.4.6, up to
    0.8 or 0.95 x the flight) for 1.3 x the time."""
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


def _coef_values(prob: Problem, u: np.ndarray) -> dict[str, float]:
    """Fitted coefficient values at u, as ``coef_start`` takes them."""
    g = prob.g_start + prob.g_typ * u[: prob.n_global]
    return {pname: float(g[k]) for k, (kind, pname, _) in enumerate(prob.g_label) if kind == "coef"}


def _effect_values(prob: Problem, u: np.ndarray) -> dict[str, dict[str, float]]:
    """Effect parameter values at u, as ``effect_start`` takes them."""
    g = prob.g_start + prob.g_typ * u[: prob.n_global]
    out: dict[str, dict[str, float]] = {}
    for k, (kind, pname, col) in enumerate(prob.g_label):
        if kind != "coef":
            out.setdefault(kind, {})[pname] = float(g[k] - prob.base[PARAM_INDEX[col]])
    return out


def _solve(prob: Problem, sigma: float, max_nfev: int, chi2_tol: float, bar, robust: bool = True) -> tuple:
    """Levenberg-Marquardt (MINPACK, plain least squares) to the minimum, then a robust polish:
    trust-region reflective with the Huber loss, ``f_scale`` = 3 sigma, so samples beyond 3 sigma
    count linearly. Both stop when chi^2 = SSR / sigma^2 changes by less than ``chi2_tol``.

    Gross outliers are removed before (:func:`.data.flag_outliers`); the Huber polish keeps the
    smaller ones from biasing the fit. Returns ``(u, nfev, njev, success, message)``.
    """
    u = np.zeros(prob.n_u)
    if prob.n_u == 0:
        return u, 0, 0, True, "nothing to fit"
    s2 = sigma ** 2
    counter = [0]

    def jac(x):
        counter[0] += 1
        if bar is not None:
            bar.update(1)
            bar.set_postfix(rms_mm=f"{1e3 * math.sqrt(3 * float(np.mean(prob.residual(x) ** 2))):.2f}")
        return prob.jacobian(x)

    ftol = min(max(chi2_tol / max(prob.n_res, 1), 1e-12), 1e-2)
    lo, hi = prob.u_bounds()
    sol = least_squares(prob.residual, u, jac=jac, method="lm", x_scale="jac", ftol=ftol, xtol=1e-10,
                        gtol=1e-12, max_nfev=max_nfev)
    u, nfev = sol.x, sol.nfev
    success = sol.status > 0
    message = str(sol.message)
    held = np.zeros(prob.n_u, dtype=bool)
    u_lm = u
    while True:  # each round holds at least one more parameter, so at most n_u rounds
        out = ((u < lo) | (u > hi)) & ~held
        if not np.any(out):
            break
        # Levenberg-Marquardt (unbounded, the fast path) left the physical bounds: hold the parameters
        # that left at their bounds (an active set) and run it again on the others, from its solution.
        # (A bounded trust-region reflective fit from there crawled: on the wind set it stopped 100 chi^2
        # above the minimum, "converged", with the wind 5 std off.)
        held |= out
        u = np.clip(u, lo, hi)
        free = ~held
        if not np.any(free):
            break
        base_u = u.copy()

        def full(v, base_u=base_u, free=free):
            w = base_u.copy()
            w[free] = v
            return w

        sol = least_squares(lambda v, full=full: prob.residual(full(v)), u[free],
                            jac=lambda v, full=full, free=free: jac(full(v))[:, free], method="lm", x_scale="jac",
                            ftol=ftol, xtol=1e-10, gtol=1e-12, max_nfev=max_nfev)
        u, nfev = full(sol.x), nfev + sol.nfev
        success = sol.status > 0
        message = str(sol.message)
    u = np.clip(u, lo, hi)  # the held parameters sit on their bounds; nothing leaves them
    if np.any(held):
        # the active set can hold a parameter that a later step would bring back inside (in a
        # continuation's short horizons it held the real drives' fit 15 x above its minimum), so the
        # bounded trust-region reflective fit from LM's solution moved inside is tried as well, and the
        # lower of the two kept: on the wind set the active set wins, on the shotshaper drives TRF
        inside = np.clip(u_lm, lo + 1e-3 * (hi - lo).clip(max=1.0), hi - 1e-3 * (hi - lo).clip(max=1.0))
        alt = least_squares(prob.residual, inside, jac=jac, method="trf", bounds=(lo, hi), x_scale="jac",
                            ftol=ftol, xtol=1e-10, gtol=1e-12, max_nfev=max_nfev)
        nfev += alt.nfev
        r_act = prob.residual(u)
        if float(alt.fun @ alt.fun) < float(r_act @ r_act):
            u, success, message = alt.x, alt.status > 0, str(alt.message)
            held = np.zeros(prob.n_u, dtype=bool)
    if not robust:
        return u, nfev, counter[0], success, message
    r = prob.residual(u)
    f_scale = 3.0 * sigma
    a = np.abs(r)
    hist = [float(np.sum(np.where(a <= f_scale, a * a, f_scale * (2.0 * a - f_scale)))) / s2]

    def callback(intermediate_result):
        hist.append(2.0 * float(intermediate_result.cost) / s2)
        if hist[-2] - hist[-1] < chi2_tol:
            raise StopIteration

    # the polish moves only what LM moved (the active set stays on its bounds)
    fr = ~held
    base_u = u.copy()

    def full(v):
        w = base_u.copy()
        w[fr] = v
        return w

    sol = least_squares(lambda v: prob.residual(full(v)), u[fr], jac=lambda v: jac(full(v))[:, fr], method="trf",
                        loss="huber", f_scale=f_scale, x_scale="jac", max_nfev=max(max_nfev - nfev, 5), xtol=1e-12,
                        ftol=1e-12, gtol=1e-12, callback=callback)
    sol.x = full(sol.x)
    nfev += sol.nfev
    # (unbounded: a bounded TRF scales its steps differently even far from the bounds; a polish that
    # left them is dropped)
    inside = bool(np.all(sol.x >= lo) and np.all(sol.x <= hi))
    if 2.0 * sol.cost / s2 <= hist[0] + 1e-9 and inside:
        u = sol.x
    # A robust polish that stops on a small change cannot vouch for a main fit that ran out of evaluations:
    # LM can crawl along a curved valley (wind against the initial conditions), where one step changes
    # chi^2 little. Such a fit stays "not converged".
    if not success:
        message = f"not converged: Levenberg-Marquardt reached max_nfev = {max_nfev}"
    elif sol.status == -2 or sol.status > 0:
        message = f"converged: chi^2 = SSR/sigma^2 changes by < {chi2_tol:g}"
    else:
        success = False
        message = f"not converged: the robust polish stopped ({sol.message})"
    return u, nfev, counter[0], success, message


def _result(prob: Problem, u: np.ndarray, nfev: int, njev: int, success: bool, message: str,
            wall: float) -> FitResult:
    r_all = prob.residual(u)
    J_all = prob.jacobian(u)
    n, k = prob.n_res, prob.n_u
    r, J = r_all[:n], J_all[:n]
    ssr = float(r @ r)
    cost = float(r_all @ r_all)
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
    effects: dict[str, dict[str, dict[str, float]]] = {}
    for kk, (kind, pname, col) in enumerate(prob.g_label):
        val = float(params[0, PARAM_INDEX[col]] - (prob.base[PARAM_INDEX[col]] if kind != "coef" else 0.0))
        sd = float(std_u[kk] * prob.g_typ[kk])
        if kind == "coef":
            cstd[pname] = sd
        else:
            e = effects.setdefault(kind, {"params": {}, "std": {}})
            e["params"][pname] = val + (prob.base[PARAM_INDEX[col]] if kind in ("wind", "shear") else 0.0)
            e["std"][pname] = sd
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
        rms_m=math.sqrt(ssr / max(sum(prob.m_used), 1)), ssr=ssr, n_residuals=n, n_parameters=k, nfev=nfev,
        njev=njev, success=success, message=message, wall_s=wall, sigma_m=math.sqrt(s2), jac=J, u=u, cost=cost,
        n_samples=sum(prob.m_used), prior_ratio=prior_ratio, at_bound=at_bound,
    )


# ----------------------------------------------------------------------------------------------
# starting values from the data alone


def guess_initial(data: FlightSet, model="hummel-long", *, disc: Disc | None = None, air: Air | None = None,
                  spin: float = 50.0, window_s: float = 0.25, height: float = 1.0) -> np.ndarray:
    """Starting initial conditions (N, 12 thesis state) from each flight's first samples.

    Position, velocity and acceleration come from a quadratic fit over the first ``window_s`` of
    observed samples. The aerodynamic force is ``m (a - g)``; its part perpendicular to the velocity is
    the lift, whose direction is the disc's lift axis e_L and whose size gives alpha through
    CL = CLo + CLa alpha (eq. 3.3); the disc's up-normal is then ``cos(alpha) e_L - sin(alpha) v/|v|``.
    Marker tracks give the normal directly. The wobble rates start at zero and the spin at ``spin``
    (rad/s, clockwise from above positive; centre-of-mass tracks do not show it directly). An axis
    not observed in the window (z of a top view) starts at ``height`` (z) or 0 (x, y), with no
    velocity or acceleration along it.
    """
    m = _linear(model)
    disc = disc or Disc()
    air = air or Air()
    out = np.zeros((data.n_flights, 12))
    outl = data.outliers if data.outliers else tuple(np.zeros(len(f.t), bool) for f in data.flights)
    for i, (f, o) in enumerate(zip(data.flights, outl, strict=True)):
        ok = f.observed & ~o
        t = f.t[ok]
        p = f.position[ok]
        sel = t <= t[0] + window_s
        if sel.sum() < 6:
            sel = np.arange(len(t)) < min(len(t), 8)
        pos0 = np.array([0.0, 0.0, height])  # an axis not seen at the start: height, no motion, level flight
        vel0, acc0 = np.zeros(3), np.zeros(3)
        for a in range(3):
            seen = sel & np.isfinite(p[:, a])
            if seen.sum() < 3:
                continue
            tt = t[seen] - t[0]
            deg = 2 if seen.sum() >= 6 else 1
            c, *_ = np.linalg.lstsq(np.vander(tt, deg + 1), p[seen, a], rcond=None)
            pos0[a], vel0[a] = c[-1], c[-2]
            acc0[a] = 2.0 * c[0] if deg == 2 else 0.0
        vrel = vel0 - np.asarray(air.wind)
        speed = float(np.linalg.norm(vrel))
        ev = vrel / max(speed, 1e-9)
        f_aero = acc0 - np.array([0.0, 0.0, -air.gravity])
        f_perp = f_aero - (f_aero @ ev) * ev
        up_perp = np.array([0.0, 0.0, 1.0]) - ev[2] * ev
        up_perp /= max(np.linalg.norm(up_perp), 1e-9)
        if f.normal is not None and np.any(np.isfinite(f.normal[ok][0])):
            n_up = f.normal[ok][0]
        else:
            if np.linalg.norm(f_perp) > 0.5 and f_perp @ up_perp > 0:
                e_l = f_perp / np.linalg.norm(f_perp)
                q_a = 0.5 * air.density * speed ** 2 * disc.area
                cl = disc.mass * np.linalg.norm(f_perp) / max(q_a, 1e-9)
                alpha = float(np.clip((cl - m.CLo) / m.CLa, math.radians(-5), math.radians(25)))
            else:
                e_l = up_perp
                alpha = math.radians(5.0)
            n_up = math.cos(alpha) * e_l - math.sin(alpha) * ev
        out[i] = _thesis_from(pos0, vel0, n_up, spin)
    return out


def _thesis_from(pos: np.ndarray, vel: np.ndarray, n_up: np.ndarray, spin: float) -> np.ndarray:
    """Thesis 12-state with the given public position, velocity, disc up-normal and spin; no wobble."""
    n = np.asarray(n_up, dtype=float)
    n = n / np.linalg.norm(n)
    # public (x, y, z) -> thesis (x, -y, -z); thesis c3 (down normal) = -n in thesis coordinates
    c3 = -n * np.array([1.0, -1.0, -1.0])
    theta = math.asin(float(np.clip(c3[0], -1.0, 1.0)))
    phi = math.atan2(-c3[1], c3[2])
    y13 = np.zeros(13)
    y13[0:3] = pos
    y13[3:6] = vel
    y13[6] = 1.0
    s = public_to_thesis(y13)
    s[6], s[7], s[8], s[9], s[10], s[11] = phi, theta, 0.0, 0.0, spin, 0.0
    return s
