"""The stepping loops behind :meth:`huauv_mj.sim.simulation.Simulation.run`, and its log rows.

Two loops:

* :func:`python_rows` steps an open-loop run one log row at a time and builds each row in
  Python.
* :func:`loop_rows` steps a closed-loop run: the control loop's update
  (:mod:`huauv_mj.sim.control_update`, inside ``mjcb_control``) writes the rows, so Python steps
  whole tables of updates at once, gates contacts for each, and checks the rows afterwards.

A row (``ROW``) is the state at the start of a logged period, and the commands and forces
applied during its first physics step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from huauv_mj.sim.contact_gate import ContactGate
from huauv_mj.sim.control_loop import ControlLoop
from huauv_mj.sim.episode import SimulationDiverged, final_cause, stretch
from huauv_mj.sim.sensing import quat_to_euler

__all__ = ["OneEngine", "OneVehicle", "loop_rows", "progress_bar", "python_rows", "request_stop"]

_STOP = {"requested": False}


@dataclass(frozen=True)
class OneVehicle:
    """What the loops step: one vehicle's model and data, its free joint's slots (qpos at
    ``qa``, qvel at ``va``) and its rotors' controls, the physics steps per control period
    at ``rate``, its contact gate, the world's half-width and its control loop (or None)."""

    model: mujoco.MjModel
    data: mujoco.MjData
    qa: int
    va: int
    ctrl_ids: np.ndarray
    steps: int
    rate: float
    gate: ContactGate
    world_limit: float
    loop: ControlLoop | None

    def check_state(self) -> None:
        """Raise :class:`SimulationDiverged` if the state is non-finite or out of the world."""
        d = self.data
        cause = final_cause(d.qpos, d.qvel, self.qa, self.world_limit)
        if cause is not None:
            raise SimulationDiverged(cause, d.time)


def _stop_if_requested() -> None:
    """Raise KeyboardInterrupt if a stop was requested, and clear the request: a later run in
    the same process starts afresh."""
    if _STOP["requested"]:
        _STOP["requested"] = False
        raise KeyboardInterrupt


def request_stop(*_args: object) -> None:
    """Ask every running loop to stop at its next row (or table of rows).

    A signal handler for Ctrl-C: a KeyboardInterrupt raised inside a MuJoCo callback does not
    reliably leave ``mj_step``, so the loops raise it themselves, between steps.
    """
    _STOP["requested"] = True


def python_rows(
    sim: OneVehicle,
    fm: Any,
    periods: int,
    every: int,
    command: Callable[[float], Any],
    rows: list,
    bar: Any,
) -> None:
    """Step ``periods`` open-loop periods (``command``: t -> thrusts), appending a row every
    ``every`` to ``rows``."""
    m, d = sim.model, sim.data
    qa, va, ids, steps = sim.qa, sim.va, sim.ctrl_ids, sim.steps
    id_list = ids.tolist()
    gate, horizon = sim.gate, every / sim.rate
    nan3, nan4 = [math.nan] * 3, [math.nan] * 4
    j = 0
    while j < periods:
        if j % every:  # a period between log rows
            d.ctrl[ids] = command(d.time)
            mujoco.mj_step(m, d, nstep=steps)
            j += 1
            continue
        t = d.time
        qpos = d.qpos[qa : qa + 7].tolist()
        qvel = d.qvel[va : va + 6].tolist()
        gate.update(qpos[2], math.hypot(*qvel[:3]), horizon)
        d.ctrl[ids] = command(t)
        mujoco.mj_step(m, d)  # the period's first step: what it applied is logged
        ctrl = d.ctrl.tolist()
        row = [t, *qpos, *quat_to_euler(*qpos[3:]), *qvel]
        row += [ctrl[i] for i in id_list]
        row += fm.effective_thrust
        row.append(fm.density)
        row += fm.disturbance
        row += nan3 + nan3 + nan4
        if steps > 1:
            mujoco.mj_step(m, d, nstep=steps - 1)
        j += 1
        rows.append(row)
        _stop_if_requested()
        sim.check_state()
        bar.update(1)


class OneEngine:
    """One vehicle's :class:`~huauv_mj.sim.episode.Engine`: ``mujoco.mj_step`` on its data,
    its update inside ``mjcb_control``."""

    def __init__(self, sim: OneVehicle) -> None:
        assert sim.loop is not None
        self.sim, self.loop = sim, sim.loop
        self.offset = sim.loop.first_offset(sim.data.time)  # whole periods keep it

    def prepare(self, periods: int) -> int:
        return self.loop.prepare(self.sim.data.time, periods, self.offset)

    def gate(self, k: int) -> None:
        sim, d = self.sim, self.sim.data
        v = d.qvel[sim.va : sim.va + 3]
        sim.gate.update(float(d.qpos[sim.qa + 2]), math.sqrt(float(v @ v)), k / sim.rate)

    def step(self, k: int) -> None:
        mujoco.mj_step(self.sim.model, self.sim.data, nstep=k * self.sim.steps)

    def take_rows(self, j: int) -> np.ndarray:
        return self.loop.take_rows()


def loop_rows(sim: OneVehicle, periods: int, every: int, tables: list, bar: Any) -> None:
    """Step ``periods`` closed-loop periods, appending row tables to ``tables``, a
    :func:`~huauv_mj.sim.episode.stretch` at a time.

    The state in each row is checked (a row's state is the previous row's end), for the
    vehicle's joint; the last state is checked at the end. A divergence gives the cause and
    time of the first bad row and the rows before it; the data has been stepped on to the
    end of its table of updates.
    """
    assert sim.loop is not None
    sim.loop.start_log(every)
    engine, first, j = OneEngine(sim), [True], 0
    while j < periods:
        k, [(_, table, bad)] = stretch(engine, (0,), periods - j, first, sim.world_limit)
        j += k
        _stop_if_requested()
        if bad is not None:
            row, cause = bad
            tables.append(table[:row])
            raise SimulationDiverged(cause, float(table[row, 0]))
        tables.append(table)
        first[0] = False
        bar.update(len(table))
    sim.check_state()


def progress_bar(total: int, enabled: bool, label: str, position: int):
    """A tqdm bar on stderr; it appears only once a run has taken 2 s of wall time (and
    never unless ``enabled``)."""
    from tqdm import tqdm

    return tqdm(
        disable=not enabled,
        total=total,
        unit="period",
        desc=label or None,
        position=position,
        leave=False,
        mininterval=0.5,
        delay=2.0,
    )
