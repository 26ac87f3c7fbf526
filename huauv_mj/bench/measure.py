"""``huauv bench``: what the simulator costs, in one table (or one JSON object).

Every figure is measured in this run on this machine: bare ``mj_step`` for the vehicle scene
and MuJoCo's share of our loop; the fluid (the plugin in blend and geometric modes, the
Python fluid) and a ``mujoco.batch`` of 64 vehicles on 1 and 2 threads
(:mod:`huauv_mj.bench.fluid`); closed loop with each controller at 100 Hz (compiled, and the
Python control loop); one 3000 s mission per controller (one process, its wall time and
real-time factor); rendering against a bare ``mujoco.Renderer`` at the same size; suite
steps/s against dm_control's cartpole/swingup. Timings on a shared machine vary from run to
run; each ratio is measured within one run.
"""

from __future__ import annotations

import os
import time

from huauv_mj.bench.steps import per_step, step_costs

__all__ = ["measure", "mission_walls", "render_costs", "step_costs", "suite_rates", "table"]


def mission_walls(duration: float = 3000.0) -> dict:
    """Wall time and real-time factor of one mission per controller, one after another."""
    from huauv_mj.experiments import runs as experiments

    wall = {}
    for name in ("pid", "backstepping", "robust"):
        t = time.perf_counter()
        experiments.run("mission", name, duration=duration, log_rate=20.0)
        wall[name] = time.perf_counter() - t
    return {
        "mission_s": duration,
        "mission_wall_s": wall,
        "mission_real_time_factor": {k: duration / v for k, v in wall.items()},
    }


def render_costs(frames: int = 30, width: int = 480, height: int = 270) -> dict:
    """ms per frame of huauv's frames (the dive in still water, and the waves clip's hover)
    against a bare Renderer with the same model, camera and size, and of a 1280x720 frame."""
    from huauv_mj.pictures import render

    render.select_backend(None)  # before MuJoCo is imported: it reads MUJOCO_GL then
    import mujoco

    from huauv_mj.core.vehicles import params_for
    from huauv_mj.experiments import runs as experiments
    from huauv_mj.physics.model import load_model
    from huauv_mj.pictures import clips, scenery

    def costs(water, w: int, h: int) -> tuple[float, float]:
        settings = render.RenderSettings(w, h)
        params = (
            params_for("octorotor")
            if water is None
            else params_for("octorotor").replace(water=water)
        )
        scenario = "air-to-water" if water is None else "air-to-surface"
        log = experiments.run(scenario, "robust", duration=frames / 30 + 0.1, water=water).log
        model = load_model(params=params)
        data = mujoco.MjData(model)
        data.qpos[:3] = log["pos"][0]
        mujoco.mj_forward(model, data)
        camera = scenery.TrackingCamera(model, "huauv", w / h)
        camera.aim(log["pos"][0], 0.0)  # the view of our first frame
        with render.open_renderer(model, settings) as r:
            r.update_scene(data, camera=camera.cam)
            r.render()  # warm up

            def bare_frames() -> None:
                for _ in range(frames):
                    r.update_scene(data, camera=camera.cam)
                    r.render()

            stream = render.frames(log, model, settings, "bench", r, params)
            bare = per_step(bare_frames, frames) / 1000.0 if w * h < 1280 * 720 else float("nan")
            ours = per_step(lambda: [next(stream) for _ in range(frames)], frames) / 1000.0
        return ours, bare

    ours, bare = costs(None, width, height)
    waves, bare_waves = costs(clips.WAVES, width, height)
    hd, _ = costs(None, 1280, 720)
    return {
        "render_size": f"{width}x{height}",
        "render_ms_per_frame": ours,
        "bare_render_ms_per_frame": bare,
        "render_ratio": ours / bare,
        "render_waves_ratio": waves / bare_waves,
        "render_1280x720_ms_per_frame": hd,
    }


def suite_rates(steps: int = 3000, task: str = "cross_media") -> dict:
    """Environment steps/s of ``task`` against dm_control's cartpole/swingup."""
    from huauv_mj import suite
    from huauv_mj.suite import score

    cart = score.cartpole_steps_per_second(steps)
    env = suite.load(task, task_kwargs={"random": 0})
    ours = score.steps_per_second(env, steps)
    env.physics.free()
    return {"suite_steps_per_s": ours, "cartpole_steps_per_s": cart, "suite_ratio": ours / cart}


