"""Run scenarios and the mission: logs, per-segment metrics, parallel controllers.

``run(**kwargs)`` is the scenario script: it runs one scenario with one controller and
returns a :class:`RunResult`. ``mission(**kwargs)`` is the main job: the figure 8 and the
3000 s mission for each controller, one process per controller, then the tables and plots.
Every file is written atomically (temp file, then rename), so an interrupted run leaves only
whole files behind.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import signal
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

import controllers
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.files import atomic_write
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.vehicles import params_for
from huauv_mj.core.water import Water
from huauv_mj.experiments import metrics as mx
from huauv_mj.experiments import scenarios
from huauv_mj.sim.log import Log
from huauv_mj.sim.simulation import Simulation, request_stop

__all__ = ["RunResult", "mission", "run", "segment_metrics"]

# The mission's log is thinned to 20 Hz (3000 s at 100 Hz would be 70 MB per controller);
# the metrics interpolate between rows, and the figure 8 keeps every control period.
MISSION_LOG_RATE = 20.0


@dataclass
class RunResult:
    log: Log
    metrics: list[mx.Metrics]
    path: Path | None


def _params(uncertainty: bool, water: Water | None, vehicle: str) -> VehicleParams:
    params = params_for(vehicle)
    if water is not None:
        params = params.replace(water=water)
    return params if uncertainty else params.replace(terms=params.terms.without("uncertainty"))


def segment_metrics(scenario: scenarios.Scenario, log: Log, controller: str) -> list[mx.Metrics]:
    """One row per set-point step of ``scenario`` (or one tracking row for the figure 8)."""
    t = log["t"]
    # effort is in newton-seconds: the octorotor's commands are thrusts, the quadrotor's
    # throttles (its delivered thrust is logged)
    effort = (
        log["ctrl"] if log.meta.get("vehicle", "octorotor") == "octorotor" else log["rotor_thrust"]
    )
    if not scenario.segments:
        return [
            mx.tracking_metrics(
                t,
                log["pos"],
                log["ref_pos"],
                euler=log["euler"],
                ctrl=effort,
                manoeuvre=scenario.name,
                controller=controller,
            )
        ]
    rows = []
    segs = scenario.segments
    for i, seg in enumerate(segs):
        end = segs[i + 1].start if i + 1 < len(segs) else t[-1] + 1e-9
        mask = (t >= seg.start - 1e-9) & (t < end)
        if mask.sum() < 2:
            continue
        p0 = np.asarray(segs[i - 1].setpoint if i else scenario.start.pos, float)
        p1 = np.asarray(seg.setpoint, float)
        row = mx.step_metrics(
            t[mask],
            log["pos"][mask, 2],
            seg.start,
            p0[2],
            p1[2],
            y_ref=log["ref_pos"][mask, 2],
            euler=log["euler"][mask],
            ctrl=effort[mask],
            manoeuvre=seg.label,
            controller=controller,
        )
        if np.any(p0[:2] != p1[:2]):  # the step moves in x or y: its 3-D metrics too
            row = replace(row, **mx.step_3d(t[mask], log["pos"][mask], seg.start, p0, p1))
        rows.append(row)
    return rows


def simulation(
    scenario: str,
    controller: str,
    duration: float | None = None,
    seed: int = 0,
    uncertainty: bool = True,
    smooth: bool = False,
    water: Water | None = None,
    vehicle: str = "octorotor",
) -> tuple[scenarios.Scenario, Simulation]:
    """The scenario (cut to ``duration``) and the :class:`Simulation` that :func:`run` runs
    (the viewer steps the same one in slices)."""
    sc = scenarios.get(scenario)
    params = _params(uncertainty, water, vehicle)
    # the law's nominal model is the vehicle's own (Table 1 for the octorotor), whatever the water
    law = controllers.make(controller, params_for(vehicle))  # an unknown name fails here
    if duration is not None:
        sc = sc.truncated(duration)
    sim = Simulation(
        params=params,
        controller=law,
        reference=sc.reference(smooth=smooth),
        seed=seed,
        start=sc.start,
    )
    return sc, sim


def run(
    scenario: str = "air-to-water",
    controller: str = "robust",
    duration: float | None = None,
    out: str | Path | None = None,
    seed: int = 0,
    uncertainty: bool = True,
    smooth: bool = False,
    progress: bool = False,
    position: int = 0,
    log_rate: float | None = None,
    water: Water | None = None,
    vehicle: str = "octorotor",
) -> RunResult:
    """Run ``scenario`` with ``controller``; save ``out/SCENARIO_CONTROLLER.npz`` if ``out``.

    ``position`` places the progress bar (one line per parallel worker); ``log_rate``
    [Hz] thins the log (default: a row per control period); ``water`` the immersion, waves
    and current (default: the vehicle's own, in still water); ``vehicle`` "octorotor" (the
    paper's) or "quadrotor" (:mod:`huauv_mj.core.vehicles`).
    """
    sc, sim = simulation(scenario, controller, duration, seed, uncertainty, smooth, water, vehicle)
    water = sim.params.water
    log = sim.run(
        sc.duration,
        progress=progress,
        label=f"{sc.name} {controller}",
        position=position,
        log_rate=log_rate,
    )
    log.meta["vehicle"] = vehicle
    log.meta.update(
        scenario=sc.name,
        uncertainty=str(uncertainty),
        smooth=str(smooth),
        seed=str(seed),
        log_rate=str(log_rate or sim.rate),
        vehicle=vehicle,
        immersion=water.immersion,
        waves=repr([tuple(w.__dict__.values()) for w in water.waves]),
        current=repr((water.current, water.current_shear)),
    )
    stem = f"{sc.name}_{controller}" + ("" if vehicle == "octorotor" else f"_{vehicle}")
    path = log.save(Path(out) / f"{stem}.npz") if out is not None else None
    return RunResult(log, segment_metrics(sc, log, controller), path)


def _mission_job(
    controller: str,
    duration: float,
    out: str,
    seed: int,
    uncertainty: bool,
    smooth: bool,
    position: int,
    progress: bool,
    water: Water | None = None,
    vehicle: str = "octorotor",
) -> list[dict]:
    """One controller's figure 8 and mission (a worker process)."""
    common = dict(
        controller=controller,
        out=out,
        seed=seed,
        uncertainty=uncertainty,
        smooth=smooth,
        progress=progress,
        position=position,
        water=water,
        vehicle=vehicle,
    )
    fig8_duration = min(duration, scenarios.SCENARIOS["figure8"].duration)
    rows = run("figure8", duration=fig8_duration, **common).metrics  # type: ignore[arg-type]
    rows += run("mission", duration=duration, log_rate=MISSION_LOG_RATE, **common).metrics  # type: ignore[arg-type]
    return [asdict(r) for r in rows]


def worker_init() -> None:
    """Ctrl-C in a worker stops its simulation at the next log row (see ``request_stop``)."""
    signal.signal(signal.SIGINT, request_stop)


def check_writable(out: str | Path) -> Path:
    """Create ``out`` and prove it writable, before any simulation starts (ParameterError)."""
    path = Path(out)
    try:
        path.mkdir(parents=True, exist_ok=True)
        atomic_write(path / ".write-test", lambda f: f.write(b"ok")).unlink()
    except OSError as exc:
        raise ParameterError(f"--out {path}: cannot write there ({exc.strerror or exc})") from None
    return path


SPAWN_GUARD = (
    "a worker process died: the mission runs one spawned process per controller, and each "
    "imports the script that called it; in a script, call it under "
    'if __name__ == "__main__":'
)


def mission(
    controllers_: Sequence[str] = controllers.PAPER_CONTROLLERS,
    duration: float = scenarios.MISSION_DURATION,
    out: str | Path = "results/mission",
    seed: int = 0,
    uncertainty: bool = True,
    smooth: bool = False,
    progress: bool = True,
    jobs: int | None = None,
    water: Water | None = None,
    vehicle: str = "octorotor",
) -> list[mx.Metrics]:
    """The main job: figure 8 + mission per controller in parallel, then tables and plots."""
    names = list(dict.fromkeys(controllers_))
    for name in names:
        controllers.make(name)
    if not names:
        raise ParameterError("no controllers given")
    scenarios.SCENARIOS["mission"].truncated(duration)  # validates duration
    path = check_writable(out)
    workers = max(1, min(len(names), jobs or len(names)))  # one process per controller
    ctx = multiprocessing.get_context("spawn")
    rows: dict[str, list[dict]] = {}
    with concurrent.futures.ProcessPoolExecutor(
        workers, mp_context=ctx, initializer=worker_init
    ) as pool:
        futures = {
            pool.submit(
                _mission_job,
                name,
                duration,
                str(path),
                seed,
                uncertainty,
                smooth,
                i,
                progress,
                water,
                vehicle,
            ): name
            for i, name in enumerate(names)
        }
        try:
            for fut in concurrent.futures.as_completed(futures):
                rows[futures[fut]] = fut.result()
        except concurrent.futures.process.BrokenProcessPool as exc:
            pool.shutdown(wait=True, cancel_futures=True)
            raise RuntimeError(SPAWN_GUARD) from exc
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
    table = [mx.Metrics(**r) for name in names for r in rows[name]]
    table.sort(
        key=lambda m: (m.start_s if m.manoeuvre != "figure8" else -1.0, names.index(m.controller))
    )
    atomic_write(path / "metrics.csv", lambda f: f.write(mx.to_csv(table).encode()))
    atomic_write(path / "metrics.md", lambda f: f.write(mx.to_markdown(table).encode()))
    from huauv_mj.experiments import plots

    tail = "" if vehicle == "octorotor" else f"_{vehicle}"
    logs = {name: Log.load(path / f"mission_{name}{tail}.npz") for name in names}
    fig8 = {name: Log.load(path / f"figure8_{name}{tail}.npz") for name in names}
    plots.write_all(path, logs, fig8, scenarios.SCENARIOS["mission"].truncated(duration))
    return table
