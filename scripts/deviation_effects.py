"""The measured effect of each of our deviations from the paper (the README's deviations table).

Robust backstepping flies the 3000 s mission and the figure 8 once as built, and once with
each deviation undone (or, for the rotor-momentum terms that its F(.) leaves out, with the
plant's gyroscopic torque removed: what cancelling them exactly could change at most). All
variants run together on mujoco.batch. Printed per variant: the mission's worst and mean 2 %
settling time over its eight steps, its worst first-peak overshoot and worst excursion, the
figure 8's RMSE, and, for the allocation's priority, the share of control periods in which
the delivered collective thrust falls short of the demanded one by more than 1 %.

Run: ``.venv/bin/python scripts/deviation_effects.py`` (about a minute on 2 cores).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from controllers import RobustAntiWindup, RobustBackstepping
from controllers.tuning import BacksteppingGains
from huauv_mj import scenarios
from huauv_mj.batch import BatchSimulation, Vehicle
from huauv_mj.experiments import segment_metrics
from huauv_mj.params import VehicleParams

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
}  # fmt: skip


def _thrust_shortfall(log) -> float:  # noqa: ANN001
    """Share of periods whose delivered collective (sum of rotor thrusts along body z) is more
    than 1 % below the law's demanded thrust (the allocator gave collective away)."""
    demanded = log["wrench"][:, 0]
    delivered = log["rotor_thrust"].sum(axis=1)
    ok = np.isfinite(demanded) & (np.abs(demanded) > 0.1)
    short = np.abs(delivered[ok] - demanded[ok]) > 0.01 * np.abs(demanded[ok])
    return float(short.mean())


def main() -> None:
    mission, fig8 = scenarios.get("mission"), scenarios.get("figure8")
    vehicles = []
    for make, params in VARIANTS.values():
        vehicles.append(Vehicle(make(), mission.reference(), mission.duration, params,
                                mission.start))  # fmt: skip
        vehicles.append(Vehicle(make(), fig8.reference(), fig8.duration, params, fig8.start))
    outcomes = BatchSimulation(vehicles).run()
    print("| variant | mission settling worst / mean [s] | worst overshoot [m] | "
          "worst excursion [m] | figure 8 RMSE [m] | collective short [% periods] |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for k, name in enumerate(VARIANTS):
        m, f = outcomes[2 * k], outcomes[2 * k + 1]
        if m.cause or f.cause:
            bad = m if m.cause else f
            print(f"| {name} | diverged: {bad.cause} at {bad.time:.1f} s | | | | |")
            continue
        rows = segment_metrics(mission, m.log, "robust")
        settle = [r.settling_s if math.isfinite(r.settling_s) else math.inf for r in rows]
        rmse = segment_metrics(fig8, f.log, "robust")[0].rmse_m
        print(f"| {name} | {max(settle):.2f} / {np.mean(settle):.2f} | "
              f"{max(r.overshoot_m for r in rows):.3f} | {max(r.excursion_m for r in rows):.3f} | "
              f"{rmse:.4f} | {100 * _thrust_shortfall(m.log):.1f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
