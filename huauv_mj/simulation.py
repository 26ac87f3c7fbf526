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
from huauv_mj.control_loop import ControlLoop, steps_per_period
from huauv_mj.fluid import ROTOR_ACTUATORS, VEHICLE_JOINT
from huauv_mj.log import Log
from huauv_mj.model import load_model
from huauv_mj.params import ParameterError, VehicleParams
from huauv_mj.sensing import SensorNoise, quat_to_euler

__all__ = ["SimulationDiverged", "Simulation", "Start"]

Thrusts = Sequence[float] | np.ndarray | Callable[[float], Sequence[float]]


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
    while :meth:`run` (or :meth:`session`) is active.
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
    ) -> None:
        self.params = params or VehicleParams()
        self.model = load_model(model_path, self.params)
        self.data = mujoco.MjData(self.model)
        self.rate = float(rate)
        self.steps = steps_per_period(rate, self.params.timestep)
        self.world_limit = world_limit
        self.start = start or Start()
        self.loop: ControlLoop | None = None
        if controller is not None:
            ctrl = make(controller) if isinstance(controller, str) else controller
            if reference is None:
                raise ParameterError("a controller needs a reference (t -> Reference)")
            self.loop = ControlLoop(self.model, ctrl, reference, rate, noise, seed)
        self._qadr = int(self.model.joint(VEHICLE_JOINT).qposadr[0])
        self._vadr = int(self.model.joint(VEHICLE_JOINT).dofadr[0])
        self._ctrl_ids = np.array([self.model.actuator(n).id for n in ROTOR_ACTUATORS])
        self.fluid_model: fluid.FluidModel | None = None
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
            self.fluid_model = stack.enter_context(fluid.install(self.model, self.params))
            if self.loop is not None:
                self.loop.on_command = self.fluid_model.command_changed
                stack.enter_context(
                    callbacks.registered(
                        self.model, callbacks.Phase.CONTROL, self.loop.control, label="control_loop"
                    )
                )
            yield self.fluid_model

    def run(self, duration: float, thrusts: Thrusts | None = None, progress: bool = False) -> Log:
        """Simulate ``duration`` seconds from the current state and return the log.

        The log has one row per control period: the state at the start of the period, and
        the commands and forces applied during its first physics step.
        """
        if not math.isfinite(duration) or duration <= 0:
            raise ParameterError(f"duration must be a positive number of seconds, got {duration!r}")
        if self.loop is None and thrusts is None:
            raise ParameterError("open-loop runs need rotor thrusts (8 values or t -> 8 values)")
        n = int(round(duration * self.rate))
        log = Log.empty(n)
        log.meta = {
            "controller": self.loop.controller.name if self.loop else "open-loop",
            "rate": str(self.rate),
            "timestep": str(self.params.timestep),
        }
        fixed = None if thrusts is None or callable(thrusts) else np.asarray(thrusts, float)
        if fixed is not None and fixed.shape != (8,):
            raise ParameterError(f"thrusts must have 8 values, got shape {fixed.shape}")
        m, d, a = self.model, self.data, log.arrays
        qa, va = self._qadr, self._vadr
        bar = _progress(n, progress)
        with self.session() as fm:
            for k in range(n):
                t = d.time
                qpos = d.qpos[qa : qa + 7]
                a["t"][k] = t
                a["pos"][k] = qpos[:3]
                a["quat"][k] = qpos[3:]
                a["euler"][k] = quat_to_euler(*qpos[3:].tolist())
                a["vel"][k] = d.qvel[va : va + 3]
                a["omega"][k] = d.qvel[va + 3 : va + 6]
                if self.loop is None:
                    cmd = fixed if fixed is not None else np.asarray(thrusts(t), float)  # type: ignore[operator]
                    d.ctrl[self._ctrl_ids] = cmd
                mujoco.mj_step(m, d)  # the period's first step: what it applied is logged
                a["ctrl"][k] = d.ctrl[self._ctrl_ids]
                a["rotor_thrust"][k] = fm.effective_thrust
                a["density"][k] = fm.density
                a["disturbance"][k] = fm.disturbance
                if self.steps > 1:
                    mujoco.mj_step(m, d, nstep=self.steps - 1)
                if self.loop is not None and self.loop.last_reference is not None:
                    ref = self.loop.last_reference
                    a["ref_pos"][k] = ref.pos
                    a["ref_euler"][k] = getattr(
                        self.loop.controller, "last_attitude_ref", (np.nan,) * 3
                    )
                    w = self.loop.last_wrench
                    a["wrench"][k] = (w.thrust, *w.moments)
                self._check(k, log)
                bar.update(1)
        bar.close()
        return log

    def _check(self, k: int, log: Log) -> None:
        d = self.data
        pos = d.qpos[self._qadr : self._qadr + 3]
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            log.truncate(k + 1)
            raise SimulationDiverged("non-finite state (NaN or Inf)", d.time)
        if np.max(np.abs(pos)) > self.world_limit:
            log.truncate(k + 1)
            raise SimulationDiverged(f"left the world (|position| > {self.world_limit} m)", d.time)


class _NoBar:
    def update(self, _n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, enabled: bool):  # noqa: ANN202
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, unit="period", leave=False, mininterval=0.5)
