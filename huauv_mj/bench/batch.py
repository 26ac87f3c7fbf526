"""``huauv bench``'s batch figures: closed-loop vehicles on mujoco.batch, and a campaign.

* :func:`batch_rates`: vehicle steps per second of :class:`~huauv_mj.sim.batch.BatchSimulation`
  in closed loop (robust backstepping on the water-to-air takeoff), for N vehicles on 1 and
  2 threads, beside MuJoCo's own ``mujoco.batch`` of the same plants, in interleaved rounds;
* :func:`sweep_wall`: the wall time of ``huauv sweep --samples 200`` (the README's campaign)
  on the batch backend and on the process pool (``--backend local``), in a temporary
  folder, and the campaign's plant floor: the seconds its own plants' ``mujoco.batch`` steps
  took on each core inside the same run (:mod:`huauv_mj.sim.profile`);
* :func:`plant_scaling`: the campaign's plants open loop (:func:`replay`: each re-seated on
  its run's logged state every period, with its logged commands) on 1 and on 2 threads.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

__all__ = ["batch_rates", "memory_bandwidth", "plant_scaling", "replay", "sweep_wall"]

CONTROLLERS, MANOEUVRES = ("pid", "robust"), ("water-to-air", "surface-to-air")


def batch_rates(sizes: tuple[int, ...] = (64, 256), duration: float = 2.0, rounds: int = 4) -> dict:
    """Closed-loop vehicle steps per second of N vehicles on 1 and on 2 threads, beside
    MuJoCo's own ``mujoco.batch`` of the same plants from the same start, the hover
    keyframe's command held (no controller and nothing of ours between its steps: the
    machine's own two-core scaling for this work; its rates are of another trajectory), in
    ``rounds`` interleaved rounds (:func:`~huauv_mj.bench.fluid.rounds_of`). The rates are
    each configuration's best round; a scaling is the median of its rounds' own 2-thread
    over 1-thread ratios (:func:`~huauv_mj.bench.fluid.median_ratio`). Also a world's
    bytes: its MjData's arrays (all of them, an upper bound of what a step touches) and the
    stack a step used, and the plant model they share."""
    import mujoco
    import numpy as np

    from huauv_mj.bench.fluid import median_ratio
    from huauv_mj.core.params import VehicleParams
    from huauv_mj.sim.batch import plant_model

    rates: dict[str, dict[str, float]] = {}
    scaling: dict[str, float] = {}
    own: dict[str, float] = {}
    for n in sizes:
        seen = _size_rounds(n, duration, rounds)
        rates[str(n)] = {name: max(v) for name, v in seen.items()}
        scaling[str(n)] = median_ratio(seen["2_thread"], seen["1_thread"])
        own[str(n)] = median_ratio(seen["mujoco_2_thread"], seen["mujoco_1_thread"])
    plant = plant_model(VehicleParams())
    plant.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    data = mujoco.MjData(plant)
    mujoco.mj_step(plant, data, nstep=10)
    fields = (getattr(data, k, None) for k in dir(data) if not k.startswith("_"))
    arrays = sum(a.nbytes for a in fields if isinstance(a, np.ndarray))
    return {"batch_steps_per_s": rates, "batch_thread_scaling": scaling,
            "batch_mujoco_thread_scaling": own,
            "batch_world_bytes": int(arrays + data.maxuse_stack),
            "batch_model_bytes": int(plant.nbuffer)}  # fmt: skip


def _size_rounds(n: int, duration: float, rounds: int) -> dict[str, list[float]]:
    """:func:`batch_rates`' four configurations for ``n`` vehicles, steps/s round by round,
    by key (``1_thread``, ``2_thread``, ``mujoco_1_thread``, ``mujoco_2_thread``)."""
    import mujoco
    from mujoco import batch as mj_batch

    from huauv_mj.bench.fluid import rounds_of
    from huauv_mj.core.vehicles import info
    from huauv_mj.experiments import scenarios
    from huauv_mj.physics import native
    from huauv_mj.sim.batch import BatchSimulation, Vehicle, plant_model
    from huauv_mj.sim.episode import place

    sc = scenarios.get("water-to-air")
    vehicles = [Vehicle("robust", sc.reference(), duration, start=sc.start, seed=i)
                for i in range(n)]  # fmt: skip
    sims = {t: BatchSimulation(vehicles, nthread=t) for t in (1, 2)}
    steps = round(duration / sims[1].timestep)  # each vehicle's physics steps
    plant = plant_model(vehicles[0].params)
    plant.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    joint = plant.joint(info(vehicles[0].params).joint)
    qa, va = int(joint.qposadr[0]), int(joint.dofadr[0])
    bare = {t: mj_batch.Batch(plant, n, t, persistent=True) for t in (1, 2)}
    for sim in sims.values():
        sim.run()  # compiled (or loaded) before timing

    def rate(kind: str, t: int) -> float:
        if kind == "ours":
            start = time.perf_counter()
            sims[t].run()
            return n * steps / (time.perf_counter() - start)
        b = bare[t]
        b.reset(keyframe=plant.key("hover").id, stage=mujoco.mjtStage.mjSTAGE_NONE)  # its ctrl
        qpos, qvel = b.bind("qpos"), b.bind("qvel")
        for j in range(n):  # from the closed loop's start
            place(qpos[j], qvel[j], qa, va, sc.start)
        b.forward()
        with native.profiler_suspended():  # as BatchSimulation steps
            start = time.perf_counter()
            b.step(None, nstep=steps)
            return n * steps / (time.perf_counter() - start)

    seen = rounds_of([(k, t) for k in ("ours", "mujoco") for t in (1, 2)], rounds, rate)
    return {(f"{t}_thread" if k == "ours" else f"mujoco_{t}_thread"): v
            for (k, t), v in seen.items()}  # fmt: skip


def sweep_wall(samples: int = 200, floor_us_per_step: float | None = None) -> dict:
    """Wall time of the campaign on the batch backend and on the process pool, and its ratio
    to the plants' own floor: the CPU seconds its own ``mujoco.batch`` steps took on each
    core, measured inside the same run (:mod:`huauv_mj.sim.profile`'s physics, over the
    cores), the shares of the rest beside it, and that floor over the pool's wall (the
    backend ratio of a batch with nothing but its physics); with ``floor_us_per_step``,
    its ratio to the two-core floor without the fluid (its physics steps times MuJoCo's
    share of a step, over two cores)."""
    import os

    from huauv_mj.experiments import campaign, sweep
    from huauv_mj.sim.profile import Profile

    walls, prof = {}, Profile(os.cpu_count() or 1)
    with tempfile.TemporaryDirectory() as tmp:
        for backend in ("batch", "local"):
            start = time.perf_counter()
            records = sweep.run_sweep(samples, CONTROLLERS, MANOEUVRES,
                                      dict(campaign.DEFAULT_SPREADS), Path(tmp) / backend,
                                      backend=backend, progress=False,
                                      profile=prof if backend == "batch" else None)  # fmt: skip
            walls[backend] = time.perf_counter() - start
            if backend == "batch":
                report = prof.report()
    wall = walls["batch"]
    steps = len(records) * 60_000  # 60 s each at 1 kHz
    out = {"sweep_samples": samples, "sweep_runs": len(records), f"sweep_{samples}_wall_s": wall,
           "sweep_local_wall_s": walls["local"],
           "sweep_backend_ratio": wall / walls["local"]}  # fmt: skip
    floor = report["seconds"]["physics"] / report["lanes"]
    out["sweep_plant_floor_s"] = floor
    out["sweep_plant_floor_ratio"] = wall / floor
    # the backend ratio a batch that spent nothing beyond its plants' steps would reach
    out["sweep_backend_bound"] = floor / walls["local"]
    out |= {f"sweep_share_{k}": v for k, v in report["shares"].items()}
    out["sweep_share_other"] = report["other_share"]
    if floor_us_per_step is not None:
        bare = steps * floor_us_per_step * 1e-6 / 2
        out["sweep_floor_s"] = bare
        out["sweep_floor_ratio"] = wall / bare
    return out


def plant_scaling(samples: int = 16, duration: float = 10.0, repeats: int = 2) -> dict:
    """The campaign's plants open loop (:func:`replay`, ``samples`` x 4 runs of ``duration``
    s) on 1 and on 2 threads, best of ``repeats`` each, in turn: their 2-thread scaling,
    beside the closed loop's (:func:`batch_rates`)."""
    from huauv_mj.experiments import campaign
    from huauv_mj.sim.batch import BatchSimulation

    jobs = [campaign.Job(campaign.draw(i, 0, dict(campaign.DEFAULT_SPREADS)), c, m, duration)
            for i in range(samples) for c in CONTROLLERS for m in MANOEUVRES]  # fmt: skip
    vehicles = [campaign.vehicle(job) for job in jobs]
    sim = BatchSimulation(vehicles)
    logs = [o.log for o in sim.run()]
    best = {1: float("inf"), 2: float("inf")}
    for _ in range(repeats):
        for t in best:
            best[t] = min(best[t], replay(vehicles, logs, sim.steps, t)[0])
    return {"plant_runs": len(jobs), "plant_1_thread_s": best[1], "plant_2_thread_s": best[2],
            "plant_thread_scaling": best[1] / best[2]}  # fmt: skip


