"""``huauv bench --only``: a few of the bench's sections, each with its own short printout.

The sections (:data:`SECTIONS`), each measured with the functions ``huauv bench`` itself
calls:

* ``fluid``: what the ``huauv.fluid`` plugin and the Python fluid cost against bare
  ``mj_step``, in air and at the surface (:func:`huauv_mj.bench.fluid.fluid_costs`), and a
  ``mujoco.batch`` of 64 vehicles on 1 and on 2 threads
  (:func:`huauv_mj.bench.fluid.batch_rates`);
* ``step``: one physics step, bare, MuJoCo's share, the plant and closed loop
  (:func:`huauv_mj.bench.steps.step_costs`), beside the fluid at the surface;
* ``render``: huauv's frames against a bare ``mujoco.Renderer``
  (:func:`huauv_mj.bench.measure.render_costs`);
* ``suite``: environment steps/s of every task against dm_control's cartpole/swingup
  (:mod:`huauv_mj.suite.score`);
* ``mission``: the main job's wall time (the figure 8 and the mission for the paper's three
  controllers, :func:`huauv_mj.experiments.runs.mission`), after one mission alone
  (:func:`mission_job`).

:func:`measure` gives each selected section's figures (one measurement shared by the
sections that need it), :func:`report` their lines.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence

__all__ = ["SECTIONS", "measure", "mission_job", "report", "suite_rates"]

SECTIONS = ("fluid", "step", "render", "suite", "mission")


def suite_rates(steps: int = 3000) -> dict:
    """Environment steps/s of every task (random actions, resets not timed) and of
    dm_control's cartpole/swingup, all in this call; ``suite_steps_per_s`` and
    ``suite_ratio`` are cross_media's, as :func:`huauv_mj.bench.measure.suite_rates` gives."""
    from huauv_mj import suite
    from huauv_mj.suite import score

    cart = score.cartpole_steps_per_second(steps)
    rates = {}
    for task in suite.SUITE:
        env = suite.load(task, task_kwargs={"random": 0})
        rates[task] = score.steps_per_second(env, steps)
        env.physics.free()
    ours = rates["cross_media"]
    return {"suite_steps_per_s": ours, "cartpole_steps_per_s": cart, "suite_ratio": ours / cart,
            "suite_steps_per_s_by_task": rates}  # fmt: skip


def mission_job(duration: float = 3000.0, jobs: int | None = None) -> dict:
    """Wall time of one robust-backstepping mission alone (one process: its real-time factor
    and µs per step), then of the main job (:func:`huauv_mj.experiments.runs.mission`: the
    figure 8 and the mission for the paper's three controllers, on ``jobs`` workers), with
    its workers' CPU time."""
    import tempfile

    from huauv_mj.experiments import runs
    from huauv_mj.physics import native

    out: dict = {"mission_s": duration, "mission_cores": os.cpu_count(),
                 "mission_compiled_control_loop": native.available()}  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        t = time.perf_counter()
        runs.run("mission", "robust", duration=duration, log_rate=20.0)
        alone = time.perf_counter() - t
        t0, c0 = time.perf_counter(), os.times()
        runs.mission(duration=duration, out=folder, progress=False, jobs=jobs)
        wall = time.perf_counter() - t0
        c1 = os.times()
    cpu = (c1.children_user + c1.children_system) - (c0.children_user + c0.children_system)
    out.update({
        "mission_alone_wall_s": alone,
        "mission_alone_real_time_factor": duration / alone,
        "mission_alone_us_per_step": alone / (duration * 1000) * 1e6,
        "mission_job_wall_s": wall,
        "mission_job_cpu_s": cpu,
        "mission_job_real_time_factor": 3 * (duration + 80) / wall,
    })  # fmt: skip
    return out


