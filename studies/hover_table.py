"""Hover figures for every controller, in air and underwater, with and without Lambda.

Hover at z = +2 m and -2 m from a 0.36 m offset for 30 s; print the worst position error
[cm] and tilt [deg] over the last 10 s.

Makes the hover table of docs/controllers.md ("Hover").

Run: ``.venv/bin/python studies/hover_table.py``.
"""

from __future__ import annotations

import numpy as np

from controllers import CONTROLLERS, Reference
from huauv_mj.core.params import ForceTerms, VehicleParams
from huauv_mj.sim.simulation import Simulation, Start


def hover(name: str, z: float, uncertainty: bool) -> tuple[float, float]:
    params = VehicleParams(terms=ForceTerms(uncertainty=uncertainty))
    sim = Simulation(
        params=params,
        controller=name,
        start=Start(pos=(0.3, -0.2, z + 0.5)),
        reference=lambda t: Reference((0.0, 0.0, z)),
    )
    log = sim.run(30.0)
    err = np.linalg.norm(log["pos"][-1000:] - (0.0, 0.0, z), axis=1).max()
    tilt = np.degrees(np.abs(log["euler"][-1000:, :2]).max())
    return float(err) * 100.0, float(tilt)


def main() -> None:
    print("controller     medium  Lambda   error [cm]   tilt [deg]")
    for name in CONTROLLERS:
        for z, medium in ((2.0, "air"), (-2.0, "water")):
            for unc in (False, True):
                err, tilt = hover(name, z, unc)
                flag = "on" if unc else "off"
                print(f"{name:14s} {medium:6s} {flag:6s} {err:10.2f} {tilt:12.2f}")


if __name__ == "__main__":
    main()
