"""ArmThrow-v0's options: target mode, potential-based shaping, the observed potential, the
residual-torque action mode; each passes both env checkers and is deterministic."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from agents.arm import ArmHandcrafted
from frisbee_gym.envs.arm_throw import ArmThrowEnv
from frisbee_gym.envs.info_keys import DEPRECATED_INFO_KEYS
from frisbee_gym.envs.targets import TargetSpec

OPTIONS = [
    dict(reward="target", target_x_range=(5.0, 12.0), target_y_range=(-2.0, 3.0)),
    dict(shaping=True),
    dict(shaping=True, observe_potential=True, reward="target"),
    dict(action_mode="residual", observe_potential=True),
    dict(action_mode="residual", torque_rate_weight=0.25),
]


def _run(env, actions, seed):
    obs, info0 = env.reset(seed=seed)
    out = [obs]
    rewards, infos = [], [info0]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        assert np.all(np.isfinite(obs)) and math.isfinite(r) and env.observation_space.contains(obs)
        assert sum(v for k, v in info.items() if k.startswith("reward_")) == r
        out.append(obs)
        rewards.append(r)
        infos.append(info)
        if term or trunc:
            break
    return out, rewards, infos


def _episode(env, policy, seed):
    """The info of the last step of one episode, each action ``policy(obs)``."""
    obs, _ = env.reset(seed=seed)
    while True:
        obs, _, term, trunc, info = env.step(policy(obs))
        if term or trunc:
            return info


def _handcrafted_episode(env, seed):
    hc = ArmHandcrafted(env)
    return _episode(env, lambda obs: hc.predict(obs)[0], seed)


@pytest.mark.parametrize("kw", OPTIONS, ids=lambda kw: ",".join(f"{k}" for k in kw))
def test_options_pass_both_checkers_and_repeat_with_the_seed(kw):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(ArmThrowEnv(**kw), skip_render_check=True)
        try:  # SB3 is the rl extra; a plain install checks with Gymnasium's checker alone
            from stable_baselines3.common.env_checker import check_env as sb3_check
        except ImportError:
            sb3_check = None
        if sb3_check is not None:
            sb3_check(ArmThrowEnv(**kw), warn=True)
    acts = np.random.default_rng(0).uniform(-0.5, 0.5, (40, 7))
    acts[:, 6] = -1.0
    acts[30, 6] = 1.0
    a = _run(ArmThrowEnv(**kw), acts, seed=3)
    b = _run(ArmThrowEnv(**kw), acts, seed=3)
    assert a[1] == b[1] and all(np.array_equal(x, y) for x, y in zip(a[0], b[0], strict=True))


def test_target_observation_follows_the_configured_ranges():
    env = ArmThrowEnv(reward="target", target_x_range=(50.0, 80.0), target_y_range=(10.0, 20.0))
    spec = TargetSpec(x_range=(50.0, 80.0), y_range=(10.0, 20.0))
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        g = np.random.Generator(np.random.PCG64(seed))  # the env's np_random: the start state's 12 draws,
        g.random(12)  # then the target's two
        tx, ty = spec.draw(g)
        assert obs[26] == pytest.approx(2 * (tx - 50.0) / 30.0 - 1, abs=1e-6)
        assert obs[27] == pytest.approx(2 * (ty - 10.0) / 10.0 - 1, abs=1e-6)
        assert -1 <= obs[26] <= 1 and -1 <= obs[27] <= 1
    with pytest.raises(ValueError, match="target_x_range"):
        ArmThrowEnv(reward="target", target_x_range=(30.0, 10.0))


def test_target_mode_reports_hits():
    env = ArmThrowEnv(reward="target", hit_radius=100.0)
    info = _handcrafted_episode(env, 0)
    assert info["hit"] is True and info["reward_hit"] == env.hit_bonus
    assert info["miss_distance"] == pytest.approx(math.hypot(info["range_m"] - info["target_x"],
                                                             info["lateral_m"] - info["target_y"]))
    for old, new in DEPRECATED_INFO_KEYS.items():  # one release of grace for the old landing keys
        assert info[old] == info[new]


@pytest.mark.parametrize("reward", ["distance", "target"])
def test_shaping_telescopes_to_the_plain_return(reward):
    """Ng et al. (1999) with gamma = 1: shaped return = plain return - Phi(s_0), on the same episode, and
    Phi(s_0) = 0 (observed or not); the release step's shaping cancels its own flight reward (Phi(s) is
    that very release's value)."""
    acts = np.random.default_rng(4).uniform(-0.1, 0.1, (30, 7))
    acts[:, 6] = -1.0
    acts[20, 6] = 1.0
    plain = _run(ArmThrowEnv(reward=reward), acts, seed=5)
    for observe in (False, True):
        shaped = _run(ArmThrowEnv(reward=reward, shaping=True, observe_potential=observe), acts, seed=5)
        assert len(shaped[1]) == 21 and shaped[2][-1]["released"] and "failure" not in shaped[2][-1]
        assert shaped[2][0]["potential"] == 0.0
        if observe:
            assert shaped[0][0][-1] == 0.0  # the reset observation's potential entry
        assert sum(shaped[1]) == pytest.approx(sum(plain[1]), abs=1e-9)
    last = shaped[2][-1]
    flight = sum(v for k, v in last.items() if k in ("reward_distance", "reward_miss", "reward_hit"))
    assert flight + last["reward_shaping"] == pytest.approx(0.0, abs=1e-12)
    # the potential observed one step before release is what the release paid
    assert shaped[2][-2]["potential"] == pytest.approx(flight, abs=1e-12)


