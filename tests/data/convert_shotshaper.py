"""Convert shotshaper's drone-video tracks (data/throwN: ``t x y v`` at 30 Hz) to ``flight,t,x,y,z``.

Usage: ``python tests/data/convert_shotshaper.py RAW_DIR OUT.csv throw1 throw6`` (RAW_DIR = a checkout
of kegiljarhus/shotshaper's ``data/``). See SOURCE.md in this folder for the origin and the choices.

* x, y are copied as they are: the authors' field frame is x downrange, y to the left, seen from
  above, which is the project's public frame. z is not measured (a top view): left empty.
* The landing: the file ends with the touch-down and a skid, where the authors' speed column ``v``
  (from differenced positions) drops from about 14 m/s to 3-9 m/s. The landing row is the last sample
  before the first one in the second half of the flight whose ``v`` falls below 0.7 x the median
  of the five before it (the second half: the release has glitches of its own); it gets
  ``z = 0`` (the centre of mass on the ground at that time). The skid after it is dropped.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np


def convert(raw: Path, name: str) -> list[str]:
    text = [ln.split() for ln in raw.read_text().splitlines()[2:] if ln.strip()]
    t, v = (np.array([float(r[k]) for r in text]) for k in (0, 3))
    land = len(t) - 1
    for i in range(len(t) // 2, len(t)):
        if v[i] < 0.7 * np.median(v[i - 5:i]):
            land = i - 1
            break
    rows = []
    for i in range(land + 1):
        z = "0" if i == land else ""
        rows.append(f"{name},{text[i][0]},{text[i][1]},{text[i][2]},{z}")  # the authors' digits
    return rows


def main(argv: list[str]) -> None:
    raw_dir, out, names = Path(argv[0]), Path(argv[1]), argv[2:]
    lines = ["# kegiljarhus/shotshaper (GPL-3.0), see tests/data/SOURCE.md", "flight,t,x,y,z"]
    for n in names:
        lines += convert(raw_dir / n, n)
    out.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
