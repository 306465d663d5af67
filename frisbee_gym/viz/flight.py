"""Figures of flights: the thesis's Figs. 2-9 to 2-11 for one flight, and the envs' side and top view.

Both draw on a pyplot-free Agg figure (:func:`~frisbee_gym.viz.figure.new_figure`), so no screen and no
global backend switch are needed.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from frisbee_gym.physics.disc import Air, Disc
from frisbee_gym.physics.result import FlightResult
from frisbee_gym.viz.figure import figure_to_rgb, new_figure


def plot_flight(result: FlightResult, path: str | Path | None = None, title: str | None = None) -> Any:
    """Side and top views, the 12 states, forces and moments, and alpha.

    Args:
        result: the flight; with loads (``simulate(..., loads=True)``) the force panels are drawn, without
            them they are left out.
        path: save the figure there if given.
        title: the figure title (default: the model and the flight's range, lateral, time and peak).

    Returns:
        The matplotlib ``Figure`` (pyplot-free, Agg canvas).
    """
    r = result
    th = r.thesis_state
    fig = new_figure(15 * 80, 11 * 80, dpi=80)
    fig.set_layout_engine("constrained")
    axes = fig.subplots(3, 3)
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
        disc, air = Disc(), Air()
        ax.axhline(disc.mass * air.gravity, color="0.6", lw=0.8, label=f"weight ({disc.mass} kg disc)")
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
    return fig


def flight_rgb(
    tracks: Sequence[np.ndarray],
    *,
    target: np.ndarray | None = None,
    hit_radius: float | None = None,
    wind: np.ndarray | None = None,
    labels: Sequence[str] | None = None,
    title: str = "",
    width_px: int = 640,
    height_px: int = 480,
) -> np.ndarray:
    """Side view (x-z) above top view (x-y) of disc tracks in the public frame (x downrange, y left, z up).

    Args:
        tracks: arrays (M, 3) of positions in m; NaN rows are skipped.
        target: optional ground target (x, y) in m, drawn on the top view with ``hit_radius``.
        wind: optional wind velocity (3,) in m/s, drawn as an arrow on the top view.
        labels: legend labels, one per track.
    Returns:
        (height_px, width_px, 3) uint8 image.
    """
    fig = new_figure(width_px, height_px)
    side, top = fig.subplots(2, 1, sharex=True)
    xmax, ymax, zmax = 5.0, 2.0, 1.0
    for k, track in enumerate(tracks):
        p = np.asarray(track, float)
        p = p[np.all(np.isfinite(p), axis=1)]
        if len(p) == 0:
            continue
        label = labels[k] if labels is not None and k < len(labels) else None
        (line,) = side.plot(p[:, 0], p[:, 2], lw=1.5, label=label)
        top.plot(p[:, 0], p[:, 1], lw=1.5, color=line.get_color())
        top.plot(p[-1, 0], p[-1, 1], "x", color=line.get_color())
        xmax = max(xmax, float(np.max(np.abs(p[:, 0]))))
        ymax = max(ymax, float(np.max(np.abs(p[:, 1]))))
        zmax = max(zmax, float(np.max(p[:, 2])))
    if target is not None:
        tx, ty = float(target[0]), float(target[1])
        top.plot(tx, ty, "o", color="tab:red", ms=5)
        if hit_radius:
            from matplotlib.patches import Circle

            top.add_patch(Circle((tx, ty), hit_radius, fill=False, color="tab:red"))
        xmax = max(xmax, abs(tx) + (hit_radius or 0))
        ymax = max(ymax, abs(ty) + (hit_radius or 0))
    if wind is not None and np.hypot(wind[0], wind[1]) > 0:
        scale = 0.1 * xmax / max(float(np.hypot(wind[0], wind[1])), 1e-9)
        top.annotate(
            f"wind {np.hypot(wind[0], wind[1]):.1f} m/s",
            xy=(0.15 * xmax + wind[0] * scale, 0.75 * ymax + wind[1] * scale),
            xytext=(0.15 * xmax, 0.75 * ymax),
            arrowprops=dict(arrowstyle="->"),
            fontsize=8,
        )
    side.axhline(0.0, color="0.5", lw=0.8)
    side.set_ylim(-0.05 * zmax, 1.15 * zmax)
    side.set_ylabel("height z (m)")
    side.set_xlim(min(0.0, -0.05 * xmax), 1.05 * xmax)
    top.set_ylim(-1.15 * ymax, 1.15 * ymax)
    top.set_ylabel("left y (m)")
    top.set_xlabel("downrange x (m)")
    top.axhline(0.0, color="0.8", lw=0.6)
    if labels:
        side.legend(fontsize=8, loc="upper right")
    if title:
        side.set_title(title, fontsize=10)
    fig.tight_layout()
    return figure_to_rgb(fig)

