"""How :class:`~huauv_mj.sim.batch.BatchSimulation` steps its vehicles: the vehicles whose
models share an MjData layout in one persistent ``mujoco.batch`` (:class:`Part`), run from
their starts to their ends.

A vehicle whose update is compiled runs it inside the batch's steps, in ``mjcb_control``,
as :class:`~huauv_mj.sim.simulation.Simulation` does: the rate divider finds it from its
data (:class:`~huauv_mj.physics.native.BatchVehicle`), so a call steps every such vehicle
through up to :data:`~huauv_mj.sim.control_loop.REF_MAX` control periods with no Python in
between. Without it (a law run in Python, or no compiled divider) the vehicles are stacked
per law (:class:`Group`) and updated between steps, one call per group and period."""

from __future__ import annotations

import ctypes
import math
import time
from collections.abc import Generator
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from mujoco import batch as mj_batch

from huauv_mj.physics import native
from huauv_mj.sim import control_update, python_law
from huauv_mj.sim.contact_gate import ContactGate
from huauv_mj.sim.control_loop import REF_MAX, ControlLoop, ControlLoopError
from huauv_mj.sim.episode import Start, assemble, final_cause, meta, place, stretch
from huauv_mj.sim.log import Log
from huauv_mj.sim.profile import Profile

__all__ = ["Group", "Outcome", "Part", "Plan"]

# a part's clocks (huauv_mj.sim.profile.CATEGORIES): the contact gate's set_models is
# "compile", what it spends between the steps is its own
_CLOCKS = ("compile", "references", "control", "physics", "checks", "logs")


@dataclass
class Outcome:
    """A vehicle's log, and where it diverged (``cause`` None: it ran to the end)."""

    log: Log
    cause: str | None = None
    time: float | None = None


@dataclass(frozen=True)
class Plan:
    """What a part runs, fixed for the batch: per vehicle its model, control loop, entry
    for the rate divider (or None: updated between steps), start, duration, body and joint
    names; and the batch's control rate, physics steps per period and timestep, world
    half-width and profile (or None)."""

    models: tuple[mujoco.MjModel, ...]
    loops: tuple[ControlLoop, ...]
    entries: tuple[Any, ...] | None
    starts: tuple[Start, ...]
    durations: tuple[float, ...]
    bodies: tuple[str, ...]
    joints: tuple[str, ...]
    rate: float
    steps: int
    timestep: float
    world_limit: float
    profile: Profile | None

    def log(self, i: int, tables: list[np.ndarray]) -> Log:
        """Vehicle ``i``'s log from its row tables."""
        loop = self.loops[i]
        info = meta(loop.controller.name, self.rate, self.timestep)
        return assemble(tables, loop.n_rotors, info)


class Group:
    """The vehicles of one law: their loops' records and tables stacked, one row each."""

    def __init__(self, loops: list[ControlLoop], sims: list[int]) -> None:
        self.loops, self.sims = loops, np.array(sims, dtype=np.int64)
        first, n = loops[0], len(loops)
        rows = max(loop.pending.shape[0] for loop in loops)
        arrays = first.stackable()
        self.stacked: dict[str, np.ndarray] = {}
        for key, a in arrays.items():
            if isinstance(a, np.recarray):  # records: (1,) each, stacked to (n,)
                self.stacked[key] = np.zeros(n, a.dtype).view(np.recarray)
            else:
                self.stacked[key] = np.zeros((n, *a.shape), a.dtype)
        self.stacked["pending"] = np.zeros((n, rows, first.pending.shape[1]))
        for j, loop in enumerate(loops):
            views = {k: (v[j : j + 1] if isinstance(v, np.recarray) else v[j])
                     for k, v in self.stacked.items()}  # fmt: skip
            loop.adopt(views)
        law, dtypes = first.law, (arrays["params"].dtype, arrays["memory"].dtype)
        self.many = control_update.make(law, *dtypes, first.fast, first.cached).many
        plain = (lambda a: a.view(np.ndarray)) if first.fast else (lambda a: a)
        s = self.stacked
        self.args = tuple(
            plain(s[k]) if isinstance(s[k], np.recarray) else s[k]
            for k in ("params", "memory", "nominal", "allocator", "lps", "times", "refs",
                      "draws", "pending", "log", "s", "r", "o", "work")
        )  # fmt: skip

    def raise_failure(self) -> None:
        """Raise what a vehicle's Python controller raised in the last update, if one did."""
        if self.loops[0].law is not python_law.law:  # a compiled law never fails so
            return
        failed = np.flatnonzero(self.stacked["lps"].error == 4)
        if failed.size:
            self.loops[int(failed[0])].raise_failure()


