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
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from huauv_mj.core.errors import ParameterError
from huauv_mj.sim.log import ROW, Log, row_layout
from huauv_mj.sim.sensing import quat_to_euler

if TYPE_CHECKING:
    from huauv_mj.sim.simulation import Simulation

__all__ = [
    "ROW",
    "SimulationDiverged",
    "loop_rows",
    "divergence",
    "fill",
    "log_every",
    "table_log",
    "progress_bar",
    "python_rows",
    "request_stop",
    "row_layout",
]

_STATE = slice(1, 17)  # pos, quat, euler, vel, omega (the schema: huauv_mj.sim.log.ROW)
_POS = slice(1, 4)

_STOP = {"requested": False}


class SimulationDiverged(RuntimeError):
    """The state became non-finite or left the world. ``time`` and ``cause`` say where and why."""

    def __init__(self, cause: str, time: float) -> None:
        super().__init__(f"simulation diverged at t = {time:.3f} s: {cause}")
        self.cause = cause
        self.time = time


def divergence(finite: bool, pos: list[float], world_limit: float) -> str | None:
    """Why a state with position ``pos`` is a divergence (None: it is not)."""
    if not finite:
        return "non-finite state (NaN or Inf)"
    if max(abs(x) for x in pos) > world_limit:
        return f"left the world (|position| > {world_limit} m)"
    return None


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
    sim: Simulation,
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
    qa, va, ids, steps = sim.qadr, sim.vadr, sim.ctrl_ids, sim.steps
    id_list = ids.tolist()
    gate, horizon = sim.contact_gate, every / sim.rate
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


def loop_rows(sim: Simulation, periods: int, every: int, tables: list, bar: Any) -> None:
    """Step ``periods`` closed-loop periods, appending row tables to ``tables``.

    The state in each row is checked (a row's state is the previous row's end), for the
    vehicle's joint; the last state is checked at the end. A divergence gives the cause and
    time of the first bad row and the rows before it; the data has been stepped on to the
    end of its table of updates.
    """
    m, d, steps, loop = sim.model, sim.data, sim.steps, sim.loop
    assert loop is not None
    loop.start_log(every)
    qa, va, gate = sim.qadr, sim.vadr, sim.contact_gate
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
        check = table[1:] if first else table  # the start state is not checked
        bad = ~np.isfinite(check[:, _STATE]).all(axis=1)
        bad |= (np.abs(check[:, _POS]) > sim.world_limit).any(axis=1)
        if bad.any():
            i = int(np.argmax(bad)) + (1 if first else 0)
            tables.append(table[:i])
            state = table[i, _STATE]
            cause = divergence(bool(np.isfinite(state).all()), state[:3].tolist(), sim.world_limit)
            raise SimulationDiverged(str(cause), float(table[i, 0]))
        tables.append(table)
        first = False
        bar.update(len(table))
    sim.check_state()


def log_every(rate: float, log_rate: float | None) -> int:
    """Control periods per log row for ``log_rate`` [Hz] (None: every period); raises unless
    it divides the control ``rate``."""
    if log_rate is None:
        return 1
    ratio = rate / log_rate if log_rate and math.isfinite(log_rate) else 0.0
    every = round(ratio)
    if every < 1 or abs(ratio - every) > 1e-9 * ratio:
        raise ParameterError(f"log_rate must divide the control rate {rate:g} Hz, got {log_rate!r}")
    return every


def table_log(table: np.ndarray, rotors: int) -> Log:
    """A log whose arrays are views of ``table``'s columns (no copy)."""
    arrays, col = {}, 0
    for key, width in row_layout(rotors):
        arrays[key] = table[:, col] if width == 1 else table[:, col : col + width]
        col += width
    return Log(arrays)


def fill(log: Log, table: np.ndarray) -> None:
    """Write a table of rows (``ROW``'s columns, for the log's rotor count) into ``log``."""
    if not len(table):
        return
    col = 0
    for key, width in row_layout(log["ctrl"].shape[1]):
        block = table[:, col : col + width]
        log.arrays[key][: len(table)] = block[:, 0] if width == 1 else block
        col += width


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
