"""``huauv bench``'s batch figures: closed-loop vehicles on mujoco.batch, and a campaign.

* :func:`batch_rates`: vehicle steps per second of :class:`~huauv_mj.sim.batch.BatchSimulation`
  in closed loop (robust backstepping on the water-to-air takeoff), for N vehicles on 1 and
  2 threads, best of ``repeats`` runs interleaved;
* :func:`sweep_wall`: the wall time of ``huauv sweep --samples 200`` (the README's campaign)
  on the batch backend, in a temporary folder.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

__all__ = ["batch_rates", "sweep_wall"]


def batch_rates(
    sizes: tuple[int, ...] = (64, 256), duration: float = 2.0, repeats: int = 2
) -> dict:
    from huauv_mj.experiments import scenarios
    from huauv_mj.sim.batch import BatchSimulation, Vehicle

    sc = scenarios.get("water-to-air")
    rates: dict[str, dict[str, float]] = {}
    scaling: dict[str, float] = {}
    for n in sizes:
        vehicles = [Vehicle("robust", sc.reference(), duration, start=sc.start, seed=i)
                    for i in range(n)]  # fmt: skip
        sims = {t: BatchSimulation(vehicles, nthread=t) for t in (1, 2)}
        best = {1: 0.0, 2: 0.0}
        for _ in range(repeats):
            for t, sim in sims.items():
                start = time.perf_counter()
                sim.run()
                best[t] = max(best[t], n * duration * 1000 / (time.perf_counter() - start))
        rates[str(n)] = {f"{t}_thread": v for t, v in best.items()}
        scaling[str(n)] = best[2] / best[1]
    return {"batch_steps_per_s": rates, "batch_thread_scaling": scaling}


def sweep_wall(samples: int = 200, floor_us_per_step: float | None = None) -> dict:
    """Wall time of the campaign; with ``floor_us_per_step``, its ratio to the two-core floor
    (its physics steps times MuJoCo's share of a step, over two cores)."""
    from huauv_mj.experiments import campaign, sweep

    controllers, manoeuvres = ("pid", "robust"), ("water-to-air", "surface-to-air")
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        records = sweep.run_sweep(samples, controllers, manoeuvres,
                                  dict(campaign.DEFAULT_SPREADS), Path(tmp) / "sweep",
                                  progress=False)  # fmt: skip
        wall = time.perf_counter() - start
    steps = len(records) * 60_000  # 60 s each at 1 kHz
    out = {"sweep_samples": samples, "sweep_runs": len(records), f"sweep_{samples}_wall_s": wall}
    if floor_us_per_step is not None:
        floor = steps * floor_us_per_step * 1e-6 / 2
        out["sweep_floor_s"] = floor
        out["sweep_floor_ratio"] = wall / floor
    return out
