"""The ``Simulation`` API: the vehicle, its fluid and a controller, stepped by MuJoCo."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from controllers import Controller, Reference, make
from huauv_mj import callbacks, fluid
from huauv_mj.contact_gate import ContactGate
from huauv_mj.control_loop import ControlLoop, steps_per_period
from huauv_mj.fluid import ROTOR_ACTUATORS, VEHICLE_JOINT
from huauv_mj.log import Log
from huauv_mj.model import load_model
from huauv_mj.params import ParameterError, VehicleParams
from huauv_mj.sensing import SensorNoise, quat_to_euler

__all__ = ["SimulationDiverged", "Simulation", "Start"]

Thrusts = Sequence[float] | np.ndarray | Callable[[float], Sequence[float]]


_STOP = {"requested": False}


def request_stop(*_args: object) -> None:
    """Ask every running :meth:`Simulation.run` to stop at its next log row.

    A signal handler for Ctrl-C: a KeyboardInterrupt raised inside a MuJoCo callback does not
    reliably leave ``mj_step``, so the run loop raises it itself, between steps.
    """
    _STOP["requested"] = True


class SimulationDiverged(RuntimeError):
    """The state became non-finite or left the world. ``time`` and ``cause`` say where and why."""

    def __init__(self, cause: str, time: float) -> None:
        super().__init__(f"simulation diverged at t = {time:.3f} s: {cause}")
        self.cause = cause
        self.time = time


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


class Simulation:
    """One vehicle in one scene, at a fixed physics timestep.

    With ``controller`` (a name or an object) and ``reference`` (t -> Reference), the
    control loop runs at ``rate`` Hz inside ``mjcb_control``; without, rotor commands are
    given to :meth:`run` (open loop). Callbacks are registered for this model only, and only
    while :meth:`run` (or :meth:`session`) is active. ``compiled`` picks the fluid's
    evaluation (:func:`huauv_mj.fluid.install`: None = C where available); ``delay``
    holds each command back that many control periods (a fault).
    """

    def __init__(
        self,
        params: VehicleParams | None = None,
        controller: str | Controller | None = None,
        reference: Callable[[float], Reference] | None = None,
        rate: float = 100.0,
        noise: SensorNoise | None = None,
        seed: int | None = 0,
        start: Start | None = None,
        model_path: str | None = None,
        world_limit: float = 100.0,
        compiled: bool | None = None,
        delay: int = 0,
    ) -> None:
        self.params = params or VehicleParams()
        self.model = load_model(model_path, self.params)
        self.data = mujoco.MjData(self.model)
        self.rate = float(rate)
        self.steps = steps_per_period(rate, self.params.timestep)
        self.world_limit = world_limit
        self.compiled = compiled
        self.start = start or Start()
        self.loop: ControlLoop | None = None
        if controller is not None:
            ctrl = make(controller) if isinstance(controller, str) else controller
            if reference is None:
                raise ParameterError("a controller needs a reference (t -> Reference)")
            self.loop = ControlLoop(self.model, ctrl, reference, rate, noise, seed, delay=delay)
        self._qadr = int(self.model.joint(VEHICLE_JOINT).qposadr[0])
        self._vadr = int(self.model.joint(VEHICLE_JOINT).dofadr[0])
        self._ctrl_ids = np.array([self.model.actuator(n).id for n in ROTOR_ACTUATORS])
        self.fluid_model: fluid.FluidModel | None = None
        self.contact_gate = ContactGate(self.model, fluid.VEHICLE_BODY)
        self.reset()

    def reset(self, start: Start | None = None) -> None:
        """Put the vehicle at ``start`` (default: the constructor's) at t = 0."""
        self.start = start or self.start
        mujoco.mj_resetData(self.model, self.data)
        qa, va = self._qadr, self._vadr
        q = np.asarray(self.start.quat, dtype=float)
        self.data.qpos[qa : qa + 7] = (*self.start.pos, *(q / np.linalg.norm(q)))
        self.data.qvel[va : va + 6] = (*self.start.vel, *self.start.omega)
        if self.loop is not None:
            self.loop.reset()

    @contextlib.contextmanager
    def session(self) -> Iterator[fluid.FluidModel]:
        """Register this model's fluid (and control) callbacks for a ``with`` block."""
        with contextlib.ExitStack() as stack:
            self.fluid_model = stack.enter_context(
                fluid.install(self.model, self.params, self.compiled)
            )
            if self.loop is not None:
                fm = self.fluid_model
                self.loop.on_command = None if fm.corrects_itself else fm.command_changed
                stack.enter_context(
                    callbacks.registered(
                        self.model,
                        callbacks.Phase.CONTROL,
                        self.loop.control,
                        label="control_loop",
                        period=self.loop.steps,
                    )
                )
            yield self.fluid_model

    def run(
        self,
        duration: float,
        thrusts: Thrusts | None = None,
        progress: bool = False,
        label: str = "",
        position: int = 0,
        log_rate: float | None = None,
    ) -> Log:
        """Simulate ``duration`` seconds from the current state and return the log.

        The log has one row per control period (or per ``1 / log_rate`` seconds, a whole
        number of control periods): the state at the start of the period, and the commands
        and forces applied during its first physics step. The state is checked for NaN and
        for leaving the world at every row.
        """
        if not math.isfinite(duration) or duration <= 0:
            raise ParameterError(f"duration must be a positive number of seconds, got {duration!r}")
        if self.loop is None and thrusts is None:
            raise ParameterError("open-loop runs need rotor thrusts (8 values or t -> 8 values)")
        every = 1
        if log_rate is not None:
            ratio = self.rate / log_rate if log_rate and math.isfinite(log_rate) else 0.0
            every = round(ratio)
            if every < 1 or abs(ratio - every) > 1e-9 * ratio:
                raise ParameterError(
                    f"log_rate must divide the control rate {self.rate:g} Hz, got {log_rate!r}"
                )
        periods = int(round(duration * self.rate))
        n = -(-periods // every)
        log = Log.empty(n)
        log.meta = {
            "controller": self.loop.controller.name if self.loop else "open-loop",
            "rate": str(self.rate),
            "timestep": str(self.params.timestep),
        }
        fixed = None if thrusts is None or callable(thrusts) else np.asarray(thrusts, float)
        if fixed is not None and fixed.shape != (8,):
            raise ParameterError(f"thrusts must have 8 values, got shape {fixed.shape}")
        m, d = self.model, self.data
        qa, va = self._qadr, self._vadr
        ids = self._ctrl_ids.tolist()
        loop = self.loop
        nan3, nan4 = [math.nan] * 3, [math.nan] * 4
        rows: list[list[float]] = []
        gate, horizon, steps = self.contact_gate, every / self.rate, self.steps
        if fixed is not None:
            command = lambda t: fixed  # noqa: E731
        elif thrusts is not None:
            command = lambda t: np.asarray(thrusts(t), float)  # type: ignore[operator]  # noqa: E731
        bar = _progress(n, progress, label, position)
        try:
            with self.session() as fm:
                j = 0
                while j < periods:
                    if j % every:  # an open-loop period between log rows
                        d.ctrl[self._ctrl_ids] = command(d.time)
                        mujoco.mj_step(m, d, nstep=steps)
                        j += 1
                        continue
                    t = d.time
                    qpos = d.qpos[qa : qa + 7].tolist()
                    qvel = d.qvel[va : va + 6].tolist()
                    gate.update(qpos[2], math.hypot(*qvel[:3]), horizon)
                    if loop is None:
                        d.ctrl[self._ctrl_ids] = command(t)
                    mujoco.mj_step(m, d)  # the period's first step: what it applied is logged
                    ctrl = d.ctrl.tolist()
                    row = [t, *qpos, *quat_to_euler(*qpos[3:]), *qvel]
                    row += [ctrl[i] for i in ids]
                    row += fm.effective_thrust
                    row.append(fm.density)
                    row += fm.disturbance
                    if steps > 1:
                        mujoco.mj_step(m, d, nstep=steps - 1)
                    j += 1
                    if loop is not None and loop.last_reference is not None:
                        w = loop.last_wrench
                        row += loop.last_reference.pos
                        row += getattr(loop.controller, "last_attitude_ref", nan3)
                        row += (w.thrust, *w.moments)
                    else:
                        row += nan3 + nan3 + nan4
                    if loop is not None:  # closed loop: the periods up to the next row at once
                        more = min(every - 1, periods - j)
                        if more:
                            mujoco.mj_step(m, d, nstep=more * steps)
                            j += more
                    rows.append(row)
                    if _STOP["requested"]:
                        raise KeyboardInterrupt
                    self._check()
                    bar.update(1)
        except SimulationDiverged:
            _fill(log, rows)
            log.truncate(len(rows))
            raise
        finally:
            gate.restore()
            bar.close()
        _fill(log, rows)
        return log

    def _check(self) -> None:
        d = self.data
        qa = self._qadr
        x, y, z = d.qpos[qa : qa + 3].tolist()
        state = sum(d.qpos.tolist()) + sum(d.qvel.tolist())
        if not math.isfinite(state):
            raise SimulationDiverged("non-finite state (NaN or Inf)", d.time)
        if max(abs(x), abs(y), abs(z)) > self.world_limit:
            raise SimulationDiverged(f"left the world (|position| > {self.world_limit} m)", d.time)


# the order of a row's columns in Simulation.run
_ROW = (
    ("t", 1),
    ("pos", 3),
    ("quat", 4),
    ("euler", 3),
    ("vel", 3),
    ("omega", 3),
    ("ctrl", 8),
    ("rotor_thrust", 8),
    ("density", 1),
    ("disturbance", 6),
    ("ref_pos", 3),
    ("ref_euler", 3),
    ("wrench", 4),
)


def _fill(log: Log, rows: list[list[float]]) -> None:
    if not rows:
        return
    table = np.array(rows, dtype=float)
    col = 0
    for key, width in _ROW:
        block = table[:, col : col + width]
        log.arrays[key][: len(rows)] = block[:, 0] if width == 1 else block
        col += width


class _NoBar:
    def update(self, _n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, enabled: bool, label: str, position: int):  # noqa: ANN202
    """A tqdm bar on stderr; it appears only once a run has taken 2 s of wall time."""
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(
        total=total,
        unit="period",
        desc=label or None,
        position=position,
        leave=False,
        mininterval=0.5,
        delay=2.0,
    )
