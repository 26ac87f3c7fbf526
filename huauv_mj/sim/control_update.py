"""One control update of the fixed-rate loop, for one vehicle or many, written once.

:func:`make` builds, for a law (:mod:`controllers.law`), the update that
:class:`~huauv_mj.sim.control_loop.ControlLoop` runs in a vehicle's ``mjcb_control`` (alone, or
in a ``mujoco.batch``) and, without the rate divider, that :mod:`huauv_mj.sim.batch` runs for N
vehicles between ``mujoco.batch`` steps: it reads the state
(with the sensor noise drawn ahead), evaluates the law, the nominal model's rotor
effectiveness and the allocator, holds the command back by the delay fault, writes ``ctrl``
and logs a row (:data:`huauv_mj.sim.log.ROW`). With numba it is compiled with the law
(:mod:`huauv_mj.core.jit`); without, it is the same Python.

The reference is not evaluated here: Python tabulates it ahead for the next updates, each
row tagged with the simulated time of the update it is for
(:meth:`~huauv_mj.sim.control_loop.ControlLoop.prepare`), and an update finds its row or fails
with an error code.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from controllers.allocation import allocate
from controllers.nominal import MAX_ROTORS, layer_effectiveness
from huauv_mj.core import jit
from huauv_mj.core.jit import enabled, jitable, kernel
from huauv_mj.sim.log import ROTOR_KEYS, ROW, row_width
from huauv_mj.sim.sensing import quat_to_euler

__all__ = ["ERRORS", "LOOP", "N_NOISE", "REF_WIDTH", "Kernels", "context", "make", "row_width"]

REF_WIDTH = 10  # pos, vel, acc, yaw
N_NOISE = 13  # the noise draws of one update: pos, vel, euler, omega (3 each), surface
ERRORS = {
    1: "no reference was prepared for the update",
    2: "the update time was not predicted",
    3: "no sensor noise was drawn for the update",
    4: "the controller's update failed",
}

# the loop's configuration (written once) and its state between updates, per vehicle
LOOP = np.dtype(
    [
        ("qadr", "i8"),
        ("vadr", "i8"),  # the vehicle's free joint in qpos and qvel
        ("n_rotors", "i8"),
        ("ctrl_ids", "i8", MAX_ROTORS),
        ("act_ids", "i8", MAX_ROTORS),  # >= 0: a lagged rotor, thrusting with act[act_ids]
        ("rotor_gain", "f8", MAX_ROTORS),  # thrust per unit command (the actuator's gain)
        ("ctrl_lo", "f8", MAX_ROTORS),
        ("ctrl_hi", "f8", MAX_ROTORS),  # the plant's ctrlrange, which MuJoCo clamps to
        ("fluid", "i8"),  # 1: the fluid's outputs are in plugin_state at the indices below
        ("fluid_density", "i8"),
        ("fluid_disturbance", "i8"),
        ("fluid_eff", "i8", MAX_ROTORS),
        ("fluid_surface", "i8"),  # the water's height above the CoM (the surface sensor)
        ("noise", "i8"),
        ("sigma", "f8", N_NOISE - 8),  # pos, vel, euler, omega, surface standard deviations
        ("delay", "i8"),
        ("npending", "i8"),
        ("ref_next", "i8"),
        ("ref_count", "i8"),
        ("draw_next", "i8"),
        ("draw_count", "i8"),
        ("log_every", "i8"),  # 0: no rows
        ("log_phase", "i8"),
        ("log_rows", "i8"),
        ("calls", "i8"),
        ("error", "i8"),  # an ERRORS code, 0: none
        ("last_ref", "f8", REF_WIDTH),
        ("last_wrench", "f8", 4),
        ("last_command", "f8", MAX_ROTORS),
    ],
    align=True,
)


def _offsets() -> dict[str, tuple[int, int]]:
    """Each log key's first column, as (fixed part, rotor columns before it): the column is
    fixed + n_rotors * that count (from :data:`huauv_mj.sim.log.ROW`, the one schema)."""
    out, fixed, rotors = {}, 0, 0
    for key, width in ROW:
        out[key] = (fixed, rotors)
        if key in ROTOR_KEYS:
            rotors += 1
        else:
            fixed += width
    return out


_AT = _offsets()
# _log_row writes qpos (pos, quat) and qvel (vel, omega) as runs: the schema must keep them so
assert _AT["quat"][0] == _AT["pos"][0] + 3 and _AT["omega"][0] == _AT["vel"][0] + 3
assert _AT["euler"][0] == _AT["quat"][0] + 4 and _AT["vel"][0] == _AT["euler"][0] + 3
T_AT, POS_AT, EULER_AT, VEL_AT = _AT["t"][0], _AT["pos"][0], _AT["euler"][0], _AT["vel"][0]
CTRL_AT, CTRL_N = _AT["ctrl"]
THRUST_AT, THRUST_N = _AT["rotor_thrust"]
DENSITY_AT, DENSITY_N = _AT["density"]
DIST_AT, DIST_N = _AT["disturbance"]
REFPOS_AT, REFPOS_N = _AT["ref_pos"]
REFEUL_AT, REFEUL_N = _AT["ref_euler"]
WRENCH_AT, WRENCH_N = _AT["wrench"]


@jitable
def _log_row(lp, s_true, o, row, qpos, qvel, ctrl, act, fluid, time):
    """A row at a period's first step, once its command is in place: the state at the step's
    start, the command, the fluid's outputs for the step (the plugin has run its passive
    stage, so its density, disturbance and rotor effectiveness are in ``fluid``; a rotor's
    thrust is that effectiveness times MuJoCo's force for its command) and the law's."""
    n, q, v = lp.n_rotors, lp.qadr, lp.vadr
    row[T_AT] = time
    for i in range(7):
        row[POS_AT + i] = qpos[q + i]
    row[EULER_AT], row[EULER_AT + 1], row[EULER_AT + 2] = s_true[0], s_true[1], s_true[2]
    for i in range(6):
        row[VEL_AT + i] = qvel[v + i]
    k, kt = CTRL_AT + CTRL_N * n, THRUST_AT + THRUST_N * n
    for i in range(n):
        row[k + i] = ctrl[lp.ctrl_ids[i]]
        if lp.fluid:
            u = act[lp.act_ids[i]] if lp.act_ids[i] >= 0 else ctrl[lp.ctrl_ids[i]]
            u = lp.ctrl_lo[i] if u < lp.ctrl_lo[i] else (lp.ctrl_hi[i] if u > lp.ctrl_hi[i] else u)
            row[kt + i] = fluid[lp.fluid_eff[i]] * (lp.rotor_gain[i] * u)
        else:
            row[kt + i] = math.nan
    row[DENSITY_AT + DENSITY_N * n] = fluid[lp.fluid_density] if lp.fluid else math.nan
    k = DIST_AT + DIST_N * n
    for i in range(6):
        row[k + i] = fluid[lp.fluid_disturbance] if lp.fluid else math.nan
    k, ke = REFPOS_AT + REFPOS_N * n, REFEUL_AT + REFEUL_N * n
    for i in range(3):
        row[k + i] = lp.last_ref[i]
        row[ke + i] = o.attitude_ref[i]
    k = WRENCH_AT + WRENCH_N * n
    row[k] = o.thrust
    for i in range(3):
        row[k + 1 + i] = o.moments[i]


class Kernels(NamedTuple):
    """A law's update: for one vehicle from Python (``one``, its records as arrays of one
    record), for N vehicles (``many``), and as a C function (``entry``, compiled only:
    ``int entry(void** ctx, double time, double* qpos, double* qvel, double* ctrl,
    double* act, double* plugin_state)``, ``ctx`` the addresses :func:`context` lists) that
    the rate divider calls from ``mjcb_control`` with no Python in between."""

    one: Callable[..., int]
    many: Callable[..., None]
    entry: Any


def make(
    law: Callable[..., None],
    params: np.dtype,
    memory: np.dtype,
    compiled: bool = True,
    cache: bool = True,
) -> Kernels:
    """The update for ``law`` (its records of dtypes ``params`` and ``memory``), compiled
    where ``compiled`` and the fast path is on (memoised), and cached on disk with ``cache``
    (numba can cache only laws of importable modules)."""
    key = (law, params, memory, compiled and enabled(), cache)
    if key not in _MADE:
        _MADE[key] = _build(law, params, memory, key[-2], cache)
    return _MADE[key]


_MADE: dict[Any, Kernels] = {}

# the dimensions the C entry reads from its context: tables, pending rows, log rows and
# width, then the sizes of qpos, qvel, ctrl, act and plugin_state
N_DIMS = 9
N_CONTEXT = 15


def context(records: tuple, arrays: tuple, dims: np.ndarray) -> Any:
    """The C entry's context: the addresses of the loop's records (params, memory, nominal,
    allocator, loop), tables (times, refs, draws, pending, log), scratch records (state,
    reference, output), work array and ``dims`` (:data:`N_DIMS` int64). The arrays must
    outlive it and never move."""
    import ctypes

    ptrs = [a.ctypes.data for a in (*records[:5], *arrays[:5], *records[5:], arrays[5], dims)]
    return (ctypes.c_void_p * N_CONTEXT)(*ptrs)


def _build(
    law: Callable[..., None], params: np.dtype, memory: np.dtype, compiled: bool, cache: bool
) -> Kernels:
    @jitable
    def update(p, mem, nm, al, lp, times, refs, draws, pending, log, s, r, o, work,
               qpos, qvel, ctrl, act, fluid, time):  # fmt: skip
        """One update at ``time``: 1 done, 0 failed (``lp.error`` says why)."""
        k = lp.ref_next
        if k >= lp.ref_count:
            lp.error = 1
            return 0
        if times[k] != time:
            lp.error = 2
            return 0
        if lp.noise and lp.draw_next >= lp.draw_count:
            lp.error = 3
            return 0
        lp.ref_next = k + 1
        ref = refs[k]
        for i in range(3):
            r.pos[i], r.vel[i], r.acc[i] = ref[i], ref[3 + i], ref[6 + i]
        r.yaw = ref[9]
        qa, va = lp.qadr, lp.vadr
        roll, pitch, yaw = quat_to_euler(qpos[qa + 3], qpos[qa + 4], qpos[qa + 5], qpos[qa + 6])
        s_true = (roll, pitch, yaw)
        for i in range(3):
            s.pos[i] = qpos[qa + i]
            s.vel[i] = qvel[va + i]
            s.euler[i] = s_true[i]
            s.omega[i] = qvel[va + 3 + i]
        s.surface = -fluid[lp.fluid_surface] if lp.fluid else math.nan
        if lp.noise:  # huauv_mj.sim.sensing.read_state's order of draws
            nz = draws[lp.draw_next]
            lp.draw_next += 1
            for i in range(3):
                s.pos[i] = s.pos[i] + lp.sigma[0] * nz[i]
                s.vel[i] = s.vel[i] + lp.sigma[1] * nz[3 + i]
                s.euler[i] = s.euler[i] + lp.sigma[2] * nz[6 + i]
                s.omega[i] = s.omega[i] + lp.sigma[3] * nz[9 + i]
            s.surface = s.surface + lp.sigma[4] * nz[12]
        law(p, mem, nm, s, r, time, o)
        if o.failed:  # a Python controller raised (huauv_mj.sim.python_law): stop here
            o.failed = 0
            lp.error = 4
            return 0
        n = lp.n_rotors
        eff, command = work[0], work[1]
        layer_effectiveness(nm, s.pos[2], s.euler[0], s.euler[1], eff)
        allocate(al, o.thrust, o.moments[0], o.moments[1], o.moments[2], s.pos[2], eff, command)
        if lp.delay > 0:  # a fault: the command reaches the rotors ``delay`` periods late
            m = lp.npending
            for i in range(n):
                pending[m, i] = command[i]
            m += 1
            if m <= lp.delay:  # hold what the rotors have
                for i in range(n):
                    command[i] = ctrl[lp.ctrl_ids[i]]
            else:
                for i in range(n):
                    command[i] = pending[0, i]
                m -= 1
                for j in range(m):
                    for i in range(n):
                        pending[j, i] = pending[j + 1, i]
            lp.npending = m
        for i in range(n):
            ctrl[lp.ctrl_ids[i]] = command[i]
            lp.last_command[i] = command[i]
        lp.calls += 1
        for i in range(REF_WIDTH):
            lp.last_ref[i] = ref[i]
        lp.last_wrench[0] = o.thrust
        for i in range(3):
            lp.last_wrench[1 + i] = o.moments[i]
        if lp.log_every:
            phase = lp.log_phase
            lp.log_phase = (phase + 1) % lp.log_every
            if phase == 0 and lp.log_rows < log.shape[0]:
                _log_row(lp, s_true, o, log[lp.log_rows], qpos, qvel, ctrl, act, fluid, time)
                lp.log_rows += 1
        return 1

    def one(P, MEM, NM, AL, LP, times, refs, draws, pending, log, S, R, OUT, work,
            qpos, qvel, ctrl, act, fluid, time):  # fmt: skip
        """:func:`update` for one vehicle, its records given as arrays of one record."""
        return update(P[0], MEM[0], NM[0], AL[0], LP[0], times, refs, draws, pending, log,
                      S[0], R[0], OUT[0], work, qpos, qvel, ctrl, act, fluid, time)  # fmt: skip

    def many(P, MEM, NM, AL, LP, TIMES, REFS, DRAWS, PENDING, LOG, S, R, OUT, WORK,
             QPOS, QVEL, CTRL, ACT, FLUID, TIME, sims, alive):  # fmt: skip
        """:func:`update` for every vehicle j with ``alive[j]``: row j of the loop's arrays,
        row ``sims[j]`` of the simulations' (``QPOS``, ..., ``TIME``)."""
        for j in range(P.shape[0]):
            if alive[j]:
                i = sims[j]
                update(P[j], MEM[j], NM[j], AL[j], LP[j], TIMES[j], REFS[j], DRAWS[j],
                       PENDING[j], LOG[j], S[j], R[j], OUT[j], WORK[j],
                       QPOS[i], QVEL[i], CTRL[i], ACT[i], FLUID[i], TIME[i])  # fmt: skip

    if not compiled:
        return Kernels(one, many, None)
    return Kernels(kernel(one, cache), kernel(many, cache), _entry(update, params, memory, cache))