def replay(vehicles, logs, steps: int, nthread: int = 2):
    """(seconds of stepping, each vehicle's qpos at the end, the largest gap [m] between a
    period's stepped position and its log's next row): ``vehicles``' plants stepped open loop,
    each control period from its log's state (position, attitude, velocities) with its log's
    command. Re-seated every period, the plants stay on their runs' trajectories, which the
    rotor commands alone would not hold them to over a minute."""
    import mujoco
    import numpy as np
    from mujoco import batch as mj_batch

    from huauv_mj.core.vehicles import info
    from huauv_mj.sim.batch import layout_key, plant_model

    groups: dict[tuple, list[int]] = {}
    models = []
    for i, v in enumerate(vehicles):
        model = plant_model(v.params)
        model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        models.append(model)
        groups.setdefault(layout_key(model), []).append(i)
    total, gap, final = 0.0, 0.0, [None] * len(vehicles)
    for ids in groups.values():
        ms = [models[i] for i in ids]
        batch = mj_batch.Batch(ms[0], len(ids), nthread, persistent=True)
        batch.set_models(ms)
        qpos, qvel, ctrl = (batch.bind(k) for k in ("qpos", "qvel", "ctrl"))
        rotors = [int(ms[0].actuator(n).id) for n in info(vehicles[ids[0]].params).rotors]
        rows = np.array([len(logs[i]["t"]) for i in ids])
        n = int(rows.max())
        commands = np.zeros((len(ids), n, len(rotors)))
        states = np.zeros((len(ids), n, 13))  # qpos[:7], qvel[:6] of each row
        for j, i in enumerate(ids):
            log = logs[i]
            commands[j, : rows[j]] = log["ctrl"]
            states[j, : rows[j]] = np.hstack([log[k] for k in ("pos", "quat", "vel", "omega")])
        qpos[:, :7], qvel[:, :6] = states[:, 0, :7], states[:, 0, 7:]
        batch.forward()
        start = time.perf_counter()
        for k in range(n):
            live = rows > k
            ctrl[:, rotors] = commands[:, k]
            qpos[live, :7], qvel[live, :6] = states[live, k, :7], states[live, k, 7:]
            ids_ = None if live.all() else np.flatnonzero(live).astype(np.int32)
            batch.step(ids_, nstep=steps)
            ahead = rows > k + 1
            if ahead.any():
                off = qpos[ahead, :3] - states[ahead, k + 1, :3]
                gap = max(gap, float(np.abs(off).max()))
        total += time.perf_counter() - start
        for j, i in enumerate(ids):
            final[i] = np.array(qpos[j])
    return total, final, gap


def memory_bandwidth(mib: int = 256, repeats: int = 5) -> dict:
    """The machine's memory bandwidth in GB/s on 1 and on 2 threads, as STREAM's add counts
    it (``a = b + c`` over arrays of ``mib`` MiB, far beyond the caches: 3 arrays' bytes
    moved; numpy's loop runs without Python's lock), each thread on arrays of its own,
    best of ``repeats``."""
    import threading

    import numpy as np

    n = mib * 2**20 // 8
    arrays = [[np.ones(n), np.ones(n), np.ones(n)] for _ in range(2)]
    out = {}
    for t in (1, 2):
        best = float("inf")
        for _ in range(repeats):
            gate = threading.Barrier(t + 1)

            def add(k: int, gate: threading.Barrier = gate) -> None:
                a, b, c = arrays[k]
                gate.wait()
                np.add(b, c, out=a)

            threads = [threading.Thread(target=add, args=(k,)) for k in range(t)]
            for th in threads:
                th.start()
            gate.wait()
            start = time.perf_counter()
            for th in threads:
                th.join()
            best = min(best, time.perf_counter() - start)
        out[f"{t}_thread"] = t * 3 * n * 8 / best / 1e9
    return {"memory_bandwidth_gb_s": out}
