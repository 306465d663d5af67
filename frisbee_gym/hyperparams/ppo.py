"""PPO for both envs (rl-zoo3 format; see :mod:`frisbee_gym.hyperparams`)."""

from frisbee_gym.envs import ARM_THROW_ID, FRISBEE_THROW_ID

hyperparams = {
    # Bandit-like one-step env: every transition is terminal, so gamma and GAE do not matter; what
    # matters is many throws per update, several epochs over them, and a policy std that shrinks as the
    # mean converges. 40k steps reach the search oracle's range in distance mode (docs/results.md).
    FRISBEE_THROW_ID: dict(
        n_envs=64,
        n_timesteps=40_000,
        policy="MlpPolicy",
        n_steps=8,
        batch_size=256,
        n_epochs=10,
        learning_rate=1e-3,
        gamma=0.0,
        gae_lambda=1.0,
        clip_range=0.2,
        ent_coef=0.0,
        vf_coef=0.5,
        max_grad_norm=0.5,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-0.5),
    ),
    # Episodes are ~30 control steps with the reward at the end, so gamma is close to 1; excitations
    # start small. Tuned on the residual action mode; with train.py's default env keyword arguments
    # (TRAIN_ENV_KWARGS: muscle excitations with shaping) one seed lands short of the hand-crafted throw
    # (docs/arm.md, "Agents").
    ARM_THROW_ID: dict(
        n_envs=8,
        n_timesteps=150_000,
        policy="MlpPolicy",
        n_steps=512,
        batch_size=1024,
        n_epochs=10,
        learning_rate=3e-4,
        gamma=0.995,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        policy_kwargs=dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0),
    ),
}
