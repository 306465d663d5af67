"""Native batched ``ArmThrow-v0``: all sub-envs' control steps in one compiled call.

:class:`ArmThrowVectorEnv` is a ``gymnasium.vector.VectorEnv`` (what
``gym.make_vec("frisbee_gym:ArmThrow-v0", num_envs=N)`` returns). Each control step of every sub-env that
neither releases nor resets runs in one call of :func:`frisbee_gym.arm.step.control_steps` (numba, the
sub-envs spread over the cores), which calls the single env's own compiled step for each; the releases
(and, with shaping, the potentials) are flown together in one :func:`frisbee_gym.physics.simulate_batch`
call, which lands each disc where the single env's flight does, to the last bit. The constants come
from one template :class:`~frisbee_gym.envs.arm_throw.ArmThrowEnv` built from the same keyword
arguments (:class:`~frisbee_gym.envs.arm_task.ArmTask`), and each sub-env keeps its own generator, seeded
like ``SyncVectorEnv`` seeds its sub-envs (``seed + i``) and drawn in the single env's order, so ``N``
sub-envs give the episodes of ``N`` single envs with the same seeds, bit for bit
(``tests/test_arm_vector.py``).

Autoreset: ``NEXT_STEP`` (Gymnasium's default, what RLlib expects) or ``SAME_STEP`` (the finished
episode's observation and info go into ``info["final_obs"]`` and ``info["final_info"]``; what the SB3
adapter ``agents.sb3.ArmThrowSB3VecEnv`` uses). ``info`` holds arrays, with Gymnasium's ``_key`` masks:
every step's reward parts, ``t``, ``work``; the release keys for the sub-envs that released; ``failure``
(a code, :data:`FAILURE_NAMES`) for those that failed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from frisbee_gym.arm.params import IA_DISC, ID_DISC, MASS_DISC
from frisbee_gym.arm.release import N_SUMMARY
from frisbee_gym.arm.step import (
    FAIL_NONE,
    OBS_ACT,
    P_TAIL,
    control_steps,
    control_steps_parallel,
    observe_many,
    release_many,
    start_energy_many,
)
from frisbee_gym.envs.arm_throw import (
    _FAILURES,
    _POTENTIAL_HIGH,
    _POTENTIAL_SCALE,
    _RELEASE_KEYS,
    FAIL_T_MAX,
    ArmThrowEnv,
)
from frisbee_gym.envs.frisbee_throw import FLIGHT_INTEGRATOR
from frisbee_gym.envs.info_keys import add_deprecated_aliases
from frisbee_gym.envs.vector import _mode, _with_masks, sub_env_rng
from frisbee_gym.physics import simulate_batch

#: the ``failure`` codes in the vector env's info: the single env's failures, then the release's
FAIL_RELEASE_NONFINITE = 5
FAIL_RELEASE_GROUND = 6
FAIL_ALPHA = 7
FAIL_NO_LANDING = 8
FAILURE_NAMES = {**_FAILURES, FAIL_RELEASE_NONFINITE: "release: the hand state is not finite",
                 FAIL_RELEASE_GROUND: "release: below the ground", FAIL_ALPHA: "release: alpha outside the range",
                 FAIL_NO_LANDING: "release: the flight did not land"}


class ArmThrowVectorEnv(VectorEnv):
    """``num_envs`` copies of ``ArmThrow-v0`` stepped as one batch.

    Args:
        num_envs: number of sub-environments.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default) or ``SAME_STEP`` (or their string values).
        parallel: spread the sub-envs' control steps and flights over the cores (numba prange). Off by
            default: on the shared 2-core host a parallel region waits for its slowest thread, and the
            serial calls were faster (docs/benchmarks.md); the numbers are the same either way.
        render_mode: only None (render a single ``ArmThrow-v0`` env to look at a throw).
        **kwargs: the ``ArmThrowEnv`` keyword arguments.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, *, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 render_mode: str | None = None, parallel: bool = False, **kwargs: Any) -> None:
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(f"ArmThrowVectorEnv does not render; render a single ArmThrow-v0 env instead "
                             f"(got render_mode={render_mode!r})")
        kwargs.pop("max_episode_steps", None)  # make_vec may forward it; t_max bounds the episode
        self.autoreset_mode = _mode(autoreset_mode)
        if self.autoreset_mode == AutoresetMode.DISABLED:
            raise ValueError("ArmThrowVectorEnv supports autoreset_mode NEXT_STEP and SAME_STEP")
        self.num_envs = n = int(num_envs)
        self.parallel = bool(parallel)
        self._kernel = control_steps_parallel if self.parallel else control_steps
        self.env = ArmThrowEnv(**kwargs)  # the template: constants, spaces, the hand-crafted law
        self.task = self.env.task
        self.render_mode = None
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        self.single_action_space = self.env.action_space
        self.single_observation_space = self.env.observation_space
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        e = self.env
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._Y = np.zeros((n, 13))
        self._ACT = np.zeros((n, 12))
        self._A = np.zeros((n, 7))
        self._T = np.full(n, e.t0)
        self._steps = np.zeros(n, dtype=np.int64)
        self._targets = np.zeros((n, 2))
        self._PAR = np.repeat(e._par[None, :], n, axis=0)
        self._OBS = np.zeros((n, e._obs_full.size), dtype=np.float32)
        self._phi = np.zeros(n)
        self._frac_prev = np.zeros((n, 6))
        self._started = np.zeros(n, dtype=bool)
        self._autoreset = np.zeros(n, dtype=bool)
        self._keys = e.reward_keys()

    # ----------------------------------------------------------------- helpers
    def _rng(self, i: int) -> np.random.Generator:
        return sub_env_rng(self._rngs, i)

    def _reset_envs(self, idx: np.ndarray) -> None:
        """New episodes for the sub-envs ``idx``: the single env's draws, in its order, from each generator."""
        e = self.env
        p = e.torso
        target = e.reward_mode == "target"
        draws = np.empty((len(idx), 12))
        for k, i in enumerate(idx.tolist()):
            rng = self._rng(i)
            draws[k] = rng.random(12)
            if target:
                self._targets[i] = e._targets.draw(rng)
                self._PAR[i, P_TAIL:P_TAIL + 2] = e._targets.observe(self._targets[i])
        # the single env's start, element by element the same operations, for all of them at once
        self._Y[idx, :12] = e._start_mid + (e._start_low + e._start_span * draws)
        self._Y[idx, 12] = 0.0
        self._ACT[idx] = e._actv0
        self._T[idx] = e.t0
        self._steps[idx] = 0
        self._phi[idx] = 0.0
        self._frac_prev[idx] = 0.0
        observe_many(idx, self._Y, self._T, self._PAR, e._dp, p.x, p.c, p.n, self._OBS)
        start_energy_many(idx, self._Y, self._T, e._dp, p.x, p.c, p.n, self._PAR)
        if e.muscle:
            self._OBS[idx, OBS_ACT:OBS_ACT + 12] = e._actv0
        if e.observe_potential:
            self._OBS[idx, -1] = 0.0
        self._started[idx] = True
        self._autoreset[idx] = False

    def _release(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Release sub-envs ``idx`` now and fly them together: failure codes, release summaries (len(idx),
        N_SUMMARY) and landings (len(idx), 3: range, lateral, flight time; NaN where none)."""
        e = self.env
        p = e.torso
        cs, ss = e._stance_cs
        raw = np.zeros(len(idx), dtype=np.int64)
        Y13 = np.zeros((len(idx), 13))
        S = np.full((len(idx), N_SUMMARY), np.nan)
        release_many(idx, self._Y, self._T, e._dp, p.x, p.c, p.n, e._grip, cs, ss, MASS_DISC, IA_DISC, ID_DISC,
                     e._r_gc, e._brake, Y13, S, raw)
        codes = np.where(raw == 1, FAIL_RELEASE_NONFINITE, np.where(raw == 2, FAIL_RELEASE_GROUND, FAIL_NONE))
        if e.release_alpha_range is not None:
            lo, hi = e.release_alpha_range
            codes[(raw == 0) & ~((lo <= S[:, 5]) & (S[:, 5] <= hi))] = FAIL_ALPHA
        land = np.full((len(idx), 3), np.nan)  # range, lateral, flight time
        ok = codes == FAIL_NONE
        if ok.any():
            res = simulate_batch(Y13[ok], model=e.model, t_end=e.flight_t_end, parallel=self.parallel,
                                 **FLIGHT_INTEGRATOR)
            xy = res.final_state[:, :2]
            good = res.landed & ~res.failed & np.isfinite(xy).all(axis=1)
            sub = np.flatnonzero(ok)
            codes[sub[~good]] = FAIL_NO_LANDING
            land[sub, 0], land[sub, 1], land[sub, 2] = xy[:, 0], xy[:, 1], res.flight_time_s
        return codes, S, land

    def _flight_value(self, idx: np.ndarray, codes: np.ndarray, land: np.ndarray) -> dict[str, np.ndarray]:
        """The release's reward parts (len(idx),) by name, as the single env's ``_flight_parts`` writes them."""
        e = self.env
        fail = codes != FAIL_NONE
        parts = {"reward_fail": np.where(fail, -e.fail_penalty, 0.0)}
        if e.reward_mode == "target":
            t = self._targets[idx]
            sc = e._targets.score(land[:, 0], land[:, 1], t[:, 0], t[:, 1])
            parts["reward_miss"] = np.where(fail, 0.0, sc["reward_miss"])
            parts["reward_hit"] = np.where(fail, 0.0, sc["reward_hit"])
        else:
            parts["reward_distance"] = np.where(fail, 0.0, land[:, 0])
        return parts

    def _value(self, parts: dict[str, np.ndarray], codes: np.ndarray) -> np.ndarray:
        """A release's value (the potential): its flight parts' sum, or ``-fail_penalty``."""
        if self.env.reward_mode == "target":
            v = parts["reward_miss"] + parts["reward_hit"]
        else:
            v = parts["reward_distance"]
        return np.where(codes != FAIL_NONE, -self.env.fail_penalty, v)

    def _actions(self, a: np.ndarray, idx: np.ndarray) -> None:
        """The applied actions of the control steps ``idx`` into ``_A`` (the residual law in residual mode)."""
        e = self.env
        self._A[idx] = a[idx]
        if e.action_mode != "residual":
            return
        x = np.nan_to_num(a[idx, :6], nan=0.0)
        x = np.clip(x, -1.0, 1.0)
        for k, i in enumerate(idx.tolist()):
            base = e.law_action_at(self._T[i], self._Y[i, :6], self._Y[i, 6:12], self._ACT[i])
            self._A[i, :6] = np.minimum(np.maximum(base + e.residual_fraction * x[k], -1.0), 1.0)

    # ----------------------------------------------------------------- API
    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"If seeds are passed as a list the length must match num_envs={n} "
                                 f"but got length={len(seeds)}.")
        mask = np.ones(n, dtype=bool)
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) with at least one "
                                 "True value")
        idx = np.flatnonzero(mask)
        for i in idx.tolist():
            if seeds[i] is not None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
        self._reset_envs(idx)
        info: dict[str, Any] = _with_masks({"t": self._T.copy()}, mask)
        return self._OBS.copy(), info

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        n = self.num_envs
        e = self.env
        if not self._started.all():
            raise RuntimeError("call reset() before step() (some sub-envs were never reset)")
        a = np.asarray(actions, dtype=float)
        if a.shape != (n, 7):
            raise ValueError(f"actions must have shape ({n}, 7), got {a.shape}")
        to_reset = self._autoreset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP else np.zeros(n, bool)
        active = ~to_reset
        rel = a[:, 6].copy()
        if e.action_mode == "residual":
            rel += np.where(self._T >= -1e-9, e.residual_release_bias, -e.residual_release_bias)
        release = active & (rel > 0.0)  # NaN -> no release, as in the single env
        ctrl = active & ~release
        rewards = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        parts = {k: np.zeros(n) for k in self._keys}
        codes = np.zeros(n, dtype=np.int64)
        cols: dict[str, np.ndarray] = {}
        # releases first: they use the state as it is (the step's actions are unused)
        ridx = np.flatnonzero(release)
        rinfo: dict[str, np.ndarray] = {}
        if ridx.size:
            rcodes, S, land = self._release(ridx)
            for k, v in self._flight_value(ridx, rcodes, land).items():
                parts[k][ridx] = v
            if e.shaping:
                parts["reward_shaping"][ridx] = -self._phi[ridx]
            codes[ridx] = rcodes
            ok = rcodes == FAIL_NONE
            full = np.full(n, np.nan)
            for j, key in enumerate(_RELEASE_KEYS):
                col = full.copy()
                col[ridx] = np.where(ok, S[:, j], np.nan)
                rinfo[key] = col
            for j, key in enumerate(("range_m", "lateral_m", "flight_time_s")):
                col = full.copy()
                col[ridx] = land[:, j]
                rinfo[key] = col
            add_deprecated_aliases(rinfo)
            rinfo["release_t"] = np.where(release, self._T, np.nan)
            if e.reward_mode == "target":
                t = self._targets
                sc = e._targets.score(rinfo["range_m"], rinfo["lateral_m"], t[:, 0], t[:, 1])
                rinfo.update(target_x=t[:, 0].copy(), target_y=t[:, 1].copy(), miss_distance=sc["miss_distance"],
                             hit=np.asarray(sc["hit"]))
            self._phi[ridx] = 0.0
            if e.observe_potential:
                self._OBS[ridx, -1] = 0.0
            terminated[ridx] = True
        # control steps: one compiled call for all of them
        cidx = np.flatnonzero(ctrl)
        if cidx.size:
            self._actions(a, cidx)
            t_old = self._T.copy()
            self._steps[cidx] += 1
            self._T[cidx] = e.t0 + self._steps[cidx] * e.dt
            r_eff, r_lim, code, power = (np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros(n))
            torso = np.zeros(n)
            p = e.torso
            self._kernel(cidx, self._A, self._Y, self._ACT, t_old, self._T, e.n_substeps, self._PAR, e._dp, p.x,
                          p.c, p.n, self._OBS, r_eff, r_lim, code, power, torso)
            code[cidx] = np.where((code[cidx] == FAIL_NONE) & (self._steps[cidx] >= e.max_steps), FAIL_T_MAX,
                                  code[cidx])
            parts["reward_effort"][cidx] = r_eff[cidx]
            parts["reward_limits"][cidx] = r_lim[cidx]
            if e.torque_rate_weight > 0.0:
                f = np.clip(self._A[cidx, :6], -1.0, 1.0)
                f[np.isnan(f)] = 0.0
                first = self._steps[cidx] == 1
                term_ = -e.torque_rate_weight * np.abs(f - self._frac_prev[cidx]).sum(axis=1)
                parts["reward_torque_rate"][cidx] = np.where(first, 0.0, term_)
                self._frac_prev[cidx] = f
            failed = code[cidx] != FAIL_NONE
            parts["reward_fail"][cidx] = np.where(failed, -e.fail_penalty, 0.0)
            codes[cidx] = code[cidx]
            if e.shaping or e.observe_potential:
                phi_new = np.zeros(len(cidx))
                live = cidx[~failed]
                if live.size:
                    pc_, _, pl = self._release(live)
                    phi_new[~failed] = self._value(self._flight_value(live, pc_, pl), pc_)
                if e.shaping:
                    parts["reward_shaping"][cidx] = e.shaping_gamma * phi_new - self._phi[cidx]
                self._phi[cidx] = phi_new
                if e.observe_potential:
                    self._OBS[cidx, -1] = np.minimum(np.maximum(phi_new / _POTENTIAL_SCALE, -_POTENTIAL_HIGH),
                                                     _POTENTIAL_HIGH)
            cols["work"] = self._Y[:, 12].copy()
            cols["joint_power"] = power
            cols["torso_work"] = torso
            terminated[cidx] = failed
        for v in parts.values():  # the single env's order: the reward is its parts' sum, left to right
            rewards = rewards + v
        truncated = np.zeros(n, dtype=bool)
        stepped = active
        info = _with_masks({**parts, "t": self._T.copy(), "work": self._Y[:, 12].copy()}, stepped)
        if "joint_power" in cols:
            info.update(_with_masks({"joint_power": cols["joint_power"], "torso_work": cols["torso_work"]}, ctrl))
        if rinfo:
            info.update(_with_masks(rinfo, release))
            info.update(_with_masks({"released": release.copy()}, release))
        fail_mask = codes != FAIL_NONE
        if fail_mask.any():
            info.update(_with_masks({"failure": codes}, fail_mask))
        if to_reset.any():
            self._reset_envs(np.flatnonzero(to_reset))
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            done = np.flatnonzero(terminated)
            if done.size:
                info = {"final_obs": self._OBS.copy(), "_final_obs": terminated.copy(), "final_info": info,
                        "_final_info": terminated.copy()}
                self._reset_envs(done)
        else:
            self._autoreset = terminated.copy()
        return self._OBS.copy(), rewards, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        pass