def vector_rates(num_envs: int = 16, steps: int = 200, env_id: str = "huauv/CrossMedia-v0") -> dict:
    """Environment steps/s (all environments' steps) under random actions, measured one after
    the other in this call: the native vector env on mujoco.batch, Gymnasium's async mode
    (a process per environment), and one single environment."""
    import gymnasium
    import numpy as np

    import huauv_mj.gym  # noqa: F401 - registers the IDs

    def rate(env, n: int) -> float:
        env.reset(seed=0)
        actions = np.random.default_rng(0).uniform(-1, 1, (steps, n, 8)).astype(np.float32)
        t = time.perf_counter()
        for a in actions:
            if n > 1:
                env.step(a)  # autoresets
            elif any(env.step(a[0])[2:4]):
                env.reset()
        return steps * n / (time.perf_counter() - t)

    out = {"vector_env_num_envs": num_envs, "vector_env_id": env_id}
    for key, mode in (("vector_env_steps_per_s", None), ("async_vector_env_steps_per_s", "async")):
        env = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode)
        out[key] = rate(env, num_envs)
        env.close()
    single = gymnasium.make(env_id)
    out["single_env_steps_per_s"] = rate(single, 1)
    single.close()
    out["vector_env_speedup"] = out["vector_env_steps_per_s"] / out["single_env_steps_per_s"]
    return out


def env_pair_rates(steps: int = 400, repeats: int = 7) -> dict:
    """Steps/s of one huauv/CrossWaves-v0 (the paper's vehicle crossing a 64-component sea)
    against one huauv/HoverAir-v0, random actions, timed in turn, ``repeats`` rounds: each
    rate its best round, their ratio the median of the rounds' own ratios (docs/performance.md,
    Variation)."""
    import gymnasium
    import numpy as np

    import huauv_mj.gym  # noqa: F401 - registers the IDs
    from huauv_mj.bench.fluid import median_ratio, rounds_of

    envs = {name: gymnasium.make(f"huauv/{name}-v0") for name in ("CrossWaves", "HoverAir")}
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 8)).astype(np.float32)

    def rate(name: str) -> float:
        env = envs[name]
        env.reset(seed=0)
        t = time.perf_counter()
        for a in actions:
            if any(env.step(a[: env.action_space.shape[0]])[2:4]):
                env.reset()
        return steps / (time.perf_counter() - t)

    seen = rounds_of([(name,) for name in envs], repeats, rate)
    for env in envs.values():
        env.close()
    waves, air = max(seen["CrossWaves",]), max(seen["HoverAir",])
    ratio = median_ratio(seen["CrossWaves",], seen["HoverAir",])
    return {"cross_waves_env_steps_per_s": waves, "hover_air_env_steps_per_s": air,
            "cross_waves_over_hover_air": ratio}  # fmt: skip


