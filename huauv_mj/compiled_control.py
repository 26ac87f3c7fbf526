"""The control loop evaluated in C: :class:`CompiledControl` drives ``huauv_controller.c``.

A :class:`~huauv_mj.control_loop.ControlLoop` whose controller is one of the three built-in
laws (exactly :class:`~controllers.PID`, :class:`~controllers.Backstepping` or
:class:`~controllers.RobustBackstepping`, with the stock :class:`~controllers.Allocator`)
can run its updates in C. The Python objects stay the reference and the source of every
number: the gains, limits and allocation matrices are copied from them, their internal state
(integrators, adaptive terms, filters, the delay queue) is loaded into C before a run and
written back after it, and ``tests/test_compiled_control.py`` checks that both paths give
the same logs. What C cannot do, Python does ahead of time: before each stretch of steps,
:meth:`CompiledControl.prepare` evaluates the reference (and draws the sensor noise from the
loop's generator, in the same order) for the control updates of that stretch.
"""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np

from controllers import PID, Allocator, Backstepping, Reference, RobustBackstepping, Wrench
from controllers.cascade import thrust_and_tilt
from controllers.nominal import NominalModel
from controllers.tuning import BacksteppingGains, PIDSchedule
from huauv_mj import native
from huauv_mj.contact_gate import ContactGate
from huauv_mj.control_loop import ControlLoop
from huauv_mj.fluid import ROTOR_ACTUATORS, VEHICLE_JOINT, PluginFluid
from huauv_mj.params import VehicleParams

__all__ = ["CompiledControl", "CompiledControlError", "unsupported"]

PORTED = (PID, Backstepping, RobustBackstepping)  # the laws huauv_controller.c ports
_A_MIN = inspect.signature(thrust_and_tilt).parameters["a_min"].default
_ERRORS = {
    1: "no reference was prepared for the update",
    2: "the update time was not predicted",
    3: "the delay queue is full",
}


class CompiledControlError(RuntimeError):
    """The C loop met an update it had no prepared reference for (a bug, not bad input)."""


def unsupported(loop: ControlLoop) -> str | None:
    """Why ``loop`` cannot run in C, or None where it can."""
    if native.layer() is None:
        return "the compiled layer is unavailable"
    ctrl = loop.controller
    if loop.nominal.params.layout != "octorotor":
        return f"the {loop.nominal.params.layout} has no C port"
    if type(ctrl) not in PORTED:
        return f"controller {type(ctrl).__name__} has no C port"
    if type(loop.allocator) is not Allocator or type(loop.nominal) is not NominalModel:
        return "the loop uses a custom allocator or nominal model"
    if loop.nominal is not ctrl.model or type(ctrl.model.params) is not VehicleParams:
        return "the controller's nominal model is not the stock one"
    if type(ctrl.gains) is not (PIDSchedule if isinstance(ctrl, PID) else BacksteppingGains):
        return f"the controller's gains are a custom {type(ctrl.gains).__name__}"
    if loop.delay >= native.DELAY_MAX:
        return f"a delay of {loop.delay} periods needs more than the C queue ({native.DELAY_MAX})"
    return None