def test_residual_mode_with_zero_residual_is_the_handcrafted_throw():
    info_h = _handcrafted_episode(ArmThrowEnv(), 2)
    env_r = ArmThrowEnv(action_mode="residual")
    info_r = _episode(env_r, lambda obs: np.zeros(7), 2)  # zero residual, release channel included
    assert info_r["release_t"] == pytest.approx(0.0, abs=1e-9)
    # the policy reads the float32 observation, the env its float64 state: equal to float32 rounding
    assert info_r["range_m"] == pytest.approx(info_h["range_m"], abs=1e-5)
    assert info_r["release_spin"] == pytest.approx(info_h["release_spin"], abs=1e-5)


def test_torque_rate_penalty_is_the_total_variation_of_the_applied_fractions():
    """Off by default; on, each control step pays -w sum |f - f_prev| of the torque fractions it applies
    (clipped, NaN -> 0), nothing at the first step and nothing for the release step."""
    assert "reward_torque_rate" not in ArmThrowEnv().reward_keys()
    w = 0.3
    acts = np.array([[0.2, -0.1, 0.0, 0.5, 0.0, 0.0, -1.0],
                     [0.4, -0.1, 2.0, 0.5, np.nan, -0.3, -1.0],
                     [0.4, -0.1, 2.0, 0.5, np.nan, -0.3, -1.0],
                     [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]])
    _, rewards, infos = _run(ArmThrowEnv(torque_rate_weight=w), acts, seed=1)
    rates = [info["reward_torque_rate"] for info in infos[1:]]
    assert rates[0] == 0.0 and rates[2] == 0.0 and rates[3] == 0.0  # first step, no change, release
    assert rates[1] == pytest.approx(-w * (0.2 + 0.0 + 1.0 + 0.0 + 0.0 + 0.3), abs=1e-12)
    plain = _run(ArmThrowEnv(), acts, seed=1)[1]
    assert sum(rewards) == pytest.approx(sum(plain) + sum(rates), abs=1e-12)


def test_documented_arguments_are_the_signature():
    """The docstring's Arguments section names exactly the env's keyword arguments, and each reaches the
    task record (no option documented that does not exist, none that exists undocumented)."""
    import inspect
    import re

    doc = ArmThrowEnv.__doc__
    section = doc[doc.index("## Arguments"):doc.index("## Version History")]
    documented = set(re.findall(r"``([a-z_0-9]+)``", section))
    params = set(inspect.signature(ArmThrowEnv.__init__).parameters) - {"self"}
    assert documented == params, (documented ^ params)
    env = ArmThrowEnv(actuator="box", torque_limits=(50.0,) * 6, shaping=True, shaping_gamma=0.9,
                      reward="target", hit_radius=3.0, residual_fraction=0.5)
    t = env.task
    assert t.action.actuator.torque_limits == (50.0,) * 6 and t.shaping.gamma == 0.9
    assert t.reward.mode == "target" and t.reward.targets.hit_radius == 3.0 and t.action.residual_fraction == 0.5


def test_release_info_has_the_landing_keys_and_their_deprecated_aliases():
    info = _handcrafted_episode(ArmThrowEnv(), 0)
    assert info["range_m"] == info["landing_x"] == info["reward_distance"]
    assert info["lateral_m"] == info["landing_y"] and info["flight_time_s"] == info["flight_time"] > 1.0


@pytest.mark.parametrize("bad, match", [
    (dict(torque_limits=(1.0,) * 6), "actuator='box'"),
    (dict(actuator="box", torque_limits=(1.0, 2.0)), "torque_limits"),
    (dict(shaping_gamma=0.0), "shaping_gamma"),
    (dict(action_mode="joint"), "action_mode"),
    (dict(residual_release_bias=1.0), "residual_release_bias"),
    (dict(joint_ranges_deg=((0, 1),) * 5), "joint_ranges_deg"),
    (dict(arm_model="floppy"), "arm_model"),
    (dict(model="nope"), "model"),
    (dict(fail_penalty=-1.0), "fail_penalty"),
    (dict(n_substeps=0), "n_substeps"),
])
def test_bad_options_name_the_option(bad, match):
    with pytest.raises(ValueError, match=match):
        ArmThrowEnv(**bad)