class Part:
    """The vehicles ``ids`` of a batch's :class:`Plan` whose models share a layout, in one
    persistent ``mujoco.batch``."""

    def __init__(self, plan: Plan, ids: list[int]) -> None:
        self.plan, self.ids = plan, ids
        models = [plan.models[i] for i in ids]
        self.batch = mj_batch.Batch(models[0], len(ids), 1, persistent=True)
        self.batch.set_models(models)
        self.loops = [plan.loops[i] for i in ids]
        # the vehicles whose compiled updates run inside the steps, and their entries
        self.entries = (native.BatchVehicle * len(ids))()
        self.native: list[int] = []
        groups: dict[Any, list[int]] = {}
        for j, i in enumerate(ids):
            entry = plan.entries[i] if plan.entries else None
            if entry is None:
                groups.setdefault((self.loops[j].law, self.loops[j].fast), []).append(j)
                continue
            self.entries[j].update, self.entries[j].context = entry
            self.entries[j].period = plan.steps
            self.native.append(j)
        self.groups = [Group([self.loops[j] for j in js], js) for js in groups.values()]
        self.models = models
        unique = {id(m): (m, plan.bodies[i]) for m, i in zip(models, ids)}
        self.gates = {key: ContactGate(m, body) for key, (m, body) in unique.items()}
        joints = [m.joint(plan.joints[i]) for m, i in zip(models, ids)]
        self._joints = [(int(jt.qposadr[0]), int(jt.dofadr[0])) for jt in joints]

    def _gate(self, horizon: float, alive: np.ndarray) -> None:
        """Contacts off on a model while every live vehicle on it is far above the floor
        (as :class:`~huauv_mj.sim.contact_gate.ContactGate` decides for one vehicle), for the
        next ``horizon`` seconds; the batch reads the models' flags again."""
        qpos, qvel = self.batch.bind("qpos"), self.batch.bind("qvel")
        near: dict[int, bool] = {}
        for j in np.flatnonzero(alive):
            qa, va = self._joints[j]
            v = qvel[j, va : va + 3]
            key = id(self.models[j])
            gate = self.gates[key]
            if gate.active:
                far = gate.far(float(qpos[j, qa + 2]), math.sqrt(float(v @ v)), horizon)
                near[key] = near.get(key, False) or not far
        changed = False
        for key, gate in self.gates.items():
            if key in near:
                changed |= gate.allow(near[key])
        if changed:
            self.batch.set_models(self.models)
            # set_models drops the stages the next step would continue from (it would run
            # them again after the command is written): compute them now, from the command
            # still in ctrl, as Simulation's step does before mjcb_control
            ids = None if alive.all() else np.flatnonzero(alive).astype(np.int32)
            self.batch.forward(ids, stage=mujoco.mjtStage.mjSTAGE_VEL)

    def _reset(self) -> None:
        """Every vehicle at its start, t = 0, as Simulation.reset puts it."""
        b = self.batch
        b.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
        qpos, qvel = b.bind("qpos"), b.bind("qvel")
        for j, i in enumerate(self.ids):
            qa, va = self._joints[j]
            place(qpos[j], qvel[j], qa, va, self.plan.starts[i])
            self.loops[j].reset()
        userdata = b.bind("userdata")
        for j in self.native:  # the divider's schedule from the start, as Simulation's
            e = self.entries[j]
            e.next_step, e.last_step, e.failed, e.seconds = 0, -1, 0, 0.0
            e.timed = int(self.plan.profile is not None)
            address = ctypes.addressof(e)
            assert address < 2**53  # exact in a double
            userdata[j, -2:] = (float(address), native.TAG)
        # the stages a step's passive forces come from, before the first command is written
        b.forward(stage=mujoco.mjtStage.mjSTAGE_VEL)

    def run(self, every: int) -> Generator[None, None, dict[int, Outcome]]:
        """Run the vehicles from their starts, a stretch of control periods each time the
        generator is advanced; it returns their outcomes, by vehicle index."""
        try:
            return (yield from self._run(every))
        finally:
            for gate in self.gates.values():
                gate.restore()
            self.batch.bind("userdata")[:, -2:] = 0.0  # no tag outlives the run

    def _run(self, every: int) -> Generator[None, None, dict[int, Outcome]]:
        # CPU time on this thread (huauv_mj.sim.profile; the batch steps on its caller's
        # thread): what the part computes, not what it waits for
        clock, spent = time.thread_time, dict.fromkeys(_CLOCKS, 0.0)
        self._spent = spent
        t0 = clock()
        self._reset()
        spent["compile"] += clock() - t0  # the set-up, as the models' compiles
        plan, n = self.plan, len(self.ids)
        periods = np.array([round(plan.durations[i] * plan.rate) for i in self.ids])
        self._done = np.zeros(n, dtype=np.int64)
        self._alive = alive = np.ones(n, dtype=bool)
        first = np.ones(n, dtype=bool)
        tables: list[list[np.ndarray]] = [[] for _ in range(n)]
        outcomes: dict[int, Outcome] = {}
        for loop in self.loops:
            loop.start_log(every)
        b = self.batch
        self._data = [b.bind(k) for k in ("qpos", "qvel", "ctrl", "act", "plugin_state", "time")]
        self._masks = [np.zeros(len(g.loops), dtype=np.bool_) for g in self.groups]
        while alive.any():
            live = np.flatnonzero(alive)
            t0, before = clock(), sum(spent.values())
            remaining = int((periods - self._done)[live].min())
            _, checked = stretch(self, live, remaining, first, plan.world_limit)
            spent["checks"] += clock() - t0 - (sum(spent.values()) - before)
            first[live] = False
            for j, table, bad in checked:
                t0 = clock()
                if bad is None:
                    tables[j].append(table)
                if bad is None and self._done[j] < periods[j]:
                    spent["checks"] += clock() - t0
                    continue
                why, t = None, None
                if bad is not None:
                    row, why = bad
                    tables[j].append(table[:row])
                    t = float(table[row, 0])
                else:
                    qpos, qvel = self._data[0][j], self._data[1][j]
                    why = final_cause(qpos, qvel, self._joints[j][0], plan.world_limit)
                    t = float(self._data[-1][j]) if why is not None else None
                alive[j] = False
                t1 = clock()
                outcomes[self.ids[j]] = Outcome(plan.log(self.ids[j], tables[j]), why, t)
                spent["checks"] += t1 - t0
                spent["logs"] += clock() - t1
            if alive.any():
                yield  # a stretch done: the thread takes the next part's turn
        inside = sum(self.entries[j].seconds for j in self.native)  # in the steps' clock
        spent["control"] += inside
        spent["physics"] -= inside
        if plan.profile is not None:
            for key, seconds in spent.items():
                plan.profile.add(key, seconds)
        return outcomes

    # the stages of a stretch (huauv_mj.sim.episode.Engine), over the live vehicles

    def prepare(self, periods: int) -> int:
        """Tabulate the live vehicles' next ``k`` updates (their references and update
        times; vehicles at one time share the times)."""
        t0 = time.thread_time()
        k = min(periods, REF_MAX)
        times = self._data[-1]
        predicted: dict[float, np.ndarray] = {}
        for j in np.flatnonzero(self._alive):
            t = float(times[j])
            if t not in predicted:
                predicted[t] = self.loops[j].update_times(t, k)
            self.loops[j].prepare(t, k, times=predicted[t])
        self._spent["references"] += time.thread_time() - t0
        return k

    def gate(self, k: int) -> None:
        t0 = time.thread_time()
        self._gate(k / self.plan.rate, self._alive)
        for g, mask in zip(self.groups, self._masks):
            mask[:] = self._alive[g.sims]
        self._spent["compile"] += time.thread_time() - t0

    def step(self, k: int) -> None:
        """``k`` control periods: with only compiled updates, one call (the updates inside
        the steps); else one call per period, the groups' updates between them."""
        clock, spent, b, plan = time.thread_time, self._spent, self.batch, self.plan
        alive = self._alive
        live = np.flatnonzero(alive)
        ids = None if alive.all() else live.astype(np.int32)
        if not self.groups:
            t1 = clock()
            b.step(ids, nstep=k * plan.steps)
            spent["physics"] += clock() - t1
        for _ in range(0 if not self.groups else k):
            t0 = clock()
            for g, mask in zip(self.groups, self._masks):
                if mask.any():
                    g.many(*g.args, *self._data, g.sims, mask)
                    g.raise_failure()
            t1 = clock()
            b.step(ids, nstep=plan.steps, stage=mujoco.mjtStage.mjSTAGE_VEL)
            spent["control"] += t1 - t0
            spent["physics"] += clock() - t1
        self._done[live] += k
        self._raise_native(alive, self._done)

    def take_rows(self, j: int) -> np.ndarray:
        return self.loops[j].take_rows()

    def _raise_native(self, alive: np.ndarray, done: np.ndarray) -> None:
        """Raise where an update inside the steps could not run (the divider held that
        vehicle's command from then on): what a Python controller raised, or a reference
        or noise draw not prepared for it (a bug of the tabulation, not bad input); or
        where fewer updates ran than periods went by (the divider was not called)."""
        for j in self.native:
            e = self.entries[j]
            if alive[j] and not e.failed and self.loops[j].calls != done[j]:
                raise RuntimeError(
                    f"vehicle {self.ids[j]}: {self.loops[j].calls} control updates in "
                    f"{done[j]} periods: mjcb_control lost the rate divider while the batch "
                    "ran (a Simulation on another thread took the slot back?)"
                )
            if alive[j] and e.failed:
                lp = self.loops[j].lps[0]
                if lp.error == 4:
                    self.loops[j].raise_failure()
                why = control_update.ERRORS.get(int(lp.error), "unknown error")
                t = (e.failed - 1) * self.plan.timestep
                raise ControlLoopError(f"control update at t = {t:.6f} s: {why}")
