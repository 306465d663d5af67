"""Figures of a flight, after the thesis's Figs. 2-9 to 2-11 (matplotlib, no screen needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .physics.result import FlightResult


def plot_flight(result: FlightResult, path: str | Path | None = None, title: str | None = None):
    """Side and top views, the 12 states, forces and moments, and alpha. Returns the figure.

    Saved to ``path`` if given. ``result`` must carry loads (``simulate(..., loads=True)``); if it does
    not, the force panels are left out.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    r = result
    th = r.thesis_state
    fig, axes = plt.subplots(3, 3, figsize=(15, 11), constrained_layout=True)
    t = r.t
    ax = axes[0, 0]
    ax.plot(r.position[:, 0], r.position[:, 2], "k-")
    ax.set(xlabel="x downrange (m)", ylabel="z height (m)", title="side view")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    ax = axes[0, 1]
    ax.plot(r.position[:, 0], r.position[:, 1], "k-")
    ax.set(xlabel="x downrange (m)", ylabel="y left (m)", title="top view (thrower at origin)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    ax = axes[0, 2]
    ax.plot(t, np.degrees(r.alpha), "k-", label=r"$\alpha$")
    ax.plot(t, np.degrees(th[:, 7]), "k--", label=r"$\theta$ (pitch)")
    ax.plot(t, np.degrees(th[:, 6]), "k:", label=r"$\phi$ (roll)")
    ax.set(xlabel="time (s)", ylabel="deg", title="angle of attack and attitude (Fig. 2-9b)")
    ax.legend()
    ax.grid(True)
    ax = axes[1, 0]
    for k, ls, lab in ((0, "-", "x"), (1, "--", "y"), (2, ":", "z")):
        ax.plot(t, r.position[:, k], "k" + ls, label=lab)
    ax.set(xlabel="time (s)", ylabel="position (m)", title="position (public frame)")
    ax.legend()
    ax.grid(True)
    ax = axes[1, 1]
    for k, ls, lab in ((3, "-", "vx"), (4, "--", "vy"), (5, ":", "vz")):
        ax.plot(t, r.state[:, k], "k" + ls, label=lab)
    ax.set(xlabel="time (s)", ylabel="velocity (m/s)", title="velocity")
    ax.legend()
    ax.grid(True)
    ax = axes[1, 2]
    ax.plot(t, th[:, 8], "k-", label=r"$\dot\phi$")
    ax.plot(t, th[:, 9], "k--", label=r"$\dot\theta$")
    ax.plot(t, 0.1 * th[:, 10], "k:", label=r"0.1 $\dot\gamma$ (spin)")
    ax.set(xlabel="time (s)", ylabel="rad/s", title="angular velocities (thesis Euler rates)")
    ax.legend()
    ax.grid(True)
    if r.loads is not None:
        ld = r.loads
        ax = axes[2, 0]
        ax.plot(t, ld["lift"], "k-", label="lift")
        ax.plot(t, ld["drag"], "k--", label="drag")
        ax.axhline(0.175 * 9.7935, color="0.6", lw=0.8, label="weight (0.175 kg disc)")
        ax.set(xlabel="time (s)", ylabel="N", title="forces (Fig. 2-11)")
        ax.legend()
        ax.grid(True)
        ax = axes[2, 1]
        ax.plot(t, ld["roll_moment"], "k-", label="roll")
        ax.plot(t, ld["pitch_moment"], "k--", label="pitch")
        ax.set(xlabel="time (s)", ylabel="N m", title="roll and pitch moments")
        ax.legend()
        ax.grid(True)
        ax = axes[2, 2]
        ax.plot(t, ld["spin_moment"], "k-", label="spin-down")
        ax.set(xlabel="time (s)", ylabel="N m", title="spin-down moment")
        ax.grid(True)
    else:
        for a in axes[2]:
            a.axis("off")
    fig.suptitle(title or f"{r.model}: range {r.range_m:.2f} m, lateral {r.lateral_m:+.2f} m, "
                 f"flight {r.flight_time_s:.2f} s, peak {r.peak_height_m:.2f} m")
    if path is not None:
        fig.savefig(path, dpi=90)
        plt.close(fig)
    return fig
