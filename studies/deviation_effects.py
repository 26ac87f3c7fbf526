"""The measured effect of each of our deviations from the paper (docs/results.md's deviations).

Robust backstepping flies the six single manoeuvres and the figure 8 as built, and with each
deviation undone (or, for the rotor-momentum terms that its F(.) leaves out, with the plant's
gyroscopic torque removed: what cancelling them exactly could change at most), and with the
plant's rotor surface effects on (off in the paper's model), on the first
``DRAWS`` draws of ``huauv claims`` (Lambda's amplitude and phase, start offset, heading), all
together on mujoco.batch. Printed per variant, over draws: the median of the mean and of the
worst 2 % settling time of the six steps, the 90th percentile of the worst first-peak
overshoot and excursion, runs that did not settle, the figure 8's median RMSE, and, for the
allocation's priority, the share of control periods in which the delivered collective thrust
differs from the demanded one by more than 1 %.

Makes the "effect measured" column of the table in docs/results.md, "Deviations from the
paper", and the settling, overshoot and RMSE figures of the paragraph above it.

Run: ``.venv/bin/python studies/deviation_effects.py`` (about two minutes on 2 cores).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from controllers import RobustAntiWindup, RobustBackstepping
from controllers.tuning import BacksteppingGains
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.rotor_effects import ROTOR_EFFECTS, RotorEffects
from huauv_mj.core.water import Water
from huauv_mj.experiments import campaign, claims, scenarios
from huauv_mj.experiments.runs import segment_metrics
from huauv_mj.sim.batch import BatchSimulation

GAINS = BacksteppingGains()
PLANT = VehicleParams()
VARIANTS = {
    "as built": (lambda: RobustBackstepping(PLANT), PLANT),
    "phi = 0 (sign(e2), eq. 23 literally)": (
        lambda: RobustBackstepping(PLANT, dataclasses.replace(GAINS, boundary_pos=0.0)), PLANT),
    "no projection (lambda_max = 1e6)": (
        lambda: RobustBackstepping(PLANT, dataclasses.replace(
            GAINS, lambda_max_pos=1e6, lambda_max_att=1e6)), PLANT),
    "drag at the measured velocity and rates": (
        lambda: RobustBackstepping(PLANT, drag="measured"), PLANT),
    "plant without gyroscopic torque": (
        lambda: RobustBackstepping(PLANT),
        PLANT.replace(terms=PLANT.terms.without("gyroscopic"))),
    "conditional adaptation (robust-aw)": (lambda: RobustAntiWindup(PLANT), PLANT),
    "rotor surface effects on (all three, default coefficients)": (
        lambda: RobustBackstepping(PLANT),
        PLANT.replace(water=Water(rotor_effects=RotorEffects(effects=ROTOR_EFFECTS)))),
}  # fmt: skip


def _thrust_shortfall(log) -> float:
    """Share of periods whose delivered collective (the sum of rotor thrusts) differs from the
    law's demanded thrust by more than 1 % (the allocator gave collective away)."""
    demanded = log["wrench"][:, 0]
    delivered = log["rotor_thrust"].sum(axis=1)
    ok = np.isfinite(demanded) & (np.abs(demanded) > 0.1)
    short = np.abs(delivered[ok] - demanded[ok]) > 0.01 * np.abs(demanded[ok])
    return float(short.mean())


DRAWS = 20
STEPS = claims.CLAIMS["settling"].manoeuvres


def main() -> None:
    mans = ("figure8", *STEPS)
    jobs = [j for j in claims.jobs(["tracking", "settling"], DRAWS, 0, claims.SPREADS)
            if j.controller == "robust"]  # fmt: skip
    vehicles, keys = [], []
    for name, (make, plant) in VARIANTS.items():
        for job in jobs:
            v = campaign.vehicle(job)
            own = plant.replace(uncertainty_amplitude=v.params.uncertainty_amplitude,
                                uncertainty_phase=v.params.uncertainty_phase)  # fmt: skip
            vehicles.append(dataclasses.replace(v, controller=make(), params=own))
            keys.append((name, job.manoeuvre))
    outcomes = BatchSimulation(vehicles).run()
    print(f"{DRAWS} draws x {len(mans)} manoeuvres per variant")
    print(
        "| variant | settling mean / worst, median [s] | worst overshoot / excursion, p90 [m] "
        "| runs not settled | figure 8 RMSE, median [m] | collective off by > 1 % [% periods] |"
    )
    print("|---|---|---|---|---|---|")
    for name in VARIANTS:
        settle, over, exc, rmse, short, unsettled = {}, {}, {}, [], [], 0
        for (variant, man), job, o in zip(keys, jobs * len(VARIANTS), outcomes):
            if variant != name:
                continue
            i = job.sample.index
            if o.cause:
                unsettled += man != "figure8"
                settle.setdefault(i, []).append(math.inf)
                continue
            row = segment_metrics(scenarios.get(man), o.log, "robust")[0]
            if man == "figure8":
                rmse.append(row.rmse_m)
                continue
            ok = math.isfinite(row.settling_s)
            unsettled += not ok
            settle.setdefault(i, []).append(row.settling_s if ok else math.inf)
            over[i] = max(over.get(i, 0.0), row.overshoot_m)
            exc[i] = max(exc.get(i, 0.0), row.excursion_m)
            short.append(_thrust_shortfall(o.log))
        mean = np.median([np.mean(v) for v in settle.values()])
        worst = np.median([max(v) for v in settle.values()])
        print(f"| {name} | {mean:.2f} / {worst:.2f} | {np.percentile(list(over.values()), 90):.3f}"
              f" / {np.percentile(list(exc.values()), 90):.3f} | {unsettled} of "
              f"{DRAWS * len(STEPS)} | {np.median(rmse):.4f} | {100 * np.mean(short):.1f} |",
              flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
