"""The fixed-rate control loop, run inside MuJoCo's ``mjcb_control`` for one model.

Every ``1 / rate`` seconds of simulated time the loop reads the (optionally noisy) state,
asks the controller for a wrench, allocates it to the eight rotors and writes ``ctrl``. Between
updates ``ctrl`` is left as it is: a zero-order hold. The update instants are whole numbers of
physics steps, so the rate must divide the timestep exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from controllers import Allocator, Controller, ControllerError, Reference, Wrench
from controllers.nominal import NominalModel
from huauv_mj.sensing import SensorNoise, read_state
from huauv_mj.vehicles import VEHICLES, VehicleInfo

__all__ = ["ControlLoop", "steps_per_period"]

ReferenceFn = Callable[[float], Reference]


def steps_per_period(rate: float, timestep: float) -> int:
    """Physics steps per control period; raises unless ``rate`` divides the timestep."""
    if (
        isinstance(rate, bool)
        or not isinstance(rate, int | float)
        or not math.isfinite(rate)
        or rate <= 0
    ):
        raise ControllerError(f"control rate must be a positive number of Hz, got {rate!r}")
    ratio = 1.0 / (rate * timestep)
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise ControllerError(
            f"control rate {rate} Hz is not a whole number of {timestep} s physics steps "
            f"(1/(rate*dt) = {ratio:.6g})"
        )
    return n


class ControlLoop:
    """A controller, an allocator and a reference, clocked by the physics."""

    def __init__(
        self,
        model: Any,
        controller: Controller,
        reference: ReferenceFn,
        rate: float = 100.0,
        noise: SensorNoise | None = None,
        seed: int | None = None,
        allocator: Allocator | None = None,
        delay: int = 0,
        vehicle: VehicleInfo | None = None,
    ) -> None:
        self.controller = controller
        self.reference = reference
        self.rate = float(rate)
        self.timestep = float(model.opt.timestep)
        self.steps = steps_per_period(rate, self.timestep)
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        nominal = getattr(controller, "model", None)
        self.nominal = nominal if isinstance(nominal, NominalModel) else NominalModel()
        self.allocator = allocator or Allocator(self.nominal.params)
        vehicle = vehicle or VEHICLES[self.nominal.params.layout]
        joint = model.joint(vehicle.joint)
        self._qadr = int(joint.qposadr[0])
        self._vadr = int(joint.dofadr[0])
        ids = [int(model.actuator(n).id) for n in vehicle.rotors]
        self._ctrl_ids = np.array(ids)
        # rotors 1-8 usually sit in ctrl[i0 : i0 + 8]: a slice is cheaper than fancy indexing
        contiguous = ids == list(range(ids[0], ids[0] + 8))
        self._ctrl_slice = slice(ids[0], ids[0] + 8) if contiguous else self._ctrl_ids
        if isinstance(delay, bool) or not isinstance(delay, int) or delay < 0:
            raise ControllerError(f"delay must be a whole number of periods >= 0, got {delay!r}")
        self.delay = delay
        self._pending: list[list[float]] = []
        self.calls = 0
        self._next_step = 0
        self._last_step = -1
        self.last_wrench = Wrench(0.0, (0.0, 0.0, 0.0))
        self.last_reference: Reference | None = None
        self.last_command: list[float] = [0.0] * len(ids)
        self.on_command: Callable[[Any, list[float], list[float]], None] | None = None

    def reset(self) -> None:
        self.controller.reset()
        self._pending = []
        self.calls = 0
        self._next_step = 0
        self._last_step = -1

    def control(self, m: Any, d: Any) -> None:
        """The ``mjcb_control`` handler."""
        k = round(d.time / self.timestep)
        if k < self._last_step:  # time went backwards: the data was reset
            self._next_step = k
        self._last_step = k
        if k < self._next_step:
            return
        self._next_step = k + self.steps
        qa, va = self._qadr, self._vadr
        state = read_state(
            d.qpos[qa : qa + 7].tolist(), d.qvel[va : va + 6].tolist(), self.noise, self.rng
        )
        t = d.time
        ref = self.reference(t)
        wrench = self.controller.update(state, ref, t)
        eff = self.nominal.layer_effectiveness(state.pos[2], state.euler)
        command = self.allocator.allocate_list(wrench, state.pos[2], eff)
        if self.delay:  # a fault: the command reaches the rotors ``delay`` periods late
            self._pending.append(command)
            if len(self._pending) <= self.delay:
                command = d.ctrl[self._ctrl_slice].tolist()  # hold what the rotors have
            else:
                command = self._pending.pop(0)
        if self.on_command is not None:
            self.on_command(d, d.ctrl[self._ctrl_slice].tolist(), command)
        d.ctrl[self._ctrl_slice] = command
        self.calls += 1
        self.last_wrench = wrench
        self.last_reference = ref
        self.last_command = command
