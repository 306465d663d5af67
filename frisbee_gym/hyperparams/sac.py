"""SAC for both envs (rl-zoo3 format; see :mod:`frisbee_gym.hyperparams`)."""

from frisbee_gym.envs import ARM_THROW_ID, FRISBEE_THROW_ID

hyperparams = {
    FRISBEE_THROW_ID: dict(
        n_envs=16,
        n_timesteps=40_000,
        policy="MlpPolicy",
        learning_rate=1e-3,
        buffer_size=200_000,
        learning_starts=1_000,
        batch_size=256,
        gamma=0.0,
        tau=0.02,
        train_freq=1,
        gradient_steps=2,
        policy_kwargs=dict(net_arch=[64, 64]),
    ),
    # Tuned on the residual action mode (docs/arm.md, "Agents"); run on train.py's default env keyword
    # arguments (TRAIN_ENV_KWARGS: muscle excitations with shaping) for 300,000 steps with the release held
    # and the curriculum below (docs/arm.md, "Results": 21.9, 27.8 and 11.8 m over seeds 0-2, 24-28 min on
    # the 2-core host, two at a time). Eight envs and two gradient steps per vector step: the same updates
    # per env step as four envs and one, at half the Python loop iterations per env step.
    ARM_THROW_ID: dict(
        n_envs=8,
        n_timesteps=300_000,
        policy="MlpPolicy",
        learning_rate=1e-3,
        buffer_size=300_000,
        learning_starts=2_000,
        batch_size=256,
        gamma=0.99,
        tau=0.01,
        train_freq=1,
        gradient_steps=2,
        # SB3's default entropy weight starts at 1.0: over a 104-step episode the entropy bonus then pays
        # more than the 10-point failure penalty, so the first SAC runs learned never to release. Start
        # at 0.01 (still tuned automatically towards the target entropy).
        ent_coef="auto_0.01",
        policy_kwargs=dict(net_arch=[128, 128]),
    ),
}

#: train.py's initial release bias and release curriculum for SAC, as for PPO (:mod:`.ppo`): the fresh
#: policy's release mean starts at -1.5, and the first 54 control steps cannot release for the first 40 %
#: of training, the hold shrinking to nothing at 60 %.
initial_action_bias = {ARM_THROW_ID: {6: -1.5}}
release_curriculum = {ARM_THROW_ID: dict(hold_steps=54, hold_fraction=0.4, relax_fraction=0.6)}