def measure(
    steps: int = 50000,
    mission: float = 3000.0,
    frames: int = 30,
    sweep: int = 200,
    progress: bool = True,
) -> dict:
    """Every figure of ``huauv bench`` in one dict (``sweep``: the campaign's samples, 0
    for none); a progress bar over its sections."""
    import datetime

    import mujoco

    from huauv_mj.bench import batch as bench_batch
    from huauv_mj.bench import fluid as bench_fluid
    from huauv_mj.bench.meshes import mesh_costs
    from huauv_mj.bench.training import training_rates
    from huauv_mj.core.progress import bar

    out: dict = {"machine": f"{os.cpu_count()} cores", "mujoco": mujoco.__version__,
                 "date": datetime.date.today().isoformat()}  # fmt: skip
    sections = [
        lambda: bench_fluid.fluid_costs(max(steps // 5, 200)),
        lambda: bench_fluid.public_costs(max(steps // 10, 200)),
        lambda: mesh_costs(max(steps // 25, 200)),
        lambda: bench_fluid.batch_rates(nstep=max(steps // 50, 20)),
        lambda: step_costs(steps),
        lambda: bench_batch.batch_rates(duration=max(0.1, round(steps / 25000, 1))),
        lambda: bench_batch.memory_bandwidth(max(128, min(256, steps // 200))),
        lambda: bench_batch.plant_scaling(duration=max(0.5, round(steps / 5000, 1))),
        lambda: bench_batch.sweep_wall(sweep, out["floor_us_per_step"]) if sweep else {},
        lambda: mission_walls(mission),
        lambda: render_costs(frames),
        suite_rates,
        vector_rates,
        env_pair_rates,
        training_rates,
    ]
    with bar(len(sections), "bench", progress, unit="section") as shown:
        for section in sections:
            out.update(section())
            shown.update(1)
    return out


def table(m: dict) -> str:
    rows = [("bare mj_step, at rest at the hover keyframe", f"{m['bare_us_per_step']:.2f} µs/step")]
    for name, what in (
        ("plugin_blend", "huauv.fluid, blend mode"),
        ("plugin_geometric_still", "huauv.fluid, geometric in still water"),
        ("plugin_geometric_waves", "huauv.fluid, geometric with a 0.5 m 4 s wave"),
        ("plugin_geometric_sea", "huauv.fluid, geometric in a 64-component sea, Hs 0.5 m"),
        ("plugin_geometric_sea_rotors", "the same sea, with the rotors' surface effects on"),
        ("python_blend", "Python fluid (mjcb_passive)"),
    ):
        for where in ("air", "surface"):
            us, bare = m[f"{name}_{where}_us_per_step"], m[f"bare_{where}_us_per_step"]
            rows.append((f"{what}, {where}", f"{us:.2f} vs {bare:.2f} µs/step bare, moving, "
                         f"contacts off ({m[f'{name}_{where}_ratio']:.2f}x)"))  # fmt: skip
    for sea, what in (("waves", "the 0.5 m wave"), ("sea", "the 64-component sea")):
        rows.append((f"the waves' inertia force at the surface, {what} (mj_forward)",
                     f"{m[f'wave_inertia_{sea}_forward_us']:.2f} vs "
                     f"{m[f'no_wave_inertia_{sea}_forward_us']:.2f} µs without it "
                     f"({m[f'wave_inertia_{sea}_surface_ratio']:.2f}x)"))  # fmt: skip
    rows.append((
        "dm_control's quadruped in huauv.fluid, geometric, at the surface (same states)",
        f"{m['quadruped_geometric_us_per_step']:.2f} vs bare "
        f"{m['quadruped_bare_us_per_step']:.2f} µs/step ({m['quadruped_geometric_ratio']:.2f}x)",
    ))  # fmt: skip
    rows.append((
        "a 99 224-face mesh at the surface (huauv bench --profile meshes)",
        f"{m['mesh_100000_surface_us_per_step']:.2f} vs {m['mesh_1000_surface_us_per_step']:.2f}"
        f" µs/step for 960 faces ({m['mesh_100000_over_1000_surface']:.2f}x); deep "
        f"{m['mesh_100000_over_box_deep']:.2f}x a box",
    ))  # fmt: skip
    rows.append((
        f"mujoco.batch of {m['batch_nsim']} vehicles, 1 vs 2 threads",
        f"{m['batch_1_thread_steps_per_s']:.0f} vs {m['batch_2_thread_steps_per_s']:.0f} "
        f"steps/s ({m['batch_thread_speedup']:.2f}x)",
    ))  # fmt: skip
    rows.append(("MuJoCo's share (no profiler clock, sensors, contacts)",
                 f"{m['floor_us_per_step']:.2f} µs/step"))  # fmt: skip
    kind = "compiled" if m["closed_loop_compiled"] else "Python"
    for k, v in m["closed_loop_us_per_step_by_controller"].items():
        py = m["closed_loop_python_us_per_step_by_controller"][k]
        rows.append(
            (f"closed loop, {k} at 100 Hz ({kind}; Python loop)", f"{v:.2f}; {py:.2f} µs/step")
        )
    rows.append((
        "a user's Python controller at 100 Hz (its update in Python) vs the compiled PID",
        f"{m['python_controller_us_per_step']:.2f} vs {m['python_controller_pid_us_per_step']:.2f}"
        f" µs/step ({m['python_controller_ratio']:.2f}x)",
    ))  # fmt: skip
    rows.append(("closed-loop / bare (worst controller)", f"{m['closed_loop_ratio']:.2f}x"))
    rows.append(("closed-loop / MuJoCo's share", f"{m['closed_loop_floor_ratio']:.2f}x"))
    if "plant_us_per_step" in m:
        rows.append(
            (
                "the plant (its fluid, its command held, no controller) / MuJoCo's share",
                f"{m['plant_us_per_step']:.2f} µs/step ({m['plant_floor_ratio']:.2f}x)",
            )
        )
        rows.append(("closed-loop / the plant", f"{m['closed_loop_plant_floor_ratio']:.2f}x"))
    rows.append((f"the campaign's plants open loop ({m['plant_runs']} runs), 1 vs 2 threads",
                 f"{m['plant_1_thread_s']:.2f} vs {m['plant_2_thread_s']:.2f} s "
                 f"({m['plant_thread_scaling']:.2f}x)"))  # fmt: skip
    for n, r in m["batch_steps_per_s"].items():
        rows.append((f"closed-loop batch of {n}, 1 vs 2 threads",
                     f"{r['1_thread']:.0f} vs {r['2_thread']:.0f} steps/s "
                     f"({m['batch_thread_scaling'][n]:.2f}x)"))  # fmt: skip
        if "batch_mujoco_thread_scaling" in m:
            rows.append((f"MuJoCo's own mujoco.batch of the same {n} plants, 1 vs 2 threads",
                         f"{r['mujoco_1_thread']:.0f} vs {r['mujoco_2_thread']:.0f} steps/s "
                         f"({m['batch_mujoco_thread_scaling'][n]:.2f}x)"))  # fmt: skip
    if "memory_bandwidth_gb_s" in m:
        bw = m["memory_bandwidth_gb_s"]
        rows.append(("memory bandwidth (STREAM's add), 1 vs 2 threads",
                     f"{bw['1_thread']:.1f} vs {bw['2_thread']:.1f} GB/s; a world's data "
                     f"{m['batch_world_bytes'] / 1024:.1f} KiB, its plant model "
                     f"{m['batch_model_bytes'] / 1024:.0f} KiB"))  # fmt: skip
    if "sweep_samples" in m:
        n = m["sweep_samples"]
        wall = m[f"sweep_{n}_wall_s"]
        rows.append((f"huauv sweep --samples {n} ({m['sweep_runs']} runs, batch)",
                     f"{wall:.1f} s wall vs a two-core floor of {m['sweep_floor_s']:.1f} s "
                     f"({m['sweep_floor_ratio']:.2f}x)"))  # fmt: skip
        rows.append(("the same vs its plants' own steps (their physics, in the same run)",
                     f"{wall:.1f} vs {m['sweep_plant_floor_s']:.1f} s "
                     f"({m['sweep_plant_floor_ratio']:.2f}x)"))  # fmt: skip
        rows.append(("the same, batch vs process pool (--backend local)",
                     f"{wall:.1f} vs {m['sweep_local_wall_s']:.1f} s "
                     f"({m['sweep_backend_ratio']:.2f}x; the plants' own steps alone "
                     f"{m['sweep_backend_bound']:.2f}x)"))  # fmt: skip
    for k, v in m["mission_wall_s"].items():
        rtf = m["mission_real_time_factor"][k]
        rows.append((f"{m['mission_s']:g} s mission, {k}", f"{v:.1f} s wall (RTF {rtf:.0f})"))
    rows.append(
        (
            f"render {m['render_size']} vs bare Renderer",
            f"{m['render_ms_per_frame']:.1f} vs {m['bare_render_ms_per_frame']:.1f} ms/frame "
            f"({m['render_ratio']:.2f}x); with waves {m['render_waves_ratio']:.2f}x; "
            f"1280x720: {m['render_1280x720_ms_per_frame']:.0f} ms/frame",
        )
    )
    rows.append(
        (
            "suite cross_media vs cartpole/swingup",
            f"{m['suite_steps_per_s']:.0f} vs {m['cartpole_steps_per_s']:.0f} steps/s "
            f"({m['suite_ratio']:.2f}x)",
        )
    )
    n = m["vector_env_num_envs"]
    rows.append(
        (
            f"{m['vector_env_id']}: make_vec of {n} (batch) vs async vs one env",
            f"{m['vector_env_steps_per_s']:.0f} vs {m['async_vector_env_steps_per_s']:.0f} vs "
            f"{m['single_env_steps_per_s']:.0f} steps/s ({m['vector_env_speedup']:.2f}x one env)",
        )
    )
    if "cross_waves_over_hover_air" in m:
        rows.append((
            "one huauv/CrossWaves-v0 (the 64-component sea) vs one huauv/HoverAir-v0",
            f"{m['cross_waves_env_steps_per_s']:.0f} vs {m['hover_air_env_steps_per_s']:.0f} "
            f"steps/s ({m['cross_waves_over_hover_air']:.2f}x)",
        ))  # fmt: skip
    if "training_batch_steps_per_s" in m:
        rows.append((
            f"PPO training on {m['training_task']} (8 envs, learner included): batch vs Dummy",
            f"{m['training_batch_steps_per_s']:.0f} vs {m['training_dummy_steps_per_s']:.0f} "
            f"steps/s ({m['training_batch_speedup']:.2f}x)",
        ))  # fmt: skip
    when = f", {m['date']}" if "date" in m else ""
    lines = [f"`huauv bench --json`{when}, {m['machine']}, MuJoCo {m['mujoco']}, one run", "",
             "| what | figure |"]  # fmt: skip
    lines.append("|---|---|")
    lines += [f"| {a} | {b} |" for a, b in rows]
    return "\n".join(lines) + "\n"
