"""How far waves at the surface tilt the octorotor under robust backstepping (geometric fluid).

Usage: .venv/bin/python studies/wave_tilt.py [--controller robust] [--duration 12]

Runs ``air-to-surface`` (a landing on the surface, then holding z = 0) in single linear waves
of a few heights and periods and prints the largest tilt and the heave after the landing.
Prints figures; asserts nothing. Makes the figures that docs/pictures.md quotes ("How far
the waves tilt the vehicle").
"""

from __future__ import annotations

import argparse

import numpy as np

from huauv_mj.core.water import Water, Wave
from huauv_mj.experiments import runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--controller", default="robust")
    parser.add_argument("--duration", type=float, default=12.0)
    args = parser.parse_args()
    print("height [m]  period [s]  max tilt [deg]  z after 4 s [m]")
    for height in (0.2, 0.3, 0.4, 0.5):
        for period in (3.5, 4.5, 6.0):
            water = Water(immersion="geometric", waves=(Wave(height / 2, period),))
            log = runs.run("air-to-surface", args.controller, args.duration, water=water).log
            q = log["quat"]
            tilt = np.degrees(np.arccos(np.clip(1 - 2 * (q[:, 1] ** 2 + q[:, 2] ** 2), -1, 1)))
            z = log["pos"][log["t"] >= 4.0, 2]
            heave = f"{z.min():+.2f} .. {z.max():+.2f}"
            print(f"{height:10.1f}  {period:10.1f}  {tilt.max():14.0f}  {heave}")


if __name__ == "__main__":
    main()