class CompiledControl:
    """``loop``'s updates in C for ``model`` (see the module docstring)."""

    def __init__(self, loop: ControlLoop, model: Any, fluid: PluginFluid) -> None:
        reason = unsupported(loop)
        if reason is not None:
            raise ValueError(f"cannot compile this control loop: {reason}")
        self.loop = loop
        self.struct = st = native.ControllerStruct()
        ctrl, alloc, p = loop.controller, loop.allocator, loop.nominal.params
        # huauv_controller.h's enum, from the flag the law itself reads
        st.kind = 0 if isinstance(ctrl, PID) else (2 if ctrl.robust else 1)
        st.qadr = int(model.joint(VEHICLE_JOINT).qposadr[0])
        st.vadr = int(model.joint(VEHICLE_JOINT).dofadr[0])
        ids = [int(model.actuator(n).id) for n in ROTOR_ACTUATORS]
        st.ctrl_ids[:] = ids
        # the log's fluid columns: read from the plugin's state, with MuJoCo's actuator force
        st.act_ids[:] = [
            int(model.actuator_actadr[a]) if model.actuator_dyntype[a] else -1 for a in ids
        ]
        st.rotor_gain[:] = [float(model.actuator_gainprm[a, 0]) for a in ids]
        st.ctrl_lo[:] = [float(model.actuator_ctrlrange[a, 0]) for a in ids]
        st.ctrl_hi[:] = [float(model.actuator_ctrlrange[a, 1]) for a in ids]
        st.fluid_density, st.fluid_disturbance = fluid.density_index, fluid.disturbance_index
        st.fluid_eff[:] = fluid.effectiveness_index
        st.mass, st.volume, st.gravity, st.cob_offset = p.mass, p.volume, p.gravity, p.cob_offset
        st.inertia[:] = p.inertia
        st.r_c, st.rho_air, st.rho_water = p.r_c, p.rho_air, p.rho_water
        st.drag_linear[:] = p.drag_linear
        st.drag_angular[:] = p.drag_angular
        for i, r in enumerate(p.rotor_positions()):
            st.rotors[i][:] = r
        st.reach, st.rotor_blend = p.medium_reach, p.rotor_blend
        st.max_tilt, st.max_tilt_water, st.a_min = ctrl.max_tilt, ctrl.max_tilt_water, _A_MIN
        if isinstance(ctrl, PID):
            for w, g in enumerate((ctrl.gains.air, ctrl.gains.water)):
                rows = (g.kp_pos, g.ki_pos, g.kd_pos, g.kp_att, g.ki_att, g.kd_att)
                for k, row in enumerate(rows):
                    st.pid[w][k][:] = row
                st.pid_limit[w][:] = (g.i_limit_pos, g.i_limit_att)
        else:
            for i, chan in enumerate(ctrl._chan):
                st.chan[i][:] = chan
            st.drag_measured = int(ctrl.drag == "measured")
            st.ref_rate_filter = ctrl.ref_rate_filter
        for layer in (0, 1):
            for i, row in enumerate(alloc._inv_rows[layer]):
                st.inv[layer][i][:] = row
            st.unit[layer][:] = alloc._unit[layer]
            st.room[layer] = alloc._room[layer]
        st.lo[:], st.hi[:] = alloc._low, alloc._high
        st.handover, st.min_eff = alloc.handover, alloc.min_effectiveness
        noise = loop.noise
        st.noise = int(noise is not None and noise.active)
        if st.noise:
            st.noise_sigma[:] = (noise.pos, noise.vel, noise.euler, noise.omega)
        st.delay = loop.delay
        self._times = np.ctypeslib.as_array(st.ref_time)
        self._refs = np.ctypeslib.as_array(st.ref)
        self._draws = np.ctypeslib.as_array(st.draws)
        self._log = np.ctypeslib.as_array(st.log)
        self._calls = 0

    def load(self) -> None:
        """Copy the Python controller's and loop's state into C (before a run)."""
        st, loop, ctrl = self.struct, self.loop, self.loop.controller
        st.has_t_prev = int(ctrl._t_prev is not None)
        st.t_prev = ctrl._t_prev or 0.0
        st.last_att_ref[:] = ctrl.last_attitude_ref
        if isinstance(ctrl, PID):
            st.int_pos[:], st.int_att[:] = ctrl._int_pos, ctrl._int_att
        else:
            st.lam[:], st.e2[:] = ctrl.lam, ctrl.e2
            st.has_att_prev = int(ctrl._att_ref_prev is not None)
            st.att_ref_prev[:] = ctrl._att_ref_prev or (0.0, 0.0, 0.0)
            st.att_rate_ref[:] = ctrl._att_rate_ref
        st.npending = len(loop._pending)
        for i, command in enumerate(loop._pending):
            st.pending[i][:] = command
        st.calls = self._calls = loop.calls
        st.ref_count = st.ref_next = st.error = st.log_every = st.log_rows = 0

    def save(self) -> None:
        """Write C's state back to the Python controller and loop (after a run)."""
        st, loop, ctrl = self.struct, self.loop, self.loop.controller
        ctrl._t_prev = st.t_prev if st.has_t_prev else None
        ctrl.last_attitude_ref = tuple(st.last_att_ref)
        if isinstance(ctrl, PID):
            ctrl._int_pos, ctrl._int_att = list(st.int_pos), list(st.int_att)
        else:
            ctrl.lam, ctrl.e2 = list(st.lam), list(st.e2)
            ctrl._att_ref_prev = tuple(st.att_ref_prev) if st.has_att_prev else None
            ctrl._att_rate_ref = list(st.att_rate_ref)
        loop._pending = [list(st.pending[i]) for i in range(st.npending)]
        if st.calls > self._calls:
            r = st.last_ref
            loop.last_reference = Reference(tuple(r[0:3]), tuple(r[3:6]), tuple(r[6:9]), r[9])
            loop.last_wrench = Wrench(st.last_wrench[0], tuple(st.last_wrench[1:4]))
            loop.last_command = list(st.last_command)
        loop.calls = st.calls

    def prepare(self, t: float, periods: int) -> int:
        """Tabulate the references (and noise draws) of the next updates, the first at ``t``.

        Returns how many it tabulated: ``periods``, or the table's size if that is smaller.
        The update times are predicted as MuJoCo advances time, one ``+= timestep`` a step
        (``np.add.accumulate`` adds in order, as MuJoCo does). A reference with a
        ``constant_until(t)`` method (:class:`~huauv_mj.scenarios.StepReference`) is called
        once per stretch of constant set point; any other is called at every update.
        """
        loop, st = self.loop, self.struct
        k = min(periods, native.REF_MAX)
        dt, steps, reference = loop.timestep, loop.steps, loop.reference
        clock = np.full(k * steps, dt)
        clock[0] = t
        times = np.add.accumulate(clock)[::steps]
        self._times[:k] = times
        until = getattr(reference, "constant_until", None)
        i = 0
        while i < k:
            ti = float(times[i])
            r = reference(ti)
            end = i + 1
            if until is not None:  # the updates before ``until`` share this set point
                end = max(end, i + int(np.searchsorted(times[i:], until(ti))))
            self._refs[i:end] = (*r.pos, *r.vel, *r.acc, r.yaw)
            i = end
        if st.noise:
            self._draws[:k] = loop.rng.standard_normal(12 * k).reshape(k, 12)
        st.ref_count, st.ref_next = k, 0
        return k

    def start_log(self, every: int, gate: ContactGate) -> None:
        """Log a row every ``every`` updates from the next one; gate contacts as ``gate``
        would, looking one control period ahead."""
        st = self.struct
        st.log_every, st.log_phase, st.log_rows = every, 0, 0
        st.gate_active = int(gate.active)
        if gate.active:
            st.gate_floor, st.gate_radius = gate.floor, gate.radius
            st.gate_margin = gate.margin
            st.gate_horizon = self.loop.steps * self.loop.timestep

    def take_rows(self) -> np.ndarray:
        """The rows logged since the last call (a copy), in ``stepping.ROW``'s columns."""
        st = self.struct
        rows = self._log[: st.log_rows].copy()
        st.log_rows = 0
        return rows

    def check(self, time: float) -> None:
        """Raise if an update since the last :meth:`prepare` failed."""
        if self.struct.error:
            why = _ERRORS.get(self.struct.error, "unknown error")
            raise CompiledControlError(f"compiled control at t = {time:.6f} s: {why}")

    def logged(self) -> list[float]:
        """The last update's reference position, attitude reference and wrench (log columns)."""
        st = self.struct
        return [*st.last_ref[0:3], *st.last_att_ref, *st.last_wrench]
