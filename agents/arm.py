"""The hand-crafted throw for ``ArmThrow-v0``: measured joint keypoints tracked by computed torque.

The reference trajectories (:func:`frisbee_gym.arm.kinematics.joint_profile`) meet Table 4-3 of
Hummel (2003) at release (angles and rates) and pass through the extremes the text places in the
acceleration phase. Each step the policy asks the model's inverse dynamics for the torques that give

    q'' = q''_ref + kp (q_ref - q) + kd (q'_ref - q')

(computed torque, Sec. 4.3 run the other way), scales them by the env's torque limits and releases at
t = 0 (the measured release). Like an SB3 policy: ``predict(obs) -> (action, None)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from frisbee_gym.arm.actuators import N_ACT, excitation_for_torque, torques
from frisbee_gym.arm.control import KD, KP, ComputedTorque
from frisbee_gym.arm.model import inverse_dynamics
from frisbee_gym.arm.params import DISC_DIAMETER
from frisbee_gym.arm.step import OBS_ACT
from frisbee_gym.envs import ARM_THROW_ID


class ArmHandcrafted:
    """Computed-torque tracking of the measured throw, released at ``release_time`` (default 0 s).

    Args:
        env: an ``ArmThrow-v0`` env (wrapped or not); its torso profile, reference, step and limits are used.
        kp, kd: feedback gains (1/s^2, 1/s) on the joint errors; 900 and 60 give a critically damped
            30 rad/s error dynamics, well inside the 200 Hz control rate.
        release_time: release at the first step whose start time is >= this (s).
    """

    def __init__(self, env: Any, kp: float = KP, kd: float = KD, release_time: float = 0.0) -> None:
        base = env.unwrapped
        self.env = base
        self.kp = float(kp)
        self.kd = float(kd)
        self.release_time = float(release_time)
        self.law = ComputedTorque(reference=base.reference, torso=base.torso, dp=base.setup.dp, dt=base.dt,
                                  kp=self.kp, kd=self.kd)
        self.last_unclipped = np.zeros(6)

    def demand(self, t: float, q: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The computed-torque law's joint accelerations at time t, and the torso inputs they go with."""
        return self.law.demand(t, q, u)

    def torque(self, t: float, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Joint torques (N m) of the computed-torque law at time t (reference at the step's middle)."""
        return self.law.torque(t, q, u)

    def predict(
        self, obs: np.ndarray, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[np.ndarray, None]:
        obs = np.asarray(obs, dtype=float)
        single = obs.ndim == 1
        batch = obs.reshape(1, -1) if single else obs
        actions = np.zeros((len(batch), 7), dtype=np.float32)
        for k, o in enumerate(batch):
            t = float(o[12])
            if t >= self.release_time - 1e-6:
                actions[k, 6] = 1.0
                continue
            tau = self.torque(t, o[0:6], o[6:12])
            self.last_unclipped = tau
            if self.env.muscle:  # the excitations whose step-mean torques are the law's
                a = excitation_for_torque(self.env.actuator, tau, o[OBS_ACT:OBS_ACT + N_ACT], o[0:6], o[6:12],
                                          self.env.dt)
            else:
                a = np.clip(tau / self.env.torque_limits, -1.0, 1.0)
            actions[k, :6] = self._residual(t, o, a) if self.env.action_mode == "residual" else a
            actions[k, 6] = -1.0
        return (actions[0] if single else actions), None

    def _residual(self, t: float, o: np.ndarray, a: np.ndarray) -> np.ndarray:
        """In ``action_mode="residual"``: the residual that makes the env apply the torque fractions ``a``
        (exactly 0 with the env's own gains, which are the defaults; else exact while it fits the box).
        The release channel needs no change: +-1 releases / holds in either mode."""
        return np.clip((a - self.env.law_action()) / self.env.residual_fraction, -1.0, 1.0)


def report(seed: int = 0, arm_model: str = "measured-release") -> dict[str, Any]:
    """Run the hand-crafted throw once and collect what Sec. 4.4 reports (torques, power, work, release).

    ``*_massless_disc`` entries are the thesis's own accounting (App. C ``throw10.al`` enters the hand
    with ``MASS_HAND = 0.46`` kg, the disc's 0.175 kg left out): the torques that the same joint
    accelerations need by inverse dynamics with a massless disc, their power and work.
    """
    import gymnasium as gym

    import frisbee_gym  # noqa: F401
    from frisbee_gym.arm.model import joint_rates

    env = gym.make(ARM_THROW_ID, arm_model=arm_model)
    base = env.unwrapped
    pol = ArmHandcrafted(env)
    obs, _ = env.reset(seed=seed)
    ts, taus, powers, clipped = [], [], [], 0
    taus0, powers0 = [], []
    dp0 = np.array(base.setup.dp)
    dp0[0] = 0.0
    dp0[4:] = 0.0  # no mass, no inertia: App. C's hand without the disc
    info: dict[str, Any] = {}
    for _ in range(base.max_steps + 1):
        a, _ = pol.predict(obs)
        if a[6] <= 0:
            if base.muscle:  # the generators' torques at the step's start (they change over the step)
                tau = torques(base.actuator, base._actv, base._y[:6], base._y[6:12])
                clipped += int(np.any(np.abs(a[:6]) >= 1.0))
            else:
                tau = a[:6] * base.torque_limits
                clipped += int(np.any(np.abs(pol.last_unclipped) > base.torque_limits))
            ts.append(base._t)
            taus.append(tau)
            rates = joint_rates(base._y[:6], base._y[6:12])
            powers.append(tau * rates)
            acc, tor = pol.demand(base._t, base._y[:6], base._y[6:12])
            taus0.append(inverse_dynamics(base._y[:6], base._y[6:12], acc, tor, dp0))
            powers0.append(taus0[-1] * rates)
        obs, r, term, trunc, info = env.step(a)
        if term or trunc:
            break
    taus_a = np.array(taus)
    pw = np.array(powers)
    t0_a = np.array(taus0)
    pw0 = np.array(powers0)
    k = int(np.argmax(pw[:, 0]))
    return dict(
        peak_torque_massless_disc=t0_a[np.argmax(np.abs(t0_a), axis=0), range(6)],
        work_massless_disc=float(pw0.sum() * base.dt), power_at_release_massless_disc=pw0[-1],
        info=info, reward=r, t=np.array(ts), tau=taus_a, power=pw, steps_clipped=clipped,
        peak_torque=taus_a[np.argmax(np.abs(taus_a), axis=0), range(6)],
        torque_at_release=taus_a[-1], power_at_release=pw[-1],
        peak_hadd_power=(float(pw[k, 0]), float(ts[k])),
        work_per_joint=pw.sum(axis=0) * base.dt,
    )


def throw_record(env: Any, policy: Any, seed: int) -> dict[str, Any]:
    """One seeded, deterministic episode of ``policy`` (SB3's ``predict``) on an ArmThrow-v0 ``env``.

    Returns the last step's ``info`` (the release and the landing, or the failure) and, over the control
    steps before the release, each DOF's peak joint power (W, ``peak_power``, the largest positive value:
    torque at the step's start times the joint rate, as :func:`agents.arm_oracle.replay` counts it), the
    peak of their sum (``peak_total_power``), the summed ``reward_limits`` (``limit_penalty``, <= 0), the
    torso's work on the arm by the last control step (``torso_work``, J) and the release's time into the
    episode (``release_after_s``; NaN without a release).
    """
    from frisbee_gym.arm.model import joint_rates

    obs, _ = env.reset(seed=seed)
    base = env.unwrapped
    powers, limits, torso_work, info = [], 0.0, 0.0, {}
    for _ in range(base.max_steps + 1):
        a, _ = policy.predict(obs, deterministic=True)
        q, u = base._y[:6].copy(), base._y[6:12].copy()
        if base.muscle:
            tau = torques(base.actuator, base._actv, q, u)
        else:
            tau = np.clip(np.asarray(a[:6], float), -1.0, 1.0) * base.torque_limits
        obs, _, term, trunc, info = env.step(a)
        limits += float(info.get("reward_limits", 0.0))
        torso_work = info.get("torso_work", torso_work)
        if not info.get("released"):
            powers.append(tau * joint_rates(q, u))
        if term or trunc:
            break
    pw = np.array(powers).reshape(-1, 6)
    released = bool(info.get("released")) and "failure" not in info
    return {"info": info, "peak_power": pw.max(axis=0) if len(pw) else np.zeros(6),
            "peak_total_power": float(pw.sum(axis=1).max()) if len(pw) else 0.0, "limit_penalty": limits,
            "torso_work": torso_work,
            "release_after_s": float(info["release_t"] - base.t0) if released else float("nan")}


def plot(rep: dict[str, Any], path: str) -> None:
    """Torques and joint power of the hand-crafted throw over the acceleration phase (cf. Figs. 4-4, 4-5)."""
    from frisbee_gym.viz.figure import new_figure

    fig = new_figure(900, 380, dpi=90)
    names = ("horiz. adduction", "adduction", "ext. rotation", "elbow flexion", "pronation", "wrist flexion")
    for k, (key, unit) in enumerate((("tau", "torque (N m)"), ("power", "power (W)"))):
        ax = fig.add_subplot(1, 2, k + 1)
        for j, n in enumerate(names):
            ax.plot(rep["t"], rep[key][:, j], label=n)
        ax.axvline(0.0, color="k", lw=0.8, ls=":")
        ax.set_xlabel("t (s), release at 0")
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.suptitle("ArmThrow-v0 hand-crafted throw: computed-torque tracking of Table 4-3")
    fig.tight_layout()
    fig.savefig(path)


def main() -> None:
    """``python -m agents.arm [PLOT.png] [--arm-model NAME]``: the hand-crafted throw against Sec. 4.4."""
    import argparse

    from agents.arm_oracle import GENERATIONS
    from frisbee_gym.arm import kinematics as K
    from frisbee_gym.arm.variants import ARM_MODELS

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("plot", nargs="?", default=None)
    ap.add_argument("--arm-model", default="measured-release", choices=sorted(ARM_MODELS))
    ap.add_argument("--oracle-generations", type=int, default=GENERATIONS,
                    help="CMA-ES generations of the maximal throw printed after the table (0: none; the default "
                         "6000 take about 4 min on the 2-core host)")
    args = ap.parse_args()
    rep = report(arm_model=args.arm_model)
    if args.plot:
        plot(rep, args.plot)
    i = rep["info"]
    rows = [
        ("release speed (m/s)", i["release_speed"], "{} +- {}".format(*K.RELEASE_SPEED)),
        ("release spin (rad/s)", i["release_spin"], "{} +- {}".format(*K.RELEASE_SPIN)),
        ("angle of attack alpha (deg)", i["release_alpha"], "0 - 15"),
        ("pitch / roll (deg)", f"{i['release_pitch']:.1f} / {i['release_roll']:.1f}", "-"),
        ("release height (m)", i["release_height"], "-"),
        ("wobble rate (rad/s)", i["release_wobble"], "-"),
        ("spin parameter S = r w / v", 0.5 * DISC_DIAMETER * i["release_spin"] / i["release_speed"], "0.49"),
        ("disc KE total (J)", i["release_kinetic_energy"], f"{K.DISC_KE}"),
        ("  translational / rotational (J)", f"{i['release_kinetic_energy_translational']:.2f} / "
         f"{i['release_kinetic_energy_rotational']:.2f}", "14.3 / 2.5"),
        ("joint work at release (J)", i["work"], f"{K.WORK_AT_RELEASE:g} (also 34)"),
        ("  same, disc massless (App. C)", rep["work_massless_disc"], f"{K.WORK_AT_RELEASE:g} (also 34)"),
        ("distance downrange (m)", i["range_m"], "-"),
    ]
    names = ("horiz. adduction", "adduction", "ext. rotation", "elbow flexion", "pronation", "wrist flexion")
    print(f"arm model: {args.arm_model}")
    print(f"{'quantity':34s} {'hand-crafted':>14s}   thesis (Sec. 4.4)")
    for name, val, ref in rows:
        v = f"{val:14.2f}" if isinstance(val, float) else f"{val:>14s}"
        print(f"{name:34s} {v}   {ref}")
    peak_key = {"horiz. adduction": "horizontal adduction", "adduction": "adduction", "ext. rotation": "rotation",
                "wrist flexion": "wrist"}  # the names of kinematics.PEAK_TORQUES
    thesis_peak = {n: f"{K.PEAK_TORQUES[key]:g}" for n, key in peak_key.items()}
    thesis_peak["elbow flexion"] = "+12 at release"
    print(f"\n{'joint':18s} {'peak torque':>12s} {'(massless)':>10s} {'at release':>11s} {'power@rel':>10s} "
          f"{'work':>7s}  thesis")
    for k, n in enumerate(names):
        print(f"{n:18s} {rep['peak_torque'][k]:12.1f} {rep['peak_torque_massless_disc'][k]:10.1f} "
              f"{rep['torque_at_release'][k]:11.1f} {rep['power_at_release'][k]:10.1f} "
              f"{rep['work_per_joint'][k]:7.2f}  {thesis_peak.get(n, '-')}")
    p, t = rep["peak_hadd_power"]
    print(f"\npeak horizontal-adduction power {p:.0f} W at t = {t:+.3f} s (thesis: 312 W at -0.04 s, 115 W "
          f"at release); steps with a clipped torque: {rep['steps_clipped']}")
    if args.oracle_generations > 0:
        from agents.arm_oracle import maximal_throw, print_comparison

        print()
        print_comparison(maximal_throw(generations=args.oracle_generations,
                                       env_kwargs={"arm_model": args.arm_model}, show_progress=True))


if __name__ == "__main__":
    main()
