"""A vehicle's run, its pipeline and its rules, written once for one vehicle and for many.

The stepping engine differs (:class:`~huauv_mj.sim.run_loops.OneEngine`: ``mujoco.mj_step``
on one ``MjData``; :class:`~huauv_mj.sim.batch_parts.Part`: ``mujoco.batch``); what a run
does with each vehicle does not, and lives here, over plain arrays:

1. :func:`place`: each vehicle at its :class:`Start`, t = 0;
2. :func:`stretch`, the table of contents of a run, repeated until the vehicles are through:
   the engine tabulates the next control periods' references (``prepare``), gates contacts
   (:meth:`~huauv_mj.sim.contact_gate.ContactGate.far`: whether a vehicle can touch the
   floor in the time ahead), steps them with the control updates inside (``step``) and hands
   each vehicle's rows back (``take_rows``), and :func:`first_bad_row` checks them;
3. :func:`final_cause`: the last state checked at the end;
4. :func:`assemble`: the log, from the stretches' rows, with :func:`meta`.

A run that diverges stops with :class:`SimulationDiverged` (one vehicle) or an outcome with
its cause and time (a batch), and the rows before it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from huauv_mj.core.errors import ParameterError
from huauv_mj.sim.log import Log, row_layout, row_width, table_log

__all__ = [
    "POS",
    "STATE",
    "Engine",
    "SimulationDiverged",
    "Start",
    "assemble",
    "divergence",
    "final_cause",
    "first_bad_row",
    "meta",
    "place",
    "stretch",
]


def _columns(first: str, last: str) -> slice:
    """The columns of a row from key ``first`` to key ``last`` (the schema: ROW; the state
    comes before the per-rotor columns, so any rotor count gives the same)."""
    col, start = 0, 0
    for key, width in row_layout(8):
        if key == first:
            start = col
        col += width
        if key == last:
            return slice(start, col)
    raise KeyError(last)


STATE = _columns("pos", "omega")  # pos, quat, euler, vel, omega: what a row checks
POS = _columns("pos", "pos")


@dataclass(frozen=True)
class Start:
    """Initial state: CoM position, world velocity, quaternion (w x y z), body rates."""

    pos: tuple[float, float, float] = (0.0, 0.0, 2.0)
    vel: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("pos", "vel", "quat", "omega"):
            if not all(math.isfinite(v) for v in getattr(self, name)):
                raise ParameterError(f"start {name} must be finite, got {getattr(self, name)!r}")


class SimulationDiverged(RuntimeError):
    """The state became non-finite or left the world. ``time`` and ``cause`` say where and why."""

    def __init__(self, cause: str, time: float) -> None:
        super().__init__(f"simulation diverged at t = {time:.3f} s: {cause}")
        self.cause = cause
        self.time = time


def place(qpos: np.ndarray, qvel: np.ndarray, qa: int, va: int, start: Start) -> None:
    """Write ``start`` into a vehicle's free joint (its qpos at ``qa``, qvel at ``va``),
    the quaternion normalised."""
    q = np.asarray(start.quat, dtype=float)
    qpos[qa : qa + 7] = (*start.pos, *(q / np.linalg.norm(q)))
    qvel[va : va + 6] = (*start.vel, *start.omega)


def divergence(finite: bool, pos: list[float], world_limit: float) -> str | None:
    """Why a state with position ``pos`` is a divergence (None: it is not)."""
    if not finite:
        return "non-finite state (NaN or Inf)"
    if max(abs(x) for x in pos) > world_limit:
        return f"left the world (|position| > {world_limit} m)"
    return None


def first_bad_row(table: np.ndarray, first: bool, world_limit: float) -> tuple[int, str] | None:
    """The first row of ``table`` whose state diverged: its index and the cause (None: no
    row did). A row's state is the previous row's end; the run's very first row (``first``)
    is its start, not checked."""
    check = table[1:] if first else table
    state = check[:, STATE]
    if np.isfinite(state).all() and np.abs(check[:, POS]).max(initial=0.0) <= world_limit:
        return None  # the common case, in two passes
    bad = ~np.isfinite(state).all(axis=1) | (np.abs(check[:, POS]) > world_limit).any(axis=1)
    row = int(np.argmax(bad)) + (1 if first else 0)
    s = table[row, STATE]
    return row, str(divergence(bool(np.isfinite(s).all()), s[:3].tolist(), world_limit))


def final_cause(qpos: np.ndarray, qvel: np.ndarray, qa: int, world_limit: float) -> str | None:
    """Why a run's last state (the vehicle's data's whole qpos and qvel, its joint's
    position at ``qa``) is a divergence (None: it is not)."""
    finite = math.isfinite(sum(qpos.tolist()) + sum(qvel.tolist()))
    return divergence(finite, qpos[qa : qa + 3].tolist(), world_limit)


def meta(controller: str, rate: float, timestep: float) -> dict[str, str]:
    """A log's metadata: its controller's name, the control rate and the physics step."""
    return {"controller": controller, "rate": str(rate), "timestep": str(timestep)}


def assemble(tables: list[np.ndarray], rotors: int, info: dict[str, str]) -> Log:
    """The log of a run from its stretches' row tables (the columns of
    :data:`~huauv_mj.sim.log.ROW` for ``rotors`` rotors), with metadata ``info``."""
    table = np.concatenate(tables) if tables else np.zeros((0, row_width(rotors)))
    log = table_log(table, rotors)
    log.meta = dict(info)
    return log


class Engine(Protocol):
    """What steps the vehicles of a run: one ``MjData`` or a ``mujoco.batch``."""

    def prepare(self, periods: int) -> int:
        """Tabulate the live vehicles' next updates, at most ``periods``; how many."""

    def gate(self, k: int) -> None:
        """Contacts off on a model while no live vehicle on it can touch the floor in the
        next ``k`` control periods, on otherwise."""

    def step(self, k: int) -> None:
        """Step the live vehicles ``k`` control periods, their updates inside the steps."""

    def take_rows(self, j: int) -> np.ndarray:
        """Vehicle ``j``'s rows since the last call (an array of ROW's columns)."""


def stretch(
    engine: Engine, live: Sequence[int], periods: int, first: Sequence[bool], world_limit: float
) -> tuple[int, list[tuple[int, np.ndarray, tuple[int, str] | None]]]:
    """One stretch of a run: up to ``periods`` control periods of the vehicles ``live``.

    Returns how many periods it stepped and, per live vehicle, its rows and the first that
    diverged (:func:`first_bad_row`; ``first[j]``: vehicle j's rows start its run).
    """
    k = engine.prepare(periods)
    engine.gate(k)
    engine.step(k)
    checked = []
    for j in live:
        table = engine.take_rows(j)
        checked.append((j, table, first_bad_row(table, first[j], world_limit)))
    return k, checked
