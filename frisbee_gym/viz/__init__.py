"""Pictures: flights (the thesis's Figs. 2-9 to 2-11, the envs' views) and the throwing arm.

* :mod:`.figure`: a pyplot-free Agg figure (:func:`new_figure`), its pixels (:func:`figure_to_rgb`) and a
  pyplot window for ``render_mode="human"`` (:func:`show_rgb`).
* :mod:`.flight`: :func:`plot_flight` (one flight, all its states and loads) and :func:`flight_rgb` (the
  side and top view ``FrisbeeThrow-v0`` renders).
* :mod:`.arm`: :func:`arm_rgb`, the thrower as ``ArmThrow-v0`` renders it.

The package sits beside :mod:`frisbee_gym.identify`: it reads the physics and the arm, never the envs
(the envs call it to render). matplotlib is imported only when something is drawn.
"""

from __future__ import annotations

from frisbee_gym.viz.arm import arm_rgb
from frisbee_gym.viz.figure import figure_to_rgb, new_figure, show_rgb
from frisbee_gym.viz.flight import flight_rgb, plot_flight

__all__ = ["arm_rgb", "figure_to_rgb", "flight_rgb", "new_figure", "plot_flight", "show_rgb"]
