"""Pictures of the throwing arm: top and side views of the torso, the arm chain and the disc (RGB arrays)."""

from __future__ import annotations

import math

import numpy as np

from frisbee_gym.arm.model import HandState
from frisbee_gym.arm.params import DISC_DIAMETER, grip_axes
from frisbee_gym.physics.frames import rot_x, rot_y, rot_z
from frisbee_gym.viz.figure import figure_to_rgb, new_figure


def arm_rgb(hand: HandState, tor: np.ndarray, t: float = 0.0, width_px: int = 640, height_px: int = 320):
    """(H, W, 3) uint8: top view (x downrange, y left) and side view (x, z up) of the thrower at time t."""
    R_t = rot_z(tor[0]) @ rot_y(tor[1]) @ rot_x(tor[2])
    ij = hand.points[0]
    torso = np.array([ij - 0.17 * R_t[:, 0], ij, ij - 0.5 * R_t[:, 2]])  # left shoulder, IJ, spine
    chain = hand.points[[0, 1, 2, 3, 4, 6, 5, 7, 8]]  # IJ sternum AC HH elbow disulna proxrad wrist knuckle
    ang = np.linspace(0, 2 * math.pi, 41)
    r = 0.5 * DISC_DIAMETER
    Rd = hand.R @ np.array(grip_axes())
    disc = hand.position + r * (np.outer(np.cos(ang), Rd[:, 0]) + np.outer(np.sin(ang), Rd[:, 1]))
    fig = new_figure(width_px, height_px)
    for k, (i, j, label) in enumerate(((0, 1, "y (m), top view"), (0, 2, "z (m), side view"))):
        ax = fig.add_subplot(1, 2, k + 1)
        ax.plot(torso[:, i], torso[:, j], "-", color="0.4", lw=6, solid_capstyle="round")
        ax.plot(chain[:, i], chain[:, j], "o-", color="tab:blue", lw=2, ms=3)
        ax.plot(disc[:, i], disc[:, j], "-", color="tab:red", lw=1.5)
        ax.set_xlabel("x downrange (m)")
        ax.set_ylabel(label)
        c = ij[[i, j]]
        ax.set_xlim(c[0] - 0.9, c[0] + 0.9)
        ax.set_ylim(c[1] - 0.9, c[1] + 0.9) if j != 2 else ax.set_ylim(0.4, 2.2)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    fig.suptitle(f"ArmThrow-v0  t = {t:+.3f} s")
    fig.tight_layout()
    return figure_to_rgb(fig)
