"""The ``Simulation`` API: the vehicle, its fluid and a controller, stepped by MuJoCo."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterator, Sequence

import mujoco
import numpy as np

from controllers import Controller, Reference, make
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.vehicles import info
from huauv_mj.physics import dispatch, native, python_fluid
from huauv_mj.physics.model import load_model
from huauv_mj.sim.contact_gate import ContactGate
from huauv_mj.sim.control_loop import ControlLoop, steps_per_period
from huauv_mj.sim.episode import SimulationDiverged, Start, assemble, meta, place
from huauv_mj.sim.log import Log, log_every, row_layout, row_width
from huauv_mj.sim.run_loops import OneVehicle, loop_rows, progress_bar, python_rows, request_stop
from huauv_mj.sim.sensing import SensorNoise

__all__ = ["SimulationDiverged", "Simulation", "Start", "request_stop"]  # (re-exported)

Thrusts = Sequence[float] | np.ndarray | Callable[[float], Sequence[float]]


class Simulation:
    """One vehicle in one scene, at a fixed physics timestep.

    With ``controller`` (a name or an object) and ``reference`` (t -> Reference), the
    control loop runs at ``rate`` Hz inside ``mjcb_control``; without, rotor commands are
    given to :meth:`run` (open loop). Callbacks are registered for this model only, and only
    while :meth:`run` (or :meth:`session`) is active. ``plugin`` picks the fluid: the
    ``huauv.fluid`` engine plugin the model declares (True), or the Python fluid in
    ``mjcb_passive`` on a model without it (False; :func:`huauv_mj.physics.python_fluid.install`);
    ``fast`` the control loop's update (:class:`~huauv_mj.sim.control_loop.ControlLoop`: None =
    compiled with its law where it can be, False = the same update in Python, True =
    compiled or a ParameterError saying why not). ``delay`` holds each command back that
    many control periods (a fault). The reference must be a function of time alone: the
    loop evaluates it ahead of the steps. The MJCF's sensors are evaluated only with
    ``sensors=True`` (the controllers read the state, with :mod:`huauv_mj.sim.sensing`'s noise;
    sensors cost 7 % of a step). MuJoCo's profiler clock is taken out while a run is active unless
    ``profiler=True`` (:func:`huauv_mj.physics.native.profiler_suspended`: 20 % of a step).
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
        plugin: bool = True,
        delay: int = 0,
        fast: bool | None = None,
        sensors: bool = False,
        profiler: bool = False,
    ) -> None:
        self.params = params or VehicleParams()
        self.vehicle = info(self.params)
        self.model = load_model(model_path or self.vehicle.scene, self.params, plugin=plugin)
        # a blow-up must be reported where it happens, not hidden by MuJoCo's reset to qpos0
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        if not sensors:  # nothing here reads sensordata: the controllers read the state
            self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        self.profiler = profiler
        self.data = mujoco.MjData(self.model)
        self.rate = float(rate)
        self.steps = steps_per_period(rate, self.params.timestep)
        self.world_limit = world_limit
        self.plugin = plugin
        self.start = start or Start()
        self.loop: ControlLoop | None = None
        if controller is not None:
            ctrl = make(controller) if isinstance(controller, str) else controller
            if reference is None:
                raise ParameterError("a controller needs a reference (t -> Reference)")
            readout = None
            if plugin:
                readout = python_fluid.PluginFluid(
                    self.model, self.data, self.vehicle.body, self.vehicle.rotors
                )
            self.loop = ControlLoop(
                self.model,
                ctrl,
                reference,
                rate,
                noise,
                seed,
                delay=delay,
                vehicle=self.vehicle,
                fluid=readout,
                fast=fast,
            )
        joint = self.model.joint(self.vehicle.joint)
        self.qadr = int(joint.qposadr[0])
        self.vadr = int(joint.dofadr[0])
        self.ctrl_ids = np.array([self.model.actuator(n).id for n in self.vehicle.rotors])
        self.fluid_model: python_fluid.FluidModel | python_fluid.PluginFluid | None = None
        self.contact_gate = ContactGate(self.model, self.vehicle.body)
        self.reset()

    def reset(self, start: Start | None = None) -> None:
        """Put the vehicle at ``start`` (default: the constructor's) at t = 0."""
        self.start = start or self.start
        mujoco.mj_resetData(self.model, self.data)
        place(self.data.qpos, self.data.qvel, self.qadr, self.vadr, self.start)
        if self.loop is not None:
            self.loop.reset()

    @contextlib.contextmanager
    def session(self) -> Iterator[python_fluid.FluidModel | python_fluid.PluginFluid]:
        """Register this model's fluid (and control) callbacks for a ``with`` block; inside
        it, ``mujoco.mj_step`` steps the vehicle with its control loop."""
        with contextlib.ExitStack() as stack:
            if not self.profiler:
                stack.enter_context(native.profiler_suspended())
            if not self.plugin:
                self.fluid_model = stack.enter_context(
                    python_fluid.install(self.model, self.params)
                )
            else:  # the model carries its fluid: the plugin needs no callback
                self.fluid_model = python_fluid.PluginFluid(
                    self.model, self.data, self.vehicle.body, self.vehicle.rotors
                )
            if self.loop is not None:
                fm = self.fluid_model
                self.loop.on_command = None if fm.corrects_itself else fm.command_changed
                self.loop.patch_row = None if fm.corrects_itself else _fluid_columns(fm)
                stack.enter_context(
                    dispatch.registered(
                        self.model,
                        dispatch.Phase.CONTROL,
                        self.loop.control,
                        label="control_loop",
                        period=self.loop.steps,
                        update=self.loop.native_entry(self.model),
                    )
                )
                self._share_phase(stack)
            yield self.fluid_model

    def _share_phase(self, stack: contextlib.ExitStack) -> None:
        """Start the C rate divider where the loop's own schedule stands (a run may begin
        mid-period after stepping by hand) and hand its phase back after: the divider sees
        every step, the Python loop (or none, with the C loop) only the due ones."""
        lay, loop = native.layer(), self.loop
        if lay is None or loop is None:
            return
        if dispatch.handlers_for(self.model, dispatch.Phase.CONTROL) != ["control_loop"]:
            return  # other handlers: the divider runs at their common period, not the loop's
        lay.divider_phase(self.model, loop.phase)

        def hand_back() -> None:
            phase = lay.divider_phase(self.model)
            if phase is not None:
                loop.phase = phase

        stack.callback(hand_back)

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
        every = log_every(self.rate, log_rate)
        periods = int(round(duration * self.rate))
        if periods < 1:
            raise ParameterError(
                f"duration {duration!r} s is shorter than one control period ({1 / self.rate:g} s)"
            )
        n = -(-periods // every)
        rotors = len(self.vehicle.rotors)
        Log.check_size(n, rotors)
        info = meta(self.loop.controller.name if self.loop else "open-loop", self.rate,
                    self.params.timestep)  # fmt: skip
        command = None
        if thrusts is not None and not callable(thrusts):
            fixed = np.asarray(thrusts, float)
            if fixed.shape != (rotors,):
                raise ParameterError(f"thrusts must have {rotors} values, got shape {fixed.shape}")
            command = lambda t: fixed  # noqa: E731
        elif thrusts is not None:
            command = lambda t: np.asarray(thrusts(t), float)  # type: ignore[operator]  # noqa: E731
        rows: list = []
        bar = progress_bar(n, progress, label, position)
        vehicle = self._one()
        try:
            with self.session() as fm:
                if command is None:
                    loop_rows(vehicle, periods, every, rows, bar)
                else:
                    python_rows(vehicle, fm, periods, every, command, rows, bar)
        finally:
            self.contact_gate.restore()
            bar.close()
        return assemble(_tables(rows, rotors), rotors, info)

    def _one(self) -> OneVehicle:
        return OneVehicle(self.model, self.data, self.qadr, self.vadr, self.ctrl_ids, self.steps,
                          self.rate, self.contact_gate, self.world_limit, self.loop)  # fmt: skip

    def check_state(self) -> None:
        """Raise :class:`SimulationDiverged` if the state is non-finite or out of the world."""
        self._one().check_state()


def _fluid_columns(fm: python_fluid.FluidModel) -> Callable[[np.ndarray], None]:
    """Fill a log row's fluid columns from the Python fluid's outputs."""
    n, start = len(fm.effective_thrust), 0
    for key, width in row_layout(n):
        if key == "rotor_thrust":
            break
        start += width

    def patch(row: np.ndarray) -> None:
        row[start : start + n] = fm.effective_thrust
        row[start + n] = fm.density
        row[start + n + 1 : start + n + 7] = fm.disturbance

    return patch


def _tables(rows: list, rotors: int) -> list[np.ndarray]:
    """The run's row tables: as they came from C (arrays), or the Python loop's rows (lists)
    as one table; :func:`~huauv_mj.sim.episode.assemble` joins them once."""
    if rows and isinstance(rows[0], np.ndarray):
        return rows
    return [np.array(rows, dtype=float).reshape(len(rows), row_width(rotors))]
