"""Make the README's picture, docs/readme_figure.png: the learned arm throw above two flights.

    python examples/readme_figure.py [OUT.png]

The top half is docs/arm_learned_vs_handcrafted.png (made by ``python -m agents.arm_frames``, see
docs/arm.md). The bottom half flies, with the flight core's defaults, the thesis's common throw (the
hand-crafted FrisbeeThrow-v0 action) and the search oracle's release of docs/results.md, which PPO
reaches to 99.9 %.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image

from frisbee_gym.physics import Release, simulate
from frisbee_gym.viz import flight_rgb

DOCS = Path(__file__).resolve().parents[1] / "docs"
RELEASES = {
    "thesis's common throw (hand-crafted)": Release(speed=14, spin=50, pitch=11, roll=0, aoa=5, height=1),
    "search oracle's release (PPO: 99.9 % of it)": Release(speed=22.4, spin=89.4, pitch=13.4, roll=-8.7,
                                                           aoa=-7.5, height=1),
}


def main(out: Path) -> None:
    arm = Image.open(DOCS / "arm_learned_vs_handcrafted.png").convert("RGB")
    flights = {name: simulate(r) for name, r in RELEASES.items()}
    labels = [f"{name}: {f.range_m:.1f} m, {f.flight_time_s:.1f} s" for name, f in flights.items()]
    rgb = flight_rgb([f.position for f in flights.values()], labels=labels,
                     title="FrisbeeThrow-v0: two releases flown by the flight core",
                     width_px=arm.width, height_px=arm.width * 9 // 32)
    flight = Image.fromarray(np.asarray(rgb))
    canvas = Image.new("RGB", (arm.width, arm.height + flight.height), "white")
    canvas.paste(arm, (0, 0))
    canvas.paste(flight, (0, arm.height))
    canvas.save(out)
    print(f"wrote {out}: " + "; ".join(labels))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DOCS / "readme_figure.png")
