"""The joint least-squares problem of Hummel (2003) Ch. 3: residuals and a batched Jacobian.

Unknowns (Sec. 3.3.3): the chosen subset of the 10 coefficients (:mod:`.params`), the parameters of any
added effects (:mod:`.effects`), and each flight's initial conditions in the thesis's 12-state at its
first observed sample. The spin angle gamma cannot be seen from centre-of-mass positions of an
axisymmetric disc and is held fixed, so each flight contributes 11 unknowns.

Residuals are model minus measured positions (as the data's camera, if any, saw them) at every observed,
non-outlier sample of every flight, in scaled variables ``u = (p - p_start) / typical``, then one row
per prior. The Jacobian is forward differences from **one** batched simulation: every perturbed flight
(each global parameter for all flights, each initial condition for its own flight) flies in a single
:func:`frisbee_gym.physics.simulate_batch` call, where the thesis ran 10 + 12n simulations.
"""

from __future__ import annotations

import numpy as np

from frisbee_gym.physics import PARAM_INDEX, Air, Disc, get_model, param_matrix, simulate_batch, thesis_to_public

from .data import FlightSet
from .effects import Effect
from .params import COEFF_BOUNDS, COEFF_TYPICAL, FD_STEP, IC_BOUNDS, IC_FREE, IC_TYPICAL
from .priors import RELEASE_KEYS, Priors


class Problem:
    """Residuals and batched finite-difference Jacobian of the joint fit (one object per fit)."""

    def __init__(self, data: FlightSet, model, *, fit: tuple[str, ...], effects: tuple[Effect, ...] = (),
                 disc: Disc | None = None, air: Air | None = None, initial_thesis: np.ndarray,
                 effect_start: dict[str, dict[str, float]] | None = None, rtol: float = 1e-9,
                 atol: float | None = None, fit_ic: bool = True, horizon: float | None = None,
                 coef_start: dict[str, float] | None = None, priors: Priors | None = None,
                 sigma: float = 1.0):
        self.data = data
        self.model = linear_model(model)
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

    def coefficient_values(self, u: np.ndarray) -> dict[str, float]:
        """Fitted coefficient values at u, as ``coef_start`` takes them."""
        g = self.g_start + self.g_typ * u[: self.n_global]
        return {pname: float(g[k]) for k, (kind, pname, _) in enumerate(self.g_label) if kind == "coef"}

    def effect_values(self, u: np.ndarray) -> dict[str, dict[str, float]]:
        """Effect parameter values at u, as ``effect_start`` takes them."""
        g = self.g_start + self.g_typ * u[: self.n_global]
        out: dict[str, dict[str, float]] = {}
        for k, (kind, pname, col) in enumerate(self.g_label):
            if kind != "coef":
                out.setdefault(kind, {})[pname] = float(g[k] - self.base[PARAM_INDEX[col]])
        return out

    def _fly(self, params: np.ndarray, s12: np.ndarray, rows: np.ndarray) -> np.ndarray:
        y0 = thesis_to_public(s12)
        res = simulate_batch(y0, model=self.model, params=params, t_eval=self.teval[rows], t_end=self.t_end,
                             ground=False,
                             rtol=self.rtol, atol=self.atol)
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


def linear_model(model):
    """The preset or model in the linear form the estimator fits (a ``table`` model: its Table 3-2 fit)."""
    m = get_model(model) if isinstance(model, str) else model
    return m.replace(kind="linear") if m.kind != "linear" else m

