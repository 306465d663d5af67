"""``FrisbeeThrow-v0``: choose the release of one throw; the flight core flies the disc.

The task (action -> release, release noise, episode draws, observations, the flight and its score)
lives in :class:`ThrowTask`, which works on batches. The native vector env (:mod:`frisbee_gym.envs.vector`)
calls it with a batch of ``num_envs``; the single env with one release, through the flight core's
single-flight path (:class:`~frisbee_gym.physics.Flyer`), which gives the same landing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from frisbee_gym.envs import FRISBEE_THROW_ID
from frisbee_gym.envs.info_keys import add_deprecated_aliases
from frisbee_gym.envs.targets import TargetSpec, check_pair
from frisbee_gym.physics import (
    FLIGHT_INTEGRATOR,
    METHOD_NAMES,
    MODEL_NAMES,
    AeroModel,
    Air,
    Disc,
    Flyer,
    release_states,
    simulate,
    simulate_batch,
)

ACTION_NAMES = ("speed", "spin", "pitch", "roll", "aoa")
"""The five release quantities, in the order of the action vector."""

ACTION_UNITS = ("m/s", "rad/s", "deg", "deg", "deg")

# The thesis's "common throw" (Sec. 2.4.3, Fig. 2-9): 14 m/s, 50 rad/s, pitch 11 deg, roll 0, alpha 5 deg.
COMMON_THROW = (14.0, 50.0, 11.0, 0.0, 5.0)
# Its downrange distance in the thesis (Sec. 2.4.3: "about 25 m" with the Potts & Crowther tables).
COMMON_THROW_RANGE_M = 25.0


@dataclass(frozen=True)
class ThrowTask:
    """The ``FrisbeeThrow`` task: it draws episodes, maps actions to releases, observes, flies and scores.

    Its fields are the keyword arguments of :class:`FrisbeeThrowEnv` and of the native vector env (see
    there for their meaning); their defaults are those of the envs.
    """

    reward: str = "distance"
    speed_range: tuple[float, float] = (5.0, 22.4)
    spin_range: tuple[float, float] = (10.0, 90.0)
    pitch_range: tuple[float, float] = (-10.0, 30.0)
    roll_range: tuple[float, float] = (-30.0, 30.0)
    aoa_range: tuple[float, float] = (-10.0, 20.0)
    release_height: float = 1.0
    target_x_range: tuple[float, float] = TargetSpec.x_range
    target_y_range: tuple[float, float] = TargetSpec.y_range
    hit_radius: float = TargetSpec.hit_radius
    hit_bonus: float = TargetSpec.hit_bonus
    miss_weight: float = TargetSpec.miss_weight
    wind: Any = None
    wind_speed_range: tuple[float, float] = (0.0, 5.0)
    release_noise: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)
    model: Any = "potts-crowther"
    disc: Disc | None = None
    air: Air | None = None
    t_end: float = 30.0
    method: str = FLIGHT_INTEGRATOR["method"]
    rtol: float | None = FLIGHT_INTEGRATOR["rtol"]
    atol: float | None = FLIGHT_INTEGRATOR["atol"]
    # derived, filled in __post_init__
    _lo: np.ndarray = field(init=False, repr=False, compare=False)
    _hi: np.ndarray = field(init=False, repr=False, compare=False)
    _fixed_wind: np.ndarray = field(init=False, repr=False, compare=False)
    _targets: TargetSpec = field(init=False, repr=False, compare=False)
    _flyer: Flyer | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.reward not in ("distance", "target"):
            raise ValueError(f"reward must be 'distance' or 'target', got {self.reward!r}")
        ranges = [
            check_pair(f"{n}_range", getattr(self, f"{n}_range"))
            for n in ("speed", "spin", "pitch", "roll", "aoa")
        ]
        if ranges[0][0] <= 0.0:
            raise ValueError(f"speed_range must be positive, got {self.speed_range!r}")
        for name in ("speed", "spin", "pitch", "roll", "aoa"):
            object.__setattr__(self, f"{name}_range", ranges[ACTION_NAMES.index(name)])
        targets = TargetSpec(x_range=self.target_x_range, y_range=self.target_y_range,
                             hit_radius=self.hit_radius, hit_bonus=self.hit_bonus, miss_weight=self.miss_weight)
        object.__setattr__(self, "_targets", targets)
        object.__setattr__(self, "target_x_range", targets.x_range)
        object.__setattr__(self, "target_y_range", targets.y_range)
        object.__setattr__(self, "wind_speed_range", check_pair("wind_speed_range", self.wind_speed_range))
        if self.wind_speed_range[0] < 0:
            raise ValueError(f"wind_speed_range must be >= 0, got {self.wind_speed_range!r}")
        for name in ("release_height", "t_end"):
            v = float(getattr(self, name))
            if not math.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be a finite positive number, got {getattr(self, name)!r}")
            object.__setattr__(self, name, v)
        for name in ("hit_radius", "hit_bonus", "miss_weight"):
            object.__setattr__(self, name, getattr(targets, name))
        if self.method not in METHOD_NAMES:
            raise ValueError(f"method must be one of {METHOD_NAMES}, got {self.method!r}")
        for name in ("rtol", "atol"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(
                    f"{name} must be None (the flight core's default) or a positive number, got {v!r}"
                )
        noise = np.asarray(self.release_noise, dtype=float)
        if noise.shape != (5,) or not np.all(np.isfinite(noise)) or np.any(noise < 0):
            raise ValueError(
                "release_noise must be 5 finite standard deviations >= 0 for "
                f"{ACTION_NAMES} in {ACTION_UNITS}, got {self.release_noise!r}"
            )
        object.__setattr__(self, "release_noise", tuple(float(v) for v in noise))
        if isinstance(self.model, str) and self.model not in MODEL_NAMES:
            raise ValueError(f"model must be one of {MODEL_NAMES} or an AeroModel, got {self.model!r}")
        if self.disc is not None and not isinstance(self.disc, Disc):
            raise TypeError(f"disc must be a frisbee_gym.physics.Disc, got {type(self.disc).__name__}")
        if self.air is not None and not isinstance(self.air, Air):
            raise TypeError(f"air must be a frisbee_gym.physics.Air, got {type(self.air).__name__}")
        wind = self.wind
        if wind is None and self.air is not None and np.any(np.asarray(self.air.wind, float) != 0):
            wind = tuple(float(w) for w in self.air.wind)  # the Air's own wind is a fixed wind
            object.__setattr__(self, "wind", wind)
        if wind is None or isinstance(wind, str):
            if wind not in (None, "random"):
                raise ValueError(f"wind must be None, 'random' or a (3,) velocity in m/s, got {wind!r}")
            fixed = np.zeros(3)
        else:
            fixed = np.asarray(wind, dtype=float)
            if fixed.shape != (3,) or not np.all(np.isfinite(fixed)):
                raise ValueError(
                    f"wind must be None, 'random' or a finite (3,) velocity in m/s, got {wind!r}"
                )
            object.__setattr__(self, "wind", tuple(float(w) for w in fixed))
        fixed.flags.writeable = False
        lo = np.array([r[0] for r in ranges])
        hi = np.array([r[1] for r in ranges])
        lo.flags.writeable = False
        hi.flags.writeable = False
        object.__setattr__(self, "_lo", lo)
        object.__setattr__(self, "_hi", hi)
        object.__setattr__(self, "_fixed_wind", fixed)
        flyer = None  # the single-flight path needs the flight core's own tolerances spelled out
        if self.rtol is not None and self.atol is not None:
            flyer = Flyer(model=self.model, disc=self.disc, air=self.air, method=self.method, rtol=self.rtol,
                          atol=self.atol, t_end=self.t_end)
        object.__setattr__(self, "_flyer", flyer)

    @property
    def targets(self) -> TargetSpec:
        """The target ranges and reward constants (shared with ``ArmThrow-v0``)."""
        return self._targets

    # ----------------------------------------------------------------- spaces
    @property
    def has_target(self) -> bool:
        return self.reward == "target"

    @property
    def has_wind(self) -> bool:
        return self.wind is not None

    @property
    def wind_scale(self) -> float:
        """The wind is observed in units of this speed (m/s), so that each component lies in [-1, 1]."""
        if self.wind == "random":
            return max(self.wind_speed_range[1], 1.0)
        return max(float(np.linalg.norm(self._fixed_wind)), 1.0)

    @property
    def obs_dim(self) -> int:
        return 1 + 2 * self.has_target + 3 * self.has_wind

    def observation_space(self) -> spaces.Box:
        low = [0.0] + [-1.0] * (self.obs_dim - 1)
        high = [max(10.0, self.release_height)] + [1.0] * (self.obs_dim - 1)
        return spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)

    @staticmethod
    def action_space() -> spaces.Box:
        return spaces.Box(-1.0, 1.0, (5,), dtype=np.float32)

    # ----------------------------------------------------------------- mapping
    def check_action(self, action: Any) -> np.ndarray:
        """One action (5,) as float64, clipped to the box; ValueError on NaN/inf or a wrong shape."""
        return self.check_actions(action)[0]

    def check_actions(self, actions: Any, n: int | None = None) -> np.ndarray:
        """(n, 5) float64 actions from anything array-like; ValueError on NaN/inf or a wrong shape.

        Finite actions outside [-1, 1] are clipped to the box (documented clip).
        """
        a = np.asarray(actions, dtype=np.float64)
        want = (5,) if n is None else (n, 5)
        if a.shape != want:
            raise ValueError(f"action must have shape {want} (speed, spin, pitch, roll, aoa), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite (no NaN/inf), got {actions!r}")
        return np.clip(a.reshape(-1, 5), -1.0, 1.0)

    def action_to_release(self, actions: np.ndarray) -> np.ndarray:
        """Map actions in [-1, 1]^5 linearly onto the ranges: (n, 5) physical release in ACTION_UNITS."""
        return self._lo + (np.asarray(actions, float) + 1.0) * 0.5 * (self._hi - self._lo)

    def release_to_action(self, release: Any) -> np.ndarray:
        """Inverse of :meth:`action_to_release`, clipped to the box (a range of zero width maps to 0)."""
        r = np.asarray(release, float)
        width = self._hi - self._lo
        safe = np.where(width > 0, width, 1.0)
        a = np.where(width > 0, 2.0 * (r - self._lo) / safe - 1.0, 0.0)
        return np.clip(a, -1.0, 1.0)

    def apply_noise(self, release: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Release plus ``z`` (standard normal, (n, 5)) times the noise std, clipped to the ranges."""
        return np.clip(release + z * np.asarray(self.release_noise), self._lo, self._hi)

    @property
    def noisy(self) -> bool:
        return any(s > 0 for s in self.release_noise)

    # ----------------------------------------------------------------- random draws (one env's rng)
    def draw_episode(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Draw one episode's target (2,) and wind (3,) from one env's generator, in this fixed order."""
        target = self._targets.draw(rng) if self.has_target else np.zeros(2)
        wind = np.array(self._fixed_wind)
        if self.wind == "random":
            u = rng.uniform(size=2)
            speed = self.wind_speed_range[0] + u[0] * (self.wind_speed_range[1] - self.wind_speed_range[0])
            heading = 2.0 * np.pi * u[1]
            wind = np.array([speed * np.cos(heading), speed * np.sin(heading), 0.0])
        return target, wind

    def draw_noise(self, rng: np.random.Generator) -> np.ndarray:
        """One throw's standard-normal release noise (5,), drawn only when some noise std is > 0."""
        return rng.standard_normal(5) if self.noisy else np.zeros(5)

    # ----------------------------------------------------------------- observation
    def observe(self, target: np.ndarray, wind: np.ndarray) -> np.ndarray:
        """(n, obs_dim) float32: release height (m), target scaled to [-1, 1], wind / wind_scale."""
        target = np.asarray(target, float).reshape(-1, 2)
        wind = np.asarray(wind, float).reshape(-1, 3)
        parts = [np.full((len(target), 1), self.release_height)]
        if self.has_target:
            parts.append(self._targets.observe(target))
        if self.has_wind:
            parts.append(wind / self.wind_scale)
        return np.concatenate(parts, axis=1).astype(np.float32)

    # ----------------------------------------------------------------- flight and reward
    def initial_states(self, release: np.ndarray) -> np.ndarray:
        r = np.asarray(release, float).reshape(-1, 5)
        return release_states(r[:, 0], r[:, 1], r[:, 2], r[:, 3], r[:, 4], height=self.release_height)

    def fly(self, release: np.ndarray, wind: np.ndarray) -> Any:
        """Fly a batch of physical releases (n, 5) in winds (n, 3) with one ``simulate_batch`` call."""
        return simulate_batch(
            self.initial_states(release),
            model=self.model,
            disc=self.disc,
            air=self.air,
            wind=np.asarray(wind, float).reshape(-1, 3),
            t_end=self.t_end,
            **self._tolerances(),
        )

    def _tolerances(self) -> dict[str, Any]:
        tol: dict[str, Any] = {k: v for k, v in (("rtol", self.rtol), ("atol", self.atol)) if v is not None}
        tol["method"] = self.method
        return tol

    def outcome(
        self, result: Any, release: np.ndarray, target: np.ndarray, wind: np.ndarray
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Rewards (n,) and info arrays (n,) of a flown batch; the ``reward_*`` parts sum to the reward."""
        release = np.asarray(release, float).reshape(-1, 5)
        target = np.asarray(target, float).reshape(-1, 2)
        wind = np.asarray(wind, float).reshape(-1, 3)
        landing = np.asarray(result.final_state[:, :3], float)  # where it landed, or was at t_end
        info: dict[str, np.ndarray] = {f"release_{n}": release[:, i] for i, n in enumerate(ACTION_NAMES)}
        info.update(
            range_m=landing[:, 0],
            lateral_m=landing[:, 1],
            flight_time_s=np.asarray(result.flight_time_s, float),
            peak_height=np.asarray(result.peak_height_m, float),
            landing_speed=np.asarray(result.landing_speed_m_s, float),
            landed=np.asarray(result.landed, bool),
            wind_x=wind[:, 0],
            wind_y=wind[:, 1],
            wind_z=wind[:, 2],
        )
        bad = ~(np.isfinite(landing[:, :2]).all(axis=1) & np.isfinite(info["flight_time_s"]))
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise RuntimeError(
                "the flight core returned a non-finite landing for the release "
                f"{dict(zip(ACTION_NAMES, release[i].tolist(), strict=True))} with wind {wind[i].tolist()}"
            )
        return self._score(info, target)

    def _score(self, info: dict[str, Any], target: np.ndarray) -> tuple[Any, dict[str, Any]]:
        """Add the target columns, the ``reward_*`` parts and the deprecated landing keys to ``info``; the
        reward is the parts' sum, in the order they are listed (scalars or arrays alike)."""
        if self.has_target:
            tx, ty = target[..., 0], target[..., 1]
            sc = self._targets.score(info["range_m"], info["lateral_m"], tx, ty)
            info.update(target_x=tx, target_y=ty, miss_distance=sc["miss_distance"], hit=sc["hit"])
            parts = {"reward_miss": sc["reward_miss"], "reward_hit": sc["reward_hit"]}
        else:
            parts = {"reward_distance": info["range_m"]}
        reward = 0.0
        for value in parts.values():
            reward = reward + value
        info.update(parts)
        return reward, add_deprecated_aliases(info)

    def fly_one(self, release: np.ndarray, target: np.ndarray, wind: np.ndarray) -> tuple[float, dict[str, Any]]:
        """One physical release (5,) flown in ``wind`` (3,) with the single-flight path and scored against
        ``target`` (2,): the reward and the info dict of :class:`FrisbeeThrowEnv` (Python scalars). The
        same numbers as :meth:`fly` and :meth:`outcome` on a batch of one."""
        if self._flyer is None:  # the flight core's tight defaults: the general path
            reward, info = self.outcome(self.fly(release[None], wind[None]), release[None], target[None],
                                        wind[None])
            return float(reward[0]), {k: _scalar(v[0]) for k, v in info.items()}
        r = release.tolist()
        w = wind.tolist()
        out = self._flyer.fly_release(*r, height=self.release_height, wind=w)
        if not (math.isfinite(out.range_m) and math.isfinite(out.lateral_m) and math.isfinite(out.flight_time_s)):
            raise RuntimeError(f"the flight core returned a non-finite landing for the release "
                               f"{dict(zip(ACTION_NAMES, r, strict=True))} with wind {w}")
        info: dict[str, Any] = {f"release_{n}": v for n, v in zip(ACTION_NAMES, r, strict=True)}
        info.update(range_m=out.range_m, lateral_m=out.lateral_m, flight_time_s=out.flight_time_s,
                    peak_height=out.peak_height_m, landing_speed=out.landing_speed_m_s, landed=out.landed,
                    wind_x=w[0], wind_y=w[1], wind_z=w[2])
        reward, info = self._score(info, target)
        if self.has_target:
            for k in ("target_x", "target_y", "miss_distance", "reward_miss", "reward_hit"):
                info[k] = float(info[k])
            info["hit"] = bool(info["hit"])
        return float(reward), info


def _scalar(v: Any) -> Any:
    v = np.asarray(v)
    return bool(v) if v.dtype == np.bool_ else float(v)


class FrisbeeThrowEnv(gym.Env[np.ndarray, np.ndarray]):
    r"""One throw of a flying disc: choose the release, the flight core flies it.

    ## Description
    The agent picks the release of a right-hand backhand throw: speed, spin, pitch, roll and angle of
    attack. The disc is released ``release_height`` above the ground, straight downrange (+x); the flight
    core (:func:`frisbee_gym.physics.simulate_batch`, Hummel 2003 with the Potts & Crowther tables by
    default) flies it until it lands. One step is one throw.

    Frame: x downrange, y to the left, z up, origin on the ground below the release point (the public
    frame of :mod:`frisbee_gym.physics`).

    ## Action Space
    ``Box(-1, 1, (5,), float32)``, mapped linearly onto the physical ranges (all kwargs):

    | Num | Action | default range | unit |
    |-----|--------|---------------|------|
    | 0 | release speed | 5 .. 22.4 (the thesis's thrower peaked at 22.4 m/s) | m/s |
    | 1 | spin, positive clockwise seen from above | 10 .. 90 | rad/s |
    | 2 | pitch, positive leading edge up | -10 .. 30 | deg |
    | 3 | roll, positive right edge down | -30 .. 30 | deg |
    | 4 | angle of attack (the velocity points pitch - aoa above horizontal) | -10 .. 20 | deg |

    Finite actions outside [-1, 1] are clipped to the box; an action with NaN/inf or of another shape
    raises ``ValueError``. With ``release_noise`` the physical release gets Gaussian noise (clipped to
    the ranges); ``info["release_*"]`` is the release actually flown.

    ## Observation Space
    ``Box(float32)`` of length 1, 3, 4 or 6:

    | Num | Observation | present | scale |
    |-----|-------------|---------|-------|
    | 0 | release height | always | m |
    | 1, 2 | target (x, y) | ``reward="target"`` | ``target_x_range``, ``target_y_range`` mapped to [-1, 1] |
    | last 3 | wind (x, y, z) | ``wind`` is not None | m/s divided by ``wind_scale`` (see below) |

    ``wind_scale`` is ``wind_speed_range[1]`` for a random wind, the fixed wind's speed otherwise, at
    least 1 m/s.

    ## Rewards
    * ``reward="distance"``: ``reward_distance`` = the downrange distance x at landing, in m.
    * ``reward="target"``: ``reward_miss = -miss_weight * miss`` (miss = horizontal distance of the landing
      point from the target, m) plus ``reward_hit = hit_bonus`` when ``miss <= hit_radius``;
      ``info["hit"]`` says which.

    The parts are in ``info`` and sum exactly to the reward (a Python float).

    ## Starting State
    ``reset`` draws, from the env's ``np_random`` and in this order: the target (uniform in
    ``target_x_range`` x ``target_y_range``, target mode only), then, with ``wind="random"``, a horizontal
    wind of speed uniform in ``wind_speed_range`` and heading uniform in [0, 2 pi).

    ## Episode End
    Every episode is one throw: ``terminated=True`` after the first step, never ``truncated``.

    ## Info
    ``release_speed/spin/pitch/roll/aoa`` (flown), ``range_m`` (x at landing), ``lateral_m`` (y at landing),
    ``flight_time_s``,
    ``peak_height`` (m), ``landing_speed`` (m/s), ``landed`` (False if ``t_end`` came first), ``wind_x/y/z``,
    the ``reward_*`` parts, and in target mode ``target_x``, ``target_y``, ``miss_distance``, ``hit``.
    Deprecated, for one release: ``landing_x``, ``landing_y``, ``flight_time``, the same values as
    ``range_m``, ``lateral_m``, ``flight_time_s`` (:data:`frisbee_gym.envs.info_keys.DEPRECATED_INFO_KEYS`).

    ## Arguments
    ``gym.make("FrisbeeThrow-v0", reward="distance", ...)`` with:

    * ``render_mode``: None, ``"rgb_array"`` (side and top view of the last flight) or ``"human"``.
    * ``reward``: ``"distance"`` or ``"target"``.
    * ``speed_range``, ``spin_range``, ``pitch_range``, ``roll_range``, ``aoa_range``: (low, high) of each
      action.
    * ``release_height``: m above the ground (1.0, the thesis's App. A).
    * ``target_x_range`` (15, 45) m, ``target_y_range`` (-8, 8) m, ``hit_radius`` 2 m, ``hit_bonus`` 10,
      ``miss_weight`` 1 per m.
    * ``wind``: None, a fixed (3,) wind velocity in m/s (the velocity the air moves with), or ``"random"``;
      ``wind_speed_range`` (0, 5) m/s for the random wind. An ``air`` with a non-zero wind counts as a
      fixed wind.
    * ``release_noise``: 5 standard deviations (m/s, rad/s, deg, deg, deg), default all 0.
    * ``model``: a name in ``frisbee_gym.physics.MODEL_NAMES`` or an ``AeroModel``; ``disc``, ``air``: physics
      values (defaults of the flight core); ``t_end``: longest flight simulated, s.
    * ``method`` ("ark3"), ``rtol`` (3e-3), ``atol`` (3e-4): the integrator and tolerances passed to
      ``simulate_batch``. Over 4,000 uniformly random actions the default lands within 0.6 mm of the
      converged solution at the median, 2 cm at the 99th percentile and 7.5 cm at worst (docs/envs.md),
      noise far below anything a policy can exploit, at ~175 evaluations a throw. ``rtol=None`` /
      ``atol=None`` take the flight core's tight defaults; ``method="dp5"`` the explicit integrator.

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        reward: str = ThrowTask.reward,
        speed_range: tuple[float, float] = ThrowTask.speed_range,
        spin_range: tuple[float, float] = ThrowTask.spin_range,
        pitch_range: tuple[float, float] = ThrowTask.pitch_range,
        roll_range: tuple[float, float] = ThrowTask.roll_range,
        aoa_range: tuple[float, float] = ThrowTask.aoa_range,
        release_height: float = ThrowTask.release_height,
        target_x_range: tuple[float, float] = ThrowTask.target_x_range,
        target_y_range: tuple[float, float] = ThrowTask.target_y_range,
        hit_radius: float = ThrowTask.hit_radius,
        hit_bonus: float = ThrowTask.hit_bonus,
        miss_weight: float = ThrowTask.miss_weight,
        wind: str | tuple[float, float, float] | None = ThrowTask.wind,
        wind_speed_range: tuple[float, float] = ThrowTask.wind_speed_range,
        release_noise: tuple[float, float, float, float, float] = ThrowTask.release_noise,
        model: str | AeroModel = ThrowTask.model,
        disc: Disc | None = ThrowTask.disc,
        air: Air | None = ThrowTask.air,
        t_end: float = ThrowTask.t_end,
        method: str = ThrowTask.method,
        rtol: float | None = ThrowTask.rtol,
        atol: float | None = ThrowTask.atol,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.task = ThrowTask(
            reward=reward, speed_range=speed_range, spin_range=spin_range, pitch_range=pitch_range,
            roll_range=roll_range, aoa_range=aoa_range, release_height=release_height,
            target_x_range=target_x_range, target_y_range=target_y_range, hit_radius=hit_radius,
            hit_bonus=hit_bonus, miss_weight=miss_weight, wind=wind, wind_speed_range=wind_speed_range,
            release_noise=release_noise, model=model, disc=disc, air=air, t_end=t_end, method=method,
            rtol=rtol, atol=atol,
        )
        self.action_space = self.task.action_space()
        self.observation_space = self.task.observation_space()
        self._target = np.zeros(2)
        self._wind = np.zeros(3)
        self._obs = self.task.observe(self._target, self._wind)[0]
        self._last: dict[str, Any] | None = None
        self._fig: Any = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        task = self.task
        info: dict[str, Any] = {}
        if task.has_target or task.has_wind:  # otherwise the episode draws nothing and observes a constant
            self._target, self._wind = task.draw_episode(self.np_random)
            self._obs = task.observe(self._target, self._wind)[0]
            if task.has_target:
                info.update(target_x=float(self._target[0]), target_y=float(self._target[1]))
            if task.has_wind:
                info.update(wind_x=float(self._wind[0]), wind_y=float(self._wind[1]), wind_z=float(self._wind[2]))
        self._last = None
        return self._obs.copy(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        task = self.task
        release = task.action_to_release(task.check_action(action))
        if task.noisy:
            release = task.apply_noise(release, task.draw_noise(self.np_random))
        reward, info = task.fly_one(release, self._target, self._wind)
        self._last = dict(release=release, wind=self._wind.copy(), target=self._target.copy(), info=info)
        if self.render_mode == "human":
            self.render()
        # float(sum of the float parts, in order) equals the reward exactly
        return self._obs.copy(), reward, True, False, info

    # ----------------------------------------------------------------- rendering
    def _trajectory(self) -> np.ndarray:
        assert self._last is not None
        from frisbee_gym.physics import Air as _Air

        base = self.task.air if self.task.air is not None else _Air()
        air = _Air(density=base.density, wind=tuple(self._last["wind"]), gravity=base.gravity)
        state = self.task.initial_states(self._last["release"][None])[0]
        flight = simulate(
            state,
            model=self.task.model,
            disc=self.task.disc,
            air=air,
            t_end=self.task.t_end,
            **self.task._tolerances(),
        )
        return np.asarray(flight.position, float)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                "You can specify the render_mode at initialization, "
                'e.g. gym.make("FrisbeeThrow-v0", render_mode="rgb_array")'
            )
            return None
        from frisbee_gym.viz import flight_rgb, show_rgb

        tracks = [] if self._last is None else [self._trajectory()]
        target = self._target if self.task.has_target else None
        title = FRISBEE_THROW_ID
        if self._last is not None:
            i = self._last["info"]
            title += f": {i['range_m']:.1f} m downrange, {i['flight_time_s']:.2f} s"
        frame = flight_rgb(
            tracks,
            target=target,
            hit_radius=self.task.hit_radius if target is not None else None,
            wind=self._wind if self.task.has_wind else None,
            title=title,
        )
        if self.render_mode == "human":
            self._fig = show_rgb(frame, self._fig)
            return None
        return frame

    def close(self) -> None:
        if self._fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self._fig)
            self._fig = None
