"""Figure helpers: a pyplot-free Agg figure, its pixels as an RGB array, and a window to show them.

Everything draws on a fresh ``Figure`` with the Agg canvas (no global pyplot state, no backend switch),
so drawing works headless and in subprocesses. Only :func:`show_rgb` (``render_mode="human"``) touches
pyplot.
"""

from __future__ import annotations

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
