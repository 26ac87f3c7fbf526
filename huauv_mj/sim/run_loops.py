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
from huauv_mj.sim.episode import SimulationDiverged, final_cause, first_bad_row
from huauv_mj.sim.sensing import quat_to_euler

__all__ = ["OneVehicle", "loop_rows", "progress_bar", "python_rows", "request_stop"]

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


def loop_rows(sim: OneVehicle, periods: int, every: int, tables: list, bar: Any) -> None:
    """Step ``periods`` closed-loop periods, appending row tables to ``tables``.

    The state in each row is checked (a row's state is the previous row's end), for the
    vehicle's joint; the last state is checked at the end. A divergence gives the cause and
    time of the first bad row and the rows before it; the data has been stepped on to the
    end of its table of updates.
    """
    m, d, steps, loop = sim.model, sim.data, sim.steps, sim.loop
    assert loop is not None
    loop.start_log(every)
    qa, va, gate = sim.qa, sim.va, sim.gate
    first = True
    offset = loop.first_offset(d.time)  # whole periods keep it for every table
    j = 0
    while j < periods:
        k = loop.prepare(d.time, periods - j, offset)
        v = d.qvel[va : va + 3]
        gate.update(float(d.qpos[qa + 2]), math.sqrt(float(v @ v)), k / sim.rate)
        mujoco.mj_step(m, d, nstep=k * steps)
        j += k
        _stop_if_requested()
        table = loop.take_rows()
        bad = first_bad_row(table, first, sim.world_limit)
        if bad is not None:
            row, cause = bad
            tables.append(table[:row])
            raise SimulationDiverged(cause, float(table[row, 0]))
        tables.append(table)
        first = False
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