def _entry(update: Callable[..., int], params: np.dtype, memory: np.dtype, cache: bool) -> Any:
    """``update`` as a C function of (context, time, the data's arrays)."""
    import numba
    from numba import carray, types

    from controllers.allocation import ALLOCATOR
    from controllers.base import OUTPUT, REFERENCE, STATE
    from controllers.nominal import NOMINAL

    f8p = types.CPointer(types.float64)
    sig = types.int32(types.CPointer(types.voidptr), types.float64, f8p, f8p, f8p, f8p, f8p)

    def entry(ctx, time, qpos, qvel, ctrl, act, fluid):
        dims = carray(ctx[14], N_DIMS, np.int64)
        p = carray(ctx[0], 1, params)
        mem = carray(ctx[1], 1, memory)
        nm = carray(ctx[2], 1, NOMINAL)
        al = carray(ctx[3], 1, ALLOCATOR)
        lp = carray(ctx[4], 1, LOOP)
        times = carray(ctx[5], dims[0], np.float64)
        refs = carray(ctx[6], (dims[0], REF_WIDTH), np.float64)
        draws = carray(ctx[7], (dims[0], N_NOISE), np.float64)
        pending = carray(ctx[8], (dims[1], MAX_ROTORS), np.float64)
        log = carray(ctx[9], (dims[2], dims[3]), np.float64)
        s = carray(ctx[10], 1, STATE)
        r = carray(ctx[11], 1, REFERENCE)
        o = carray(ctx[12], 1, OUTPUT)
        work = carray(ctx[13], (2, MAX_ROTORS), np.float64)
        return update(p[0], mem[0], nm[0], al[0], lp[0], times, refs, draws, pending, log,
                      s[0], r[0], o[0], work, carray(qpos, dims[4]), carray(qvel, dims[5]),
                      carray(ctrl, dims[6]), carray(act, dims[7]), carray(fluid, dims[8]),
                      time)  # fmt: skip

    entry.__qualname__ = f"{entry.__qualname__}_{jit.digest(entry)}"  # as jit.kernel's cache
    return numba.cfunc(sig, cache=cache, nopython=True)(entry)
