"""Matplotlib rendering helpers shared by the environments: pictures of flights as RGB arrays.

Everything draws on a fresh ``Figure`` with the Agg canvas (no global pyplot state), so rendering works
headless and in subprocesses. Only ``show_rgb`` (``render_mode="human"``) touches pyplot.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def figure_to_rgb(fig: Any) -> np.ndarray:
    """The drawn Agg figure as an (H, W, 3) uint8 array."""
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    return np.array(rgba[..., :3], dtype=np.uint8)


def new_figure(width_px: int = 640, height_px: int = 480, dpi: int = 80) -> Any:
    """A pyplot-free figure with an Agg canvas of the given pixel size."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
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


def show_rgb(frame: np.ndarray, fig: Any = None) -> Any:
    """Show an RGB frame in a pyplot window (``render_mode="human"``); returns the figure to reuse."""
    import matplotlib.pyplot as plt

    if fig is None or not plt.fignum_exists(fig.number):
        fig = plt.figure()
        fig.add_axes((0, 0, 1, 1)).set_axis_off()
    ax = fig.axes[0]
    ax.clear()
    ax.set_axis_off()
    ax.imshow(frame)
    fig.canvas.draw_idle()
    plt.pause(0.001)
    return fig
