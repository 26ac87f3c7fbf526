"""The documented search for the robust law's boundary layer phi (controllers.tuning).

For each phi, robust backstepping hovers at +2 m and -2 m from a 0.36 m offset for 30 s, with
and without the paper's uncertainty, and the worst position error over the last 10 s is
printed.

Makes the figures of the boundary-layer search that ``BacksteppingGains``'s docstring
quotes (controllers/tuning.py; the default ``boundary_pos`` = 0.02 m/s comes from it).

Run: ``.venv/bin/python studies/search_boundary.py``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from controllers import Reference, RobustBackstepping
from controllers.tuning import BacksteppingGains
from huauv_mj.core.params import ForceTerms, VehicleParams
from huauv_mj.sim.simulation import Simulation, Start


def hover_error(phi: float, z: float, uncertainty: bool, seconds: float = 30.0) -> float:
    params = VehicleParams(terms=ForceTerms(uncertainty=uncertainty))
    gains = dataclasses.replace(BacksteppingGains(), boundary_pos=phi)
    sim = Simulation(
        params=params,
        controller=RobustBackstepping(params, gains),
        start=Start(pos=(0.3, -0.2, z + 0.5)),
        reference=lambda t: Reference((0.0, 0.0, z)),
    )
    log = sim.run(seconds)
    return float(np.linalg.norm(log["pos"][-1000:] - (0.0, 0.0, z), axis=1).max())


def main() -> None:
    print("phi [m/s]   air calm   air Lambda   water calm   water Lambda   (worst error, cm)")
    for phi in (0.0, 0.02, 0.05, 0.1, 0.2):
        errs = [hover_error(phi, z, u) * 100 for z in (2.0, -2.0) for u in (False, True)]
        print(f"{phi:9.2f}" + "".join(f"{e:12.2f}" for e in errs), flush=True)


if __name__ == "__main__":
    main()
