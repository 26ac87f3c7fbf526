"""The fixed-rate control loop, run inside MuJoCo's ``mjcb_control`` for one model.

Every ``1 / rate`` seconds of simulated time the loop reads the (optionally noisy) state,
asks the law for a wrench, allocates it to the rotors and writes ``ctrl``. Between updates
``ctrl`` is left as it is: a zero-order hold. The update instants are whole numbers of
physics steps, so the rate must divide the timestep exactly. The update itself is
:mod:`huauv_mj.sim.control_update`'s, compiled with the law where numba is (``fast``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from controllers import Allocator, Controller, ControllerError, Reference, Wrench
from controllers.base import OUTPUT, REFERENCE, STATE, records
from controllers.law import LawController
from controllers.nominal import MAX_ROTORS, NominalModel
from huauv_mj.core import jit
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.vehicles import VEHICLES, VehicleInfo
from huauv_mj.sim import control_update, python_law
from huauv_mj.sim.control_update import LOOP, N_NOISE, REF_WIDTH, row_width
from huauv_mj.sim.sensing import SensorNoise

__all__ = ["ControlLoop", "ControlLoopError", "REF_MAX", "steps_per_period"]

ReferenceFn = Callable[[float], Reference]
REF_MAX = 1024  # updates tabulated at once (a batch steps that many periods a call)


class ControlLoopError(RuntimeError):
    """An update met no prepared reference (a bug in the caller, not bad input)."""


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
    """A law, an allocator and a reference, clocked by the physics (one vehicle).

    ``controller`` is a :class:`~controllers.law.LawController` (its law is compiled) or any
    object with the :class:`~controllers.base.Controller` interface (run in Python, with a
    warning). ``fast``: None compiles where it can, False runs the same update in Python,
    True compiles or raises. ``fluid`` (a :class:`~huauv_mj.physics.python_fluid.PluginFluid`) says
    where the plugin keeps the log's fluid columns; without it they are filled by ``patch_row``.
    """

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
        fluid: Any = None,
        fast: bool | None = None,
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
        if isinstance(delay, bool) or not isinstance(delay, int) or delay < 0:
            raise ControllerError(f"delay must be a whole number of periods >= 0, got {delay!r}")
        self.delay = delay
        ids = [int(model.actuator(n).id) for n in vehicle.rotors]
        self.n_rotors = len(ids)
        self._ctrl_ids = np.array(ids)
        self.lps = records(LOOP)
        self._configure(model, vehicle, ids, fluid)
        self.times = np.zeros(REF_MAX)
        self.refs = np.zeros((REF_MAX, REF_WIDTH))
        self.draws = np.zeros((REF_MAX, N_NOISE))
        self.pending = np.zeros((delay + 1, MAX_ROTORS))
        self.log = np.zeros((REF_MAX, row_width(self.n_rotors)))
        self._s, self._r, self._o = records(STATE), records(REFERENCE), records(OUTPUT)
        self._work = np.zeros((2, MAX_ROTORS))
        self.on_command: Callable[[Any, list[float], list[float]], None] | None = None
        self.patch_row: Callable[[np.ndarray], None] | None = None
        self._next_step = 0
        self._last_step = -1
        self.fast_args = False
        self._entry: Any = None
        self.cached = False  # whether the compiled update is cached on disk
        self.fast, self.why_python = self._choose(fast)
        self._pre = self._args()
        self._bound: tuple[Any, tuple] = (None, ())
        self._dims = np.zeros(control_update.N_DIMS, dtype=np.int64)
        self._context: Any = None

    def native_entry(self, model: Any) -> tuple[int, int] | None:
        """(address of the compiled update as a C function, address of its context) for
        stepping data of ``model``: the rate divider calls it in ``mjcb_control``; None where
        the update is Python or the loop must see each update (a Python fluid's hooks)."""
        if self._entry is None or self.on_command is not None or self.patch_row is not None:
            return None
        m = self.log.shape
        sizes = (model.nq, model.nv, model.nu, model.na, model.npluginstate)
        self._dims[:] = (REF_MAX, self.pending.shape[0], m[0], m[1], *sizes)
        recs, arrays = self._pre[:5], self._pre[5:10]
        scratch, work = self._pre[10:13], self._pre[13]
        self._context = control_update.context((*recs, *scratch), (*arrays, work), self._dims)
        import ctypes

        return int(self._entry.address), ctypes.addressof(self._context)

    # ---- set-up ------------------------------------------------------------------------

    def _configure(self, model: Any, vehicle: VehicleInfo, ids: list[int], fluid: Any) -> None:
        lp = self.lps[0]
        joint = model.joint(vehicle.joint)
        lp.qadr, lp.vadr = int(joint.qposadr[0]), int(joint.dofadr[0])
        lp.n_rotors = len(ids)
        n = len(ids)
        lp.ctrl_ids[:n] = ids
        lp.act_ids[:n] = [
            int(model.actuator_actadr[a]) if model.actuator_dyntype[a] else -1 for a in ids
        ]
        lp.rotor_gain[:n] = [float(model.actuator_gainprm[a, 0]) for a in ids]
        lp.ctrl_lo[:n] = [float(model.actuator_ctrlrange[a, 0]) for a in ids]
        lp.ctrl_hi[:n] = [float(model.actuator_ctrlrange[a, 1]) for a in ids]
        if fluid is not None:
            lp.fluid = 1
            lp.fluid_density, lp.fluid_disturbance = fluid.density_index, fluid.disturbance_index
            lp.fluid_eff[:n], lp.fluid_surface = fluid.effectiveness_index, fluid.surface_index
        noise = self.noise
        lp.noise = int(noise is not None and noise.active)
        if lp.noise:
            lp.sigma[:] = (noise.pos, noise.vel, noise.euler, noise.omega, noise.surface)
        lp.delay = self.delay

    def _law(self) -> tuple[Callable[..., None], Any, Any, str | None]:
        """The law function, its parameter and memory records, and why it must be Python."""
        c = self.controller
        if isinstance(c, LawController):
            c.configure()  # from the object's settings as they are now
            return type(c).law, c.params, c.memory, None
        # any other Controller: its update in Python, the rest compiled (python_law)
        self._slot, params = python_law.register(c)
        return python_law.law, params, records(python_law.MEMORY), None

    def _choose(self, fast: bool | None) -> tuple[bool, str | None]:
        law, self._params, self._memory, why = self._law()
        self.law = law
        if why is None and fast is not False:
            why = jit.why_disabled()
        if why is None and fast is not False:
            why = self._compile(law)
            if why is None:
                return True, None
        if fast is True:
            raise ParameterError(f"a compiled control loop was requested, but {why}")
        if why is not None and fast is None:
            warnings.warn(f"the control loop runs in Python: {why}", RuntimeWarning, stacklevel=3)
        self._one = control_update.make(law, self._params.dtype, self._memory.dtype, False).one
        self._entry, self.fast_args = None, False
        return False, why if fast is None else "fast=False"

    def _compile(self, law: Callable[..., None]) -> str | None:
        """Compile the update with ``law`` (a call that finds no reference, and so changes
        nothing), cached on disk if it can be; None, or why it failed."""
        why = None
        for cache in (True, False):  # a law from a module numba cannot import: no cache
            try:
                kernels = control_update.make(
                    law, self._params.dtype, self._memory.dtype, True, cache
                )
                self._one, self._entry, self.fast_args = kernels.one, kernels.entry, True
                self._one(*self._args(), np.zeros(7), np.zeros(6), np.zeros(self.n_rotors),
                          np.zeros(0), np.zeros(1), 0.0)  # fmt: skip
                self.cached = cache
                return None
            except Exception as exc:  # numba's typing and lowering errors
                why = f"the law did not compile ({str(exc).strip().splitlines()[0]})"
            finally:
                self.lps[0].error = 0
        return why

    def _args(self) -> tuple:
        """The update's arguments before the data's: arrays of one record each (plain
        ndarrays for numba, whose argument typing is fastest for them)."""
        recs = (self._params, self._memory, self.nominal.records, self.allocator.records,
                self.lps)  # fmt: skip
        scratch = (self._s, self._r, self._o)
        if self.fast_args:
            recs = tuple(r.view(np.ndarray) for r in recs)
            scratch = tuple(r.view(np.ndarray) for r in scratch)
        return (*recs, self.times, self.refs, self.draws, self.pending, self.log, *scratch,
                self._work)  # fmt: skip

    def stackable(self) -> dict[str, np.ndarray]:
        """The records and tables that :meth:`adopt` moves, by its keys (but ``pending``)."""
        return {"lps": self.lps, "times": self.times, "refs": self.refs, "draws": self.draws,
                "log": self.log, "s": self._s, "r": self._r, "o": self._o, "work": self._work,
                "params": self._params, "memory": self._memory,
                "nominal": self.nominal.records, "allocator": self.allocator.records}  # fmt: skip

    @property
    def phase(self) -> tuple[int, int]:
        """Where the schedule stands: the next update's step and the last step seen."""
        return self._next_step, self._last_step

    @phase.setter
    def phase(self, value: tuple[int, int]) -> None:
        self._next_step, self._last_step = value

    def adopt(self, store: dict[str, Any]) -> None:
        """Move this loop's records and tables into ``store``'s views (same shapes; keys
        lps, times, refs, draws, pending, log, s, r, o, work, params, memory, nominal,
        allocator), with their contents: :mod:`huauv_mj.sim.batch` stacks many loops this way."""
        for key in ("lps", "times", "refs", "draws", "log", "s", "r", "o", "work"):
            attr = f"_{key}" if key in ("s", "r", "o", "work") else key
            store[key][...] = getattr(self, attr)
            setattr(self, attr, store[key])
        rows = self.pending.shape[0]
        store["pending"][:rows] = self.pending
        self.pending = store["pending"]
        store["params"][...], store["memory"][...] = self._params, self._memory
        self._params, self._memory = store["params"], store["memory"]
        if isinstance(self.controller, LawController):
            self.controller.params, self.controller.memory = self._params, self._memory
        for key, owner in (("nominal", self.nominal), ("allocator", self.allocator)):
            store[key][...] = owner.records
            owner.records, owner.record = store[key], store[key][0]
        self._pre = self._args()
        self._entry = None  # stepped by the batch, never from mjcb_control

    # ---- running -----------------------------------------------------------------------

    def reset(self) -> None:
        reset = getattr(self.controller, "reset", None)
        if reset is not None:
            reset()
        lp = self.lps[0]
        lp.npending = lp.calls = lp.ref_count = lp.ref_next = lp.error = 0
        lp.draw_count = lp.draw_next = lp.log_rows = 0
        self._next_step = 0
        self._last_step = -1
        if getattr(self, "_slot", None) is not None:
            self._slot.error = None

    def first_offset(self, time: float) -> int:
        """Steps from ``time`` to the loop's next update (0 unless stepped by hand to the
        middle of a period)."""
        k = round(time / self.timestep)
        if k < self._last_step or k >= self._next_step:
            return 0
        return self._next_step - k

    def prepare(
        self, t: float, periods: int, offset: int = 0, times: np.ndarray | None = None
    ) -> int:
        """Tabulate the references (and noise draws) of the next updates, the first
        ``offset`` steps after ``t``.

        Returns how many it tabulated: ``periods``, or :data:`REF_MAX` if that is smaller.
        The update times are predicted as MuJoCo advances time, one ``+= timestep`` a step
        (``np.add.accumulate`` adds in order, as MuJoCo does). A reference with a
        ``constant_until(t)`` method (:class:`~huauv_mj.experiments.scenarios.StepReference`) is
        called once per stretch of constant set point; any other is called at every update.
        ``times``: those predicted times, given (:meth:`update_times`).
        """
        k = min(periods, REF_MAX)
        if times is None:
            times = self.update_times(t, k, offset)
        times = times[:k]
        self.times[:k] = times
        until = getattr(self.reference, "constant_until", None)
        i = 0
        while i < k:
            ti = float(times[i])
            r = self.reference(ti)
            end = i + 1
            if until is not None:  # the updates before ``until`` share this set point
                end = max(end, i + int(np.searchsorted(times[i:k], until(ti))))
            self.refs[i:end] = (*r.pos, *r.vel, *r.acc, r.yaw)
            i = end
        lp = self.lps[0]
        if lp.noise:
            w = N_NOISE if lp.sigma[4] > 0 else N_NOISE - 1  # a surface draw only if noisy
            self.draws[:k, :w] = self.rng.standard_normal(w * k).reshape(k, w)
            lp.draw_count, lp.draw_next = k, 0
        lp.ref_count, lp.ref_next = k, 0
        return k

    def update_times(self, t: float, k: int, offset: int = 0) -> np.ndarray:
        """The times of the next ``k`` updates, the first ``offset`` steps after ``t``, as
        MuJoCo's ``time += timestep`` reaches them."""
        clock = np.full(offset + k * self.steps, self.timestep)
        clock[0] = t
        return np.add.accumulate(clock)[offset :: self.steps][:k]

    def start_log(self, every: int) -> None:
        """Log a row every ``every`` updates, from the next one."""
        lp = self.lps[0]
        lp.log_every, lp.log_phase, lp.log_rows = every, 0, 0

    def take_rows(self) -> np.ndarray:
        """The rows logged since the last call (a copy), in ``stepping.ROW``'s columns."""
        lp = self.lps[0]
        rows = self.log[: lp.log_rows].copy()
        lp.log_rows = 0
        return rows

    def control(self, m: Any, d: Any) -> None:
        """The ``mjcb_control`` handler (the C divider calls it only on due steps)."""
        if self.lps[0].error == 4:  # the compiled update stopped: the controller raised
            self.raise_failure()
        k = round(d.time / self.timestep)
        if k < self._last_step:  # time went backwards: the data was reset
            self._next_step = k
        self._last_step = k
        if k < self._next_step:
            return
        self._next_step = k + self.steps
        old = d.ctrl[self._ctrl_ids].tolist() if self.on_command is not None else None
        rows = self.lps[0].log_rows if self.patch_row is not None else 0
        if self._bound[0] is not d:  # the data's arrays, bound once per MjData
            self._bound = (d, (*self._pre, d.qpos, d.qvel, d.ctrl, d.act, d.plugin_state))
        args = (*self._bound[1], d.time)
        if not self._one(*args):
            lp = self.lps[0]
            if lp.error in (1, 2):  # stepped by hand: tabulate this one update
                lp.error = 0
                self.prepare(d.time, 1)
                self._one(*args)
            if lp.error == 4:
                self.raise_failure()
            if lp.error:
                why = control_update.ERRORS.get(int(lp.error), "unknown error")
                raise ControlLoopError(f"control update at t = {d.time:.6f} s: {why}")
        if old is not None:
            self.on_command(d, old, d.ctrl[self._ctrl_ids].tolist())  # type: ignore[misc]
        if self.patch_row is not None and self.lps[0].log_rows > rows:
            self.patch_row(self.log[rows])

    def raise_failure(self) -> None:
        """Raise what a Python controller's update raised (the update's error code 4)."""
        self.lps[0].error = 0
        slot = getattr(self, "_slot", None)
        exc = slot.error if slot is not None else None
        if slot is not None:
            slot.error = None
        if exc is None:
            raise ControlLoopError("the controller's update failed, and left no exception")
        raise exc

    # ---- what the last update did --------------------------------------------------------

    @property
    def calls(self) -> int:
        return int(self.lps[0].calls)

    @property
    def last_reference(self) -> Reference | None:
        lp = self.lps[0]
        if not lp.calls:
            return None
        r = lp.last_ref.tolist()
        return Reference(tuple(r[0:3]), tuple(r[3:6]), tuple(r[6:9]), r[9])

    @property
    def last_wrench(self) -> Wrench:
        w = self.lps[0].last_wrench.tolist()
        return Wrench(w[0], tuple(w[1:4]))

    @property
    def last_command(self) -> list[float]:
        return self.lps[0].last_command[: self.n_rotors].tolist()
