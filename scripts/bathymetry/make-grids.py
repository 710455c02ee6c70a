#!/usr/bin/env python3
"""Writes the bundled grid bathymetries of channel-models/ (issue 48), so that their numbers
come from a formula anyone can read rather than from hand:

  ridge.csv  2 km x 2 km at 50 m: 200 m of water with a ridge along y at x = 1 km rising
             to 50 m below the surface (a Gaussian of 150 m half-width):
             depth = 200 - 150 exp(-((x - 1000) / 150)^2)

  python3 scripts/bathymetry/make-grids.py           # rewrites them
  python3 scripts/bathymetry/make-grids.py --check   # exits 1 if a file differs
"""
import math
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def ridge():
    rows = ["x_m,y_m,depth_m"]
    for j in range(41):
        for i in range(41):
            x, y = 50.0 * i, 50.0 * j
            d = 200.0 - 150.0 * math.exp(-(((x - 1000.0) / 150.0) ** 2))
            rows.append(f"{x:g},{y:g},{d:.3f}")
    return "\n".join(rows) + "\n"


def main():
    check = "--check" in sys.argv[1:]
    stale = []
    for name, text in {"ridge.csv": ridge()}.items():
        path = ROOT / "channel-models" / name
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(name)
        else:
            path.write_text(text)
    if stale:
        print("stale: " + ", ".join(stale) + " (run scripts/bathymetry/make-grids.py)")
        sys.exit(1)


if __name__ == "__main__":
    main()
