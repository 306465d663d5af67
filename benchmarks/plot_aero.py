"""The coefficient curves of every preset over a whole turn of attitude (docs/aero_full_range.png).

    python benchmarks/plot_aero.py [--out docs/aero_full_range.png]

Measured points (Potts & Crowther's tables, App. A) are marked; the shaded band is the measured range,
the orange bands the blends into the post-stall model.
"""

from __future__ import annotations

import argparse
import math
from importlib import resources

import matplotlib.pyplot as plt
import numpy as np

from frisbee_gym.physics import MODEL_NAMES, aero_coefficients
from frisbee_gym.physics.coefficients import ALPHA_HI, ALPHA_LO, POST_STALL_BLEND_HI, POST_STALL_BLEND_LO


def _measured(name: str) -> np.ndarray:
    text = resources.files("frisbee_gym").joinpath("data", f"potts_crowther_{name}.txt").read_text()
    return np.loadtxt(text.splitlines(), comments="#")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/aero_full_range.png")
    args = ap.parse_args(argv)
    a = np.linspace(-math.pi, math.pi, 2001)
    deg = np.degrees(a)
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True, layout="constrained")
    for model, style in zip(MODEL_NAMES, ("-", "--", ":"), strict=True):
        c = aero_coefficients(a, model=model)
        for ax, key in zip(axes, ("CL", "CD", "CM"), strict=True):
            ax.plot(deg, c[key], style, label=model)
    for ax, key in zip(axes, ("CL", "CD", "CM"), strict=True):
        m = _measured(key)
        ax.plot(np.degrees(m[:, 0]), m[:, 1], "ko", ms=4, label="Potts & Crowther (measured)")
        ax.axvspan(math.degrees(ALPHA_LO), math.degrees(ALPHA_HI), color="0.9", zorder=0)
        for lo, hi in ((ALPHA_LO - POST_STALL_BLEND_LO, ALPHA_LO), (ALPHA_HI, ALPHA_HI + POST_STALL_BLEND_HI)):
            ax.axvspan(math.degrees(lo), math.degrees(hi), color="tab:orange", alpha=0.15, zorder=0)
        for x in (-90, 90):
            ax.axvline(x, color="0.5", lw=0.6)
        ax.axhline(0, color="0.5", lw=0.6)
        ax.set_ylabel(key)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left")
    axes[0].set_title("Every preset over a whole turn (|alpha| > 90 deg: upside down)\n"
                      "grey: measured range (thesis coefficients), orange: blends into the post-stall model")
    axes[-1].set_xlabel("angle of attack, deg (air from below > 0)")
    axes[-1].set_xticks(np.arange(-180, 181, 30))
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
