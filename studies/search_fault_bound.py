"""What robust backstepping's adaptive terms need against a weakened rotor.

The 200-sample campaign (README, "Robustness campaigns") found every robust-backstepping
failure to have a weakened aerial rotor. The adaptive terms are projected onto
|lambda| <= lambda_max (1 m/s^2 on position and altitude, 1 rad/s^2 on attitude: four times
the paper's peak |Lambda|). This script reruns the campaign's robust jobs (the same seeded
samples, the water-to-air and surface-to-air takeoffs) with the bounds raised and prints the
success rate (all runs, and those with a weakened rotor), the overshoot p90, and the hover
error under the paper's Lambda on the nominal plant, for each setting. It changes no default.

Makes the table of docs/campaigns.md, "The projection bound and the weak rotor" (and the
figures that ``BacksteppingGains``'s docstring quotes, controllers/tuning.py).

Run: ``.venv/bin/python studies/search_fault_bound.py [--samples N] [--jobs N]``
A study script: it prints figures and asserts nothing.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from controllers import Reference, RobustBackstepping
from controllers.tuning import BacksteppingGains
from huauv_mj.core.params import VehicleParams
from huauv_mj.experiments import campaign, sweep
from huauv_mj.sim.simulation import Simulation, Start

SETTINGS = (  # (lambda_max_pos [m/s^2], lambda_max_att [rad/s^2])
    (1.0, 1.0),  # the defaults
    (1.0, 20.0),
    (2.0, 1.0),
    (4.0, 1.0),
    (4.0, 20.0),
)
MANOEUVRES = ("water-to-air", "surface-to-air")


def hover_error(gains: BacksteppingGains) -> float:
    """Worst position error [cm] over the last 10 s of a 30 s hover at 2 m under Lambda."""
    sim = Simulation(
        params=VehicleParams(uncertainty_scale=1.0),
        controller=RobustBackstepping(gains=gains),
        start=Start(pos=(0.3, -0.2, 2.5)),
        reference=lambda t: Reference((0.0, 0.0, 2.0)),
    )
    log = sim.run(30.0)
    return float(np.linalg.norm(log["pos"][-1000:] - (0.0, 0.0, 2.0), axis=1).max() * 100)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    samples = [campaign.draw(i, 0, campaign.DEFAULT_SPREADS) for i in range(args.samples)]
    weak = sum(s.weak_rotor is not None for s in samples)
    print(f"{args.samples} samples (seed 0, as huauv sweep), {weak} with a weakened rotor")
    print("lambda_max_pos  lambda_max_att  manoeuvre       success  weak-rotor success  "
          "overshoot p90 [m]  hover under Lambda [cm]")  # fmt: skip
    for pos, att in SETTINGS:
        gains = {"lambda_max_pos": pos, "lambda_max_att": att}
        jobs = [campaign.Job(s, "robust", m, gains=gains) for s in samples for m in MANOEUVRES]
        t = time.perf_counter()
        records = list(sweep._local(jobs, args.jobs))
        wall = time.perf_counter() - t
        hover = hover_error(BacksteppingGains(**gains))
        for m in MANOEUVRES:
            rec = [r for r in records if r["manoeuvre"] == m]
            ok = [r["success"] for r in rec]
            ok_weak = [r["success"] for r in rec if r["faults"]["weak_rotor"] is not None]
            over = [r["metrics"]["overshoot_m"] for r in rec if r["metrics"]]
            print(
                f"{pos:14.1f}  {att:14.1f}  {m:<14}  {100 * np.mean(ok):6.1f} %  "
                f"{100 * np.mean(ok_weak):17.1f} %  {np.percentile(over, 90):17.3f}  "
                f"{hover:22.2f}",
                flush=True,
            )
        print(f"  ({len(jobs)} runs in {wall:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
