"""N vehicles at once on ``mujoco.batch``, each under its own controller at a fixed rate.

:class:`BatchSimulation` runs many :class:`Vehicle` s, each with its own start, reference,
controller (and its state), seeded sensor noise, faults and plant parameters, in
single-threaded ``mujoco.batch.Batch`` es (:mod:`huauv_mj.sim.batch_parts`) that a pool of
threads steps in turns. Each vehicle's compiled update (:mod:`huauv_mj.sim.control_update`)
runs inside the steps, in ``mjcb_control``, from the rate divider; without it, the laws of
a batch's vehicles are evaluated between steps, one call per law and period.

Plant parameters: every vehicle runs on the model :class:`~huauv_mj.sim.simulation.Simulation`
would compile for its parameters (``set_models``; each distinct plant compiled once). That
covers mass, inertia and actuator gains as well as the fluid's volume, drag, r_c, waves and
the uncertainty, which the ``huauv.fluid`` plugin reads at compile time; and it makes each
vehicle's physics the single-vehicle model's, number for number.

Each vehicle's log is the one ``Simulation`` gives for the same seed and parameters, bit
for bit (``tests/test_batch.py``): the same model and the same update at the same point of
the step (between steps, a persistent batch's step continues from the velocity stage
computed at the end of the last one, so that the passive forces of a step see the command
as they do when the update runs inside ``mjcb_control``). A vehicle that diverges is
stopped and recorded with its cause and time; the others go on.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import os
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from controllers import Controller, Reference, make
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.vehicles import info
from huauv_mj.physics import native
from huauv_mj.physics.model import load_model
from huauv_mj.physics.python_fluid import PluginFluid
from huauv_mj.sim.batch_parts import Outcome, Part, Plan
from huauv_mj.sim.control_loop import ControlLoop, steps_per_period
from huauv_mj.sim.episode import Start
from huauv_mj.sim.log import Log, log_every
from huauv_mj.sim.profile import Profile
from huauv_mj.sim.sensing import SensorNoise

__all__ = ["BatchSimulation", "Outcome", "Vehicle", "fleet", "layout_key", "plant_model"]


@dataclass(frozen=True)
class Vehicle:
    """One simulation of a batch: what a :class:`~huauv_mj.sim.simulation.Simulation` takes."""

    controller: str | Controller
    reference: Callable[[float], Reference]
    duration: float
    params: VehicleParams = field(default_factory=VehicleParams)
    start: Start = field(default_factory=Start)
    noise: SensorNoise | None = None
    seed: int | None = 0
    delay: int = 0


def plant_model(params: VehicleParams) -> mujoco.MjModel:
    """The model Simulation compiles for ``params``, with the flags it sets (its physics:
    the batch renders nothing, so the textures are left out), and two userdata slots that
    name each vehicle's update to the rate divider
    (:class:`~huauv_mj.physics.native.BatchVehicle`)."""
    model = load_model(info(params).scene, params, textures=False, userdata=2)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    return model


_LAYOUT = ("nq", "nv", "nu", "na", "nbody", "njnt", "ngeom", "nsite", "nmocap", "neq",
           "nuserdata", "nsensordata", "npluginstate", "nplugin", "nhistory")  # fmt: skip


def layout_key(model: mujoco.MjModel) -> tuple[int, ...]:
    """What must agree for models to share one mujoco.batch (the sizes MjData holds)."""
    return tuple(int(getattr(model, f, 0)) for f in _LAYOUT)


PIECES = 4  # parts per thread: what a thread done first can take from the others' share


def _deal(vehicles: list[Vehicle], pieces: int) -> list[int]:
    """Each vehicle's piece: round-robin within each kind of run (its law, its duration and
    the metre it starts at), the kinds one after the other, so that the pieces are alike. A
    campaign's jobs come in a period (a sample's controllers x manoeuvres), so dealing
    i % pieces would give a piece all of some manoeuvres, whose physics costs differ."""

    def kind(i: int) -> tuple:
        v = vehicles[i]
        law = v.controller if isinstance(v.controller, str) else type(v.controller).__name__
        return law, v.duration, round(float(v.start.pos[2]))

    out = [0] * len(vehicles)
    for r, i in enumerate(sorted(range(len(vehicles)), key=lambda i: (kind(i), i))):
        out[i] = r % pieces
    return out


class BatchSimulation:
    """Many vehicles in ``mujoco.batch`` on ``nthread`` threads (0: all CPUs).

    The vehicles are dealt into :data:`PIECES` pieces a thread, and each piece's plants of
    one MjData layout (a rotor lag adds actuator states) into a part: a persistent
    ``mujoco.batch`` of its own, single-threaded (:class:`~huauv_mj.sim.batch_parts.Part`).
    ``nthread`` threads take the parts in turn from one queue and step each by a stretch
    of control periods (the physics and the compiled laws release Python's lock), so that
    each core runs physics and control with nothing to wait for at each step, and a thread
    that is slower (its parts' physics, or a busy core) takes fewer turns, and the threads
    finish close together (a part with stretches left runs them alone). ``stopping``, set
    from any thread, stops a run at its parts' next stretches. All vehicles share the control
    ``rate`` and the physics timestep of their plants (which must agree). ``fast`` is as
    for :class:`~huauv_mj.sim.simulation.Simulation`.
    """

    def __init__(
        self,
        vehicles: Sequence[Vehicle],
        nthread: int = 0,
        rate: float = 100.0,
        world_limit: float = 100.0,
        fast: bool | None = None,
        profile: Profile | None = None,
    ) -> None:
        start = time.thread_time()  # the profile's clocks are CPU time
        if isinstance(vehicles, Vehicle) or not isinstance(vehicles, Sequence):
            raise ParameterError(f"vehicles must be a sequence of Vehicle, got {vehicles!r}")
        if len(vehicles) <= 0:
            raise ParameterError(f"a batch needs at least one vehicle, got {len(vehicles)}")
        if isinstance(nthread, bool) or not isinstance(nthread, int) or nthread < 0:
            raise ParameterError(f"nthread must be a whole number >= 0, got {nthread!r}")
        for i, v in enumerate(vehicles):
            if not isinstance(v, Vehicle):
                raise ParameterError(f"vehicle {i} must be a Vehicle, got {type(v).__name__}")
            if not math.isfinite(v.duration) or v.duration <= 0:
                raise ParameterError(f"vehicle {i}: duration must be > 0 s, got {v.duration!r}")
        self.vehicles = list(vehicles)
        self.world_limit = world_limit
        threads = nthread or os.cpu_count() or 1
        self.threads = min(threads, len(vehicles))
        pieces = 1 if self.threads == 1 else min(len(vehicles), PIECES * self.threads)
        piece = _deal(self.vehicles, pieces)
        # a model per plant and piece: a part's contact gate edits its models' flags
        cache: dict[tuple[int, VehicleParams], mujoco.MjModel] = {}
        for i, v in enumerate(vehicles):
            if (piece[i], v.params) not in cache:
                cache[piece[i], v.params] = plant_model(v.params)
        self.models = [cache[piece[i], v.params] for i, v in enumerate(vehicles)]
        timesteps = {float(m.opt.timestep) for m in self.models}
        if len(timesteps) != 1:
            raise ParameterError(f"the plants' timesteps differ: {sorted(timesteps)}")
        self.timestep = timesteps.pop()
        self.rate = float(rate)
        self.steps = steps_per_period(rate, self.timestep)
        datas = {id(m): mujoco.MjData(m) for m in cache.values()}
        self.loops = [self._loop(i, v, fast, datas) for i, v in enumerate(vehicles)]
        # every update compiled: each runs inside the steps (their entries for the divider;
        # a Python controller's too, one call per vehicle and period, the faster way:
        # docs/performance.md); else all between steps, with mjcb_control left empty (with
        # a callback there, a step did not continue from the stages computed before the
        # update: the logs moved from Simulation's by 1e-12 m)
        lay = native.layer()
        entries = [loop.native_entry(m) for loop, m in zip(self.loops, self.models)] if lay else []
        self.inside = entries if entries and None not in entries else None
        parts: dict[tuple[int, ...], list[int]] = {}
        for i, m in enumerate(self.models):
            parts.setdefault((piece[i], *layout_key(m)), []).append(i)
        self.profile = profile  # where the run's clocks go (huauv_mj.sim.profile), or None
        kinds = [info(v.params) for v in self.vehicles]  # each vehicle's body and joint
        self.plan = Plan(
            models=tuple(self.models), loops=tuple(self.loops),
            entries=tuple(self.inside) if self.inside else None,
            starts=tuple(v.start for v in self.vehicles),
            durations=tuple(v.duration for v in self.vehicles),
            bodies=tuple(k.body for k in kinds), joints=tuple(k.joint for k in kinds),
            rate=self.rate, steps=self.steps, timestep=self.timestep,
            world_limit=world_limit, profile=profile,
        )  # fmt: skip
        self.parts = [Part(self.plan, ids) for ids in parts.values()]
        self.stopping = threading.Event()  # set when a part fails, so that the others stop
        if profile is not None:
            profile.add("compile", time.thread_time() - start)

    def _loop(self, i: int, v: Vehicle, fast: bool | None, datas: dict) -> ControlLoop:
        ctrl = make(v.controller) if isinstance(v.controller, str) else copy.deepcopy(v.controller)
        model, vehicle = self.models[i], info(v.params)
        plugin = PluginFluid(model, datas[id(model)], vehicle.body, vehicle.rotors)
        return ControlLoop(model, ctrl, v.reference, self.rate, v.noise, v.seed, delay=v.delay,
                           vehicle=vehicle, fluid=plugin, fast=fast)  # fmt: skip

    @property
    def nsim(self) -> int:
        return len(self.vehicles)

    def run(self, log_rate: float | None = None) -> list[Outcome]:
        """Run every vehicle for its duration from its start; return their outcomes, in
        the vehicles' order."""
        every = log_every(self.rate, log_rate)

        queue = deque(part.run(every) for part in self.parts)  # each part's stretches
        lock = threading.Lock()

        def work(k: int) -> dict[int, Outcome]:
            """Thread k: a stretch of the part first in the queue, then back it goes."""
            out: dict[int, Outcome] = {}
            try:
                while not self.stopping.is_set():
                    with lock:
                        if not queue:
                            break
                        stretches = queue.popleft()
                    try:
                        next(stretches)
                    except StopIteration as done:  # the part's vehicles are all through
                        out.update(done.value)
                        continue
                    with lock:
                        queue.append(stretches)
            except BaseException:  # a controller raised: the other threads stop too
                self.stopping.set()
                raise
            return out

        outcomes: dict[int, Outcome] = {}
        start = time.perf_counter()
        lay = native.layer()
        inside = lay.batch_control() if lay and self.inside else contextlib.nullcontext()
        try:
            with native.profiler_suspended(), inside:
                if self.threads == 1:
                    outcomes.update(work(0))
                else:
                    with ThreadPoolExecutor(self.threads) as pool:
                        try:
                            for out in pool.map(work, range(self.threads)):
                                outcomes.update(out)
                        except BaseException:  # (an interrupt too) the threads stop first
                            self.stopping.set()
                            raise
        finally:
            with lock:  # the parts left put their gates back (none is running by now)
                left = list(queue)
                queue.clear()
            for stretches in left:
                stretches.close()
            self.stopping.clear()  # a stop ends one run, the one it met
            if self.profile is not None:
                self.profile.threads(time.perf_counter() - start)
        if len(outcomes) < self.nsim:  # stopped from outside (stopping), before the end
            raise RuntimeError(f"the batch was stopped with {len(outcomes)} of {self.nsim} "
                               "vehicles through")  # fmt: skip
        return [outcomes[i] for i in range(self.nsim)]

    def log(self, i: int, tables: list[np.ndarray]) -> Log:
        """Vehicle ``i``'s log from its row tables (:meth:`Plan.log`)."""
        return self.plan.log(i, tables)


def fleet(
    n: int,
    controller: str | Controller,
    reference: Callable[[float], Reference],
    duration: float,
    params: VehicleParams | None = None,
    **per_vehicle: Any,
) -> list[Vehicle]:
    """``n`` vehicles that differ where ``per_vehicle`` says: each keyword is a
    :class:`Vehicle` field (``start``, ``noise``, ``seed``, ``delay``) or a
    :class:`~huauv_mj.core.params.VehicleParams` field (``mass``, ``volume``, ``r_c``, ...),
    given one value for all or a sequence of ``n`` values, one per vehicle."""
    if isinstance(n, bool) or not isinstance(n, int) or n <= 0:
        raise ParameterError(f"a fleet needs n >= 1 vehicles, got {n!r}")
    base = params or VehicleParams()
    plant_fields = {f.name for f in dataclasses.fields(VehicleParams)}
    own = {"start", "noise", "seed", "delay"}
    columns: dict[str, list] = {}
    for key, value in per_vehicle.items():
        if key not in plant_fields | own:
            raise ParameterError(
                f"unknown per-vehicle field {key!r}; valid: {', '.join(sorted(own | plant_fields))}"
            )
        if key in plant_fields and isinstance(getattr(base, key), tuple):
            per = np.ndim(value) == 2  # a tuple field: one tuple for all, or one each
        else:
            per = isinstance(value, list | tuple | range | np.ndarray)
        if not per:
            columns[key] = [value] * n
            continue
        values = list(value)
        if len(values) != n:
            raise ParameterError(f"per-vehicle {key!r} has {len(values)} values for {n} vehicles")
        columns[key] = values
    out = []
    for i in range(n):
        row = {k: v[i] for k, v in columns.items()}
        plant = {k: (tuple(v) if isinstance(v, np.ndarray | list) else v)
                 for k, v in row.items() if k in plant_fields}  # fmt: skip
        extra = {k: v for k, v in row.items() if k in own}
        if "seed" in extra and extra["seed"] is not None:
            extra["seed"] = int(extra["seed"])
        if "delay" in extra:
            extra["delay"] = int(extra["delay"])
        out.append(Vehicle(controller, reference, duration, base.replace(**plant), **extra))
    return out