def _measurements(
    steps: int, mission: float, jobs: int | None, frames: int
) -> dict[str, Callable[[], dict]]:
    """Each measurement a section may need, by name, with the arguments ``huauv bench``
    gives it."""
    from huauv_mj.bench import fluid, measure

    return {
        "fluid_costs": lambda: fluid.fluid_costs(max(steps // 5, 200)),
        "batch_rates": lambda: fluid.batch_rates(nstep=max(steps // 50, 20)),
        "step_costs": lambda: measure.step_costs(steps),
        "render_costs": lambda: measure.render_costs(frames),
        "suite_rates": suite_rates,
        "mission_job": lambda: mission_job(mission, jobs),
    }


NEEDS = {"fluid": ("fluid_costs", "batch_rates"), "step": ("step_costs", "fluid_costs"),
         "render": ("render_costs",), "suite": ("suite_rates",),
         "mission": ("mission_job",)}  # fmt: skip


def measure(
    names: Sequence[str],
    steps: int = 50000,
    mission: float = 3000.0,
    jobs: int | None = None,
    frames: int = 30,
    progress: bool = True,
) -> dict[str, dict]:
    """The figures of each section in ``names`` (of :data:`SECTIONS`), by section; a
    measurement two sections need is taken once. A progress bar over the measurements."""
    from huauv_mj.core.progress import bar

    wanted = [m for name in names for m in NEEDS[name]]
    wanted = list(dict.fromkeys(wanted))
    make = _measurements(steps, mission, jobs, frames)
    taken: dict[str, dict] = {}
    with bar(len(wanted), "bench", progress, unit="section") as shown:
        for m in wanted:
            taken[m] = make[m]()
            shown.update(1)
    return {name: {k: v for m in NEEDS[name] for k, v in taken[m].items()} for name in names}


def _fluid(f: dict) -> list[str]:
    lines = []
    for where in ("air", "surface"):
        lines.append(f"{where}: bare mj_step {f[f'bare_{where}_us_per_step']:.2f} us/step")
        for name in (
            "plugin_blend",
            "plugin_geometric_still",
            "plugin_geometric_waves",
            "python_blend",
        ):
            us, ratio = f[f"{name}_{where}_us_per_step"], f[f"{name}_{where}_ratio"]
            lines.append(f"  {name:<24} {us:6.2f} us/step  {ratio:.2f}x bare")
    lines.append(
        f"mujoco.batch of {f['batch_nsim']} vehicles: {f['batch_1_thread_steps_per_s']:.0f} "
        f"steps/s on 1 thread, {f['batch_2_thread_steps_per_s']:.0f} on 2 "
        f"({f['batch_thread_speedup']:.2f}x)"
    )
    return lines


def _step(m: dict) -> list[str]:
    bare = m["bare_us_per_step"]
    lines = [f"bare mj_step             {bare:7.2f} us/step"]
    for name, label in (("plugin_blend", "huauv.fluid, blend"),
                        ("plugin_geometric_waves", "geometric + waves"),
                        ("python_blend", "Python fluid")):  # fmt: skip
        cost, ratio = m[f"{name}_surface_us_per_step"], m[f"{name}_surface_ratio"]
        lines.append(f"{label:<24} {cost:7.2f} us/step  ({ratio:.2f}x bare, at the surface)")
    floor = m["floor_us_per_step"]
    lines.append(
        f"MuJoCo's share           {floor:7.2f} us/step  (no profiler clock, sensors, contacts)"
    )
    plant = m["plant_us_per_step"]
    lines.append(
        f"the plant                {plant:7.2f} us/step  (its fluid, its command held, "
        f"{plant / floor:.2f}x MuJoCo's share)"
    )
    python = m["closed_loop_python_us_per_step_by_controller"]
    kind = "compiled" if m["closed_loop_compiled"] else "Python"
    for name, closed in m["closed_loop_us_per_step_by_controller"].items():
        lines.append(
            f"closed loop {name:<12} {closed:7.2f} us/step  ({closed / bare:.2f}x bare, "
            f"{closed / floor:.2f}x MuJoCo's share, {closed / plant:.2f}x the plant; {kind}); "
            f"Python loop {python[name]:.2f}"
        )
    lines.append("(a Simulation run takes out the bindings' profiler clock and the MJCF "
                 "sensors, and")  # fmt: skip
    lines.append(" skips the collision pass far from the seabed: bare mj_step pays all three)")
    return lines


def _render(m: dict) -> list[str]:
    ours, ratio = m["render_ms_per_frame"], m["render_ratio"]
    return [
        f"{m['render_size']}, MUJOCO_GL={os.environ.get('MUJOCO_GL', '')}",
        f"bare mujoco.Renderer  {m['bare_render_ms_per_frame']:7.1f} ms/frame",
        f"huauv frames          {ours:7.1f} ms/frame  ({ratio:.2f}x bare)",
        f"huauv frames in waves           ({m['render_waves_ratio']:.2f}x bare)",
        f"huauv frames 1280x720 {m['render_1280x720_ms_per_frame']:7.1f} ms/frame",
    ]


def _suite(m: dict) -> list[str]:
    reference = m["cartpole_steps_per_s"]
    lines = [f"dm_control cartpole/swingup  {reference:7.0f} steps/s"]
    for task, rate in m["suite_steps_per_s_by_task"].items():
        lines.append(f"huauv {task:<22} {rate:7.0f} steps/s  ({rate / reference:.2f} x cartpole)")
    return lines


def _mission(m: dict) -> list[str]:
    alone, wall = m["mission_alone_wall_s"], m["mission_job_wall_s"]
    return [
        f"cores: {m['mission_cores']}, compiled control loop: {m['mission_compiled_control_loop']}",
        f"one mission alone (robust): {alone:6.1f} s wall, real-time factor "
        f"{m['mission_alone_real_time_factor']:5.0f}, "
        f"{m['mission_alone_us_per_step']:5.2f} us/step",
        f"main job (figure 8 + mission, 3 controllers): {wall:6.1f} s wall, "
        f"{m['mission_job_cpu_s']:6.1f} s CPU in the workers; real-time factor "
        f"{m['mission_job_real_time_factor']:5.0f} (simulated seconds per wall second, all)",
    ]


REPORTS = {"fluid": _fluid, "step": _step, "render": _render, "suite": _suite,
           "mission": _mission}  # fmt: skip


def report(figures: dict[str, dict]) -> str:
    """Each section's lines (under its name) from :func:`measure`'s figures."""
    blocks = [f"{name}:\n" + "\n".join(REPORTS[name](f)) + "\n" for name, f in figures.items()]
    return "\n".join(blocks)
