"""``huauv bench``'s step figures: bare ``mj_step``, MuJoCo's share, the plant and the closed loop.

The host's speed swings by half for seconds at a time (docs/performance.md), so the floors
and the closed loops are timed in rounds, each round one block of each in turn, and each
figure is its best block: a ratio of two figures then compares blocks a few milliseconds
apart, not two runs seconds apart.
"""

from __future__ import annotations

import time

__all__ = ["per_step", "step_costs"]

ROUNDS = 8  # blocks of each figure, interleaved
HOLD = 1000  # steps the plant floor holds a command for, from the hover (it tilts 7° in 1 s)


def per_step(fn, steps: int) -> float:
    """µs per step of ``fn()``, which steps ``steps`` times."""
    t = time.perf_counter()
    fn()
    return (time.perf_counter() - t) / steps * 1e6


def step_costs(steps: int = 50000) -> dict:
    """µs per physics step: bare, MuJoCo's share of our loop, the plant, and closed loop.

    ``bare`` is ``mj_step`` as the bindings ship it (profiler clock and sensors on) from the
    hover keyframe; ``floor`` is the same with what :class:`~huauv_mj.sim.simulation.Simulation`
    leaves out (the profiler clock, the MJCF sensors, contacts far from the seabed), i.e.
    MuJoCo's own share of a closed-loop step; ``plant`` is the closed loop's own model (its
    fluid too) stepped with no controller, from the closed loop's hover with its last command
    held, :data:`HOLD` steps at a time. Closed loop is a ``Simulation`` hovering at 2 m with
    each controller at 100 Hz (a set point, tabulated as the manoeuvres' are), its loop
    compiled (numba), and the same in Python (one run of ``steps`` each). Floor, plant and
    the compiled loops are timed in :data:`ROUNDS` interleaved rounds of ``steps / ROUNDS``
    steps, each figure its best round.
    """
    import mujoco

    from huauv_mj.bench.fluid import best_of
    from huauv_mj.core import jit
    from huauv_mj.experiments.scenarios import Segment, StepReference
    from huauv_mj.physics import native
    from huauv_mj.physics.model import load_model
    from huauv_mj.sim.simulation import Simulation

    model = load_model(plugin=False)  # the scene without any fluid
    data = mujoco.MjData(model)
    block = min(steps, 10000)  # from the keyframe again every 10 s: it drifts without fluid

    def stepping(n: int) -> float:
        def blocks() -> None:
            for _ in range(max(n // block, 1)):
                mujoco.mj_resetDataKeyframe(model, data, model.key("hover").id)
                mujoco.mj_step(model, data, nstep=min(n, block))

        return per_step(blocks, max(n // block, 1) * min(n, block))

    def hover() -> StepReference:
        return StepReference((0.0, 0.0, 2.0), (Segment(0.0, (0.0, 0.0, 2.0), "hover"),))

    out: dict = {"bare_us_per_step": stepping(steps)}
    sims = {name: Simulation(controller=name, reference=hover())
            for name in ("pid", "backstepping", "robust")}  # fmt: skip
    for sim in sims.values():
        sim.run(5.0)  # compiled (or loaded), and settled at the hover, before timing
    plant = _plant(sims["robust"])
    per = max(HOLD, (steps // ROUNDS) - (steps // ROUNDS) % HOLD)
    off = int(mujoco.mjtDisableBit.mjDSBL_SENSOR | mujoco.mjtDisableBit.mjDSBL_CONTACT)
    flags = model.opt.disableflags

    def case(name: str) -> float:
        if name in sims:
            sim = sims[name]
            return per_step(lambda: sim.run(per * sim.params.timestep), per)
        with native.profiler_suspended():
            if name == "plant":
                return per_step(lambda: plant(per), per)
            model.opt.disableflags = flags | off
            try:
                return stepping(per)
            finally:
                model.opt.disableflags = flags

    best = best_of([(name,) for name in ("floor", "plant", *sims)], ROUNDS, case)
    out["floor_us_per_step"] = best["floor",]
    out["plant_us_per_step"] = best["plant",]
    out["closed_loop_us_per_step_by_controller"] = {k: best[k,] for k in sims}
    python = {}
    for name in sims:
        sim = Simulation(controller=name, reference=hover(), fast=False)
        sim.run(sim.params.timestep * sim.steps)
        n = max(sim.steps, steps - steps % sim.steps)  # whole control periods
        python[name] = per_step(lambda s=sim, n=n: s.run(n * s.params.timestep), n)
    out["closed_loop_python_us_per_step_by_controller"] = python
    out.update(_python_controller(steps, hover()))
    out["closed_loop_compiled"] = jit.enabled()
    out["closed_loop_us_per_step"] = max(out["closed_loop_us_per_step_by_controller"].values())
    out["closed_loop_ratio"] = out["closed_loop_us_per_step"] / out["bare_us_per_step"]
    out["closed_loop_floor_ratio"] = out["closed_loop_us_per_step"] / out["floor_us_per_step"]
    out["closed_loop_plant_floor_ratio"] = out["closed_loop_us_per_step"] / out["plant_us_per_step"]
    out["plant_floor_ratio"] = out["plant_us_per_step"] / out["floor_us_per_step"]
    return out


def _plant(sim):
    """``n`` -> None: steps ``n`` of ``sim``'s model (its fluid, its flags, contacts off as
    the gate has them in the air) on data of its own, from ``sim``'s state now with its
    command held, back to that state every :data:`HOLD` steps."""
    import mujoco

    m = sim.model
    d = mujoco.MjData(m)
    src, when = sim.data, float(sim.data.time)
    state = [a.copy() for a in (src.qpos, src.qvel, src.act, src.ctrl, src.plugin_state)]
    contact = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)

    def plant(n: int) -> None:
        flags = m.opt.disableflags
        m.opt.disableflags = flags | contact
        try:
            for _ in range(n // HOLD):
                d.qpos[:], d.qvel[:], d.act[:], d.ctrl[:], d.plugin_state[:] = state
                d.time = when
                mujoco.mj_step(m, d, nstep=HOLD)
        finally:
            m.opt.disableflags = flags

    return plant


class _UserPD:
    """A user's trivial controller of the README's Controller shape (not a law function)."""

    name = "user_pd"

    def reset(self) -> None:
        pass

    def update(self, state, ref, t):
        from controllers import Wrench

        ex, ey, ez = (ref.pos[i] - state.pos[i] for i in range(3))
        vx, vy = state.vel[0], state.vel[1]  # tilt towards the set point: it holds for minutes
        return Wrench(14.7 + 8.0 * ez - 4.0 * state.vel[2],
                      (-2.0 * state.euler[0] - 0.4 * state.omega[0] - (0.3 * ey - 0.4 * vy),
                       -2.0 * state.euler[1] - 0.4 * state.omega[1] + (0.3 * ex - 0.4 * vx),
                       0.0))  # fmt: skip


def _python_controller(steps: int, hover_reference) -> dict:
    """A user's Python controller (its update in Python, the loop compiled) against the
    compiled PID, both hovering at 100 Hz, timed in turn, best of three each."""
    from huauv_mj.sim.simulation import Simulation

    sims = {name: Simulation(controller=c, reference=hover_reference)
            for name, c in (("pid", "pid"), ("python", _UserPD()))}  # fmt: skip
    best = dict.fromkeys(sims, float("inf"))
    for sim in sims.values():
        sim.run(sim.params.timestep * sim.steps)  # compiled (or loaded) before timing
    n = max(10, steps - steps % 10)
    for _ in range(3):
        for name, sim in sims.items():
            best[name] = min(best[name], per_step(lambda s=sim: s.run(n * s.params.timestep), n))
    return {"python_controller_us_per_step": best["python"],
            "python_controller_pid_us_per_step": best["pid"],
            "python_controller_ratio": best["python"] / best["pid"]}  # fmt: skip
