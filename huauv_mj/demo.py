"""The main job until the mission exists: a dive from air to water, with a plain report."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from controllers import Reference
from huauv_mj.params import VehicleParams
from huauv_mj.simulation import Simulation, Start

__all__ = ["dive"]

START_Z = 2.0
TARGET_Z = -2.0


def dive(
    controller: str = "robust",
    duration: float = 30.0,
    uncertainty: bool = True,
    seed: int = 0,
    out: Path | None = None,
    progress: bool = False,
) -> str:
    """Step the set point from z = +2 m to z = -2 m; return a report (and save the log)."""
    params = VehicleParams()
    if not uncertainty:
        params = params.replace(terms=params.terms.without("uncertainty"))
    target = Reference((0.0, 0.0, TARGET_Z))
    sim = Simulation(
        params=params,
        controller=controller,
        reference=lambda t: target,
        seed=seed,
        start=Start(pos=(0.0, 0.0, START_Z)),
    )
    log = sim.run(duration, progress=progress)
    path = log.save(out / f"dive_{controller}.npz") if out is not None else None
    t, z = log["t"], log["pos"][:, 2]
    lines = [f"dive with {controller}: z {START_Z:+.1f} m -> {TARGET_Z:+.1f} m over {duration:g} s"]
    below = np.flatnonzero(z < 0.0)
    if below.size:
        k = below[0]
        lines.append(
            f"  crossed the surface at t = {t[k]:.2f} s, descending {-log['vel'][k, 2]:.2f} m/s"
        )
    else:
        lines.append("  never crossed the surface")
    lines.append(
        f"  density at the CoM: {log['density'][0]:.2f} -> {log['density'][-1]:.1f} kg/m^3"
    )
    peak = np.abs(log["rotor_thrust"]).max(axis=0)
    lines.append(
        f"  peak effective thrust: aerial {peak[:4].max():.2f} N, screws {peak[4:].max():.2f} N"
    )
    lines.append(f"  deepest point: z = {z.min():+.3f} m (overshoot {TARGET_Z - z.min():.3f} m)")
    err = np.linalg.norm(log["pos"][-1] - (0.0, 0.0, TARGET_Z))
    tilt = np.degrees(np.abs(log["euler"][:, :2]).max())
    lines.append(f"  final position error {100 * err:.1f} cm; largest tilt {tilt:.1f} deg")
    if path is not None:
        lines.append(f"  log: {path}")
    return "\n".join(lines)
