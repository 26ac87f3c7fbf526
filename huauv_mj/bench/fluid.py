"""What the fluid costs, and how a batch of vehicles scales: part of ``huauv bench``.

All in one run, on the vehicle scene with the profiler clock and sensors on, as the bindings
ship it, and contacts off (the bare vehicle would fall onto the seabed; far from it, a
``Simulation`` gates them off too). Each case is timed in turn, five rounds over: its time
is its best round, its ratio to ``bare`` the median of the rounds' own ratios, so that the
host's swings (docs/performance.md, Variation) hit the cases of a ratio alike:

* ``bare``: ``mj_step`` of the scene without any fluid (the plugin taken out of the spec);
* the ``huauv.fluid`` plugin in the paper's blend immersion, and in geometric immersion in
  still water (``plugin_geometric_still``: the geometric machinery without a sea), with a
  0.5 m, 4 s wave and with a 64-component JONSWAP sea (Hs 0.5 m, Tp 4 s), that sea with
  every rotor surface effect on (``plugin_geometric_sea_rotors``); the Python fluid in
  ``mjcb_passive``; and what the waves' inertia force costs at the surface
  (:func:`wave_inertia_costs`: ``wave_inertia_waves_surface_ratio``,
  ``wave_inertia_sea_surface_ratio``);
  each at the hover keyframe (2 m up, in air) and floating at the surface, where every term
  and the geometric clipping work; the ratios to ``bare`` are at the surface, the worst case;
* ``mujoco.batch``: 64 vehicles with the plugin (blend mode, at the surface, constant hover
  commands) on 1 and on 2 threads, in steps per second.
"""

from __future__ import annotations

import time

__all__ = ["batch_rates", "best_of", "fluid_costs", "median_ratio", "public_costs", "rounds_of"]

PUBLIC = ("quadruped", "torso")  # dm_control's suite model and its free body


class _nothing:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None


SURFACE_POSE = (0.0, 0.0, 0.05, 1.0, 0.0, 0.0, 0.0)  # the CoM 5 cm above still water
# every case starts moving: MuJoCo skips the quaternion integration of a body that does not
# rotate, which a bare vehicle at rest would get and a disturbed one would not
START_VEL = (0.05, -0.05, 0.02, 0.1, -0.1, 0.05)
WAVE = (0.25, 4.0)  # amplitude [m], period [s]: a 0.5 m, 4 s sea
SEA = (0.5, 4.0, 3.3, 0.0, 10.0, 64)  # JONSWAP Hs [m], Tp [s], gamma, direction, spread, components


def _models() -> dict:
    import mujoco

    from huauv_mj.core.params import VehicleParams
    from huauv_mj.core.rotor_effects import ROTOR_EFFECTS, RotorEffects
    from huauv_mj.core.water import Sea, Water, Wave
    from huauv_mj.physics.model import load_model

    octorotor = VehicleParams()
    still = octorotor.replace(water=Water(immersion="geometric"))
    waves = octorotor.replace(water=Water(immersion="geometric", waves=(Wave(*WAVE),)))
    sea = octorotor.replace(water=Water(immersion="geometric", waves=Sea(*SEA).waves()))
    fx = RotorEffects(effects=ROTOR_EFFECTS)
    rotors = sea.replace(water=Water(immersion="geometric", waves=Sea(*SEA).waves(),
                                     rotor_effects=fx))  # fmt: skip
    models = {
        "bare": load_model(params=octorotor, plugin=False),
        "plugin_blend": load_model(params=octorotor),
        "plugin_geometric_still": load_model(params=still),
        "plugin_geometric_waves": load_model(params=waves),
        "plugin_geometric_sea": load_model(params=sea),
        "plugin_geometric_sea_rotors": load_model(params=rotors),
        "python_blend": load_model(params=octorotor, plugin=False),
    }
    for model in models.values():
        model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return models


def rounds_of(cases: list[tuple], repeats: int, time_case) -> dict[tuple, list[float]]:
    """``time_case(*case)`` for every case, ``repeats`` rounds with the cases in turn (so
    that the machine's drift hits them alike): each case's figures, round by round."""
    seen: dict[tuple, list[float]] = {c: [] for c in cases}
    for _ in range(repeats):
        for c in cases:
            seen[c].append(time_case(*c))
    return seen


def best_of(cases: list[tuple], repeats: int, time_case) -> dict:
    """The least of each case's :func:`rounds_of` (a time: the best round)."""
    return {c: min(v) for c, v in rounds_of(cases, repeats, time_case).items()}


def median_ratio(num: list[float], den: list[float]) -> float:
    """The median of the rounds' own ratios ``num[i] / den[i]`` (each pair timed in one
    round, within one of the host's speed swings: docs/performance.md, Variation)."""
    import statistics

    return statistics.median(a / b for a, b in zip(num, den, strict=True))


def fluid_costs(steps: int = 10000, repeats: int = 5) -> dict:
    """µs per step of each fluid at the keyframe and at the surface (the best of ``repeats``
    rounds, the cases in turn in each), and each one's ratio to ``bare`` there: the median
    of the rounds' own (:func:`median_ratio`)."""
    import mujoco

    from huauv_mj.physics import python_fluid

    models = _models()
    out: dict = {}

    def case(where: str, name: str) -> float:
        model = models[name]
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key("hover").id)
        data.qvel[:6] = START_VEL
        if where == "surface":
            data.qpos[:7] = SURFACE_POSE
            data.ctrl[:] = (0.5,) * 4 + (0.3,) * 4
        with python_fluid.install(model) if name.startswith("python") else _nothing():
            t = time.perf_counter()
            mujoco.mj_step(model, data, nstep=steps)
            return (time.perf_counter() - t) / steps * 1e6

    seen = rounds_of([(w, n) for w in ("air", "surface") for n in models], repeats, case)
    for (where, name), value in seen.items():
        out[f"{name}_{where}_us_per_step"] = min(value)
    for name in models:
        if name == "bare":
            continue
        for where in ("air", "surface"):
            ratio = median_ratio(seen[where, name], seen[where, "bare"])
            out[f"{name}_{where}_ratio"] = ratio
    out.update(wave_inertia_costs())
    return out


def wave_inertia_costs(calls: int = 5000, repeats: int = 5) -> dict:
    """What the waves' inertia force costs at the surface: ``mj_forward`` at one state (the
    CoM 5 cm above still water, moving; a stepped run would leave the two models in different
    states), with the force and without, in the wave and in the sea (the best of ``repeats``
    rounds, the four cases in turn in each; the ratios the median of the rounds' own)."""
    import mujoco

    from huauv_mj.core.params import VehicleParams
    from huauv_mj.core.water import Sea, Water, Wave
    from huauv_mj.physics.model import load_model

    runs = {}
    for name, waves in (("waves", (Wave(*WAVE),)), ("sea", Sea(*SEA).waves())):
        for inertia in (1.0, 0.0):
            water = Water(immersion="geometric", waves=waves, wave_inertia=inertia)
            model = load_model(params=VehicleParams(water=water))
            data = mujoco.MjData(model)
            data.qpos[:7] = SURFACE_POSE
            data.qvel[:6] = START_VEL
            data.ctrl[:] = (0.5,) * 4 + (0.3,) * 4
            runs[name, inertia] = model, data

    def case(name: str, inertia: float) -> float:
        model, data = runs[name, inertia]
        t = time.perf_counter()
        for k in range(calls):  # each call a step later: a new sea (the plugin keeps the
            data.time = k * model.opt.timestep  # last points' surface by their time)
            mujoco.mj_forward(model, data)
        return (time.perf_counter() - t) / calls * 1e6

    seen = rounds_of(list(runs), repeats, case)
    out: dict = {}
    for name in ("waves", "sea"):
        out[f"wave_inertia_{name}_forward_us"] = min(seen[name, 1.0])
        out[f"no_wave_inertia_{name}_forward_us"] = min(seen[name, 0.0])
        out[f"wave_inertia_{name}_surface_ratio"] = median_ratio(seen[name, 1.0], seen[name, 0.0])
    return out


def batch_rates(nsim: int = 64, nstep: int = 1000, repeats: int = 5) -> dict:
    """Steps per second of ``nsim`` vehicles in a ``mujoco.batch`` on 1 and 2 threads: each
    repeat times both, one after the other, and the best of each is kept."""
    from mujoco import batch as mjbatch

    model = _models()["plugin_blend"]
    out: dict = {"batch_nsim": nsim}
    batches = {threads: mjbatch.Batch(model, nsim, nthread=threads) for threads in (1, 2)}
    best = dict.fromkeys(batches, float("inf"))
    for _ in range(repeats):
        for threads, b in batches.items():
            b.reset(keyframe=model.key("hover").id)
            b.qpos = SURFACE_POSE
            b.qvel = START_VEL
            b.ctrl = (0.5,) * 4 + (0.3,) * 4
            t = time.perf_counter()
            b.step(nstep=nstep)
            best[threads] = min(best[threads], time.perf_counter() - t)
    for threads in batches:
        out[f"batch_{threads}_thread_steps_per_s"] = nsim * nstep / best[threads]
    out["batch_thread_speedup"] = (
        out["batch_2_thread_steps_per_s"] / out["batch_1_thread_steps_per_s"]
    )
    return out


def public_costs(steps: int = 5000, repeats: int = 5, states: int = 1000) -> dict:
    """µs per step of a public model nobody here wrote, dm_control's quadruped (17 bodies),
    bare (MuJoCo's own step: the same model and options, the fluid taken out) and with
    ``huauv.fluid`` in geometric immersion, every term on, its CoM at the surface (as
    ``huauv fluid-check`` runs it: contacts off). Both step from the same
    ``states`` states of the wet run, ``steps / states`` steps from each (five: 25 ms). A
    bare run without the water falls, and its 20 rangefinders then cast over other ground,
    which costs MuJoCo differently: from ten states, 500 steps each, the bare step cost
    two thirds of what it costs at the wet run's own states. Each round times both in turn;
    the times are each one's best round, the ratio the median of the rounds' own
    (:func:`median_ratio`)."""
    import os

    import dm_control
    import mujoco

    from huauv_mj.experiments.fluid_check import in_the_water
    from huauv_mj.experiments.fluid_runs import place

    path = os.path.join(os.path.dirname(dm_control.__file__), "suite", f"{PUBLIC[0]}.xml")
    wet, qadr = in_the_water(path, PUBLIC[1])
    bare, _ = in_the_water(path, PUBLIC[1], fluid=False)
    block = max(steps // states, 1)
    data = mujoco.MjData(wet)
    place(wet, data, qadr, "com", 0.0)
    starts = []
    for _ in range(states):
        starts.append((data.qpos.copy(), data.qvel.copy(), data.time))
        mujoco.mj_step(wet, data, nstep=block)
    runs = {"bare": (bare, mujoco.MjData(bare)), "geometric": (wet, data)}

    def case(name: str) -> float:
        model, d = runs[name]
        total = 0.0
        for qpos, qvel, time0 in starts:
            d.qpos[:], d.qvel[:], d.time = qpos, qvel, time0
            t = time.perf_counter()
            mujoco.mj_step(model, d, nstep=block)
            total += time.perf_counter() - t
        return total / (block * len(starts)) * 1e6

    seen = rounds_of([("bare",), ("geometric",)], repeats, case)
    name = PUBLIC[0]
    return {
        f"{name}_bare_us_per_step": min(seen["bare",]),
        f"{name}_geometric_us_per_step": min(seen["geometric",]),
        f"{name}_geometric_ratio": median_ratio(seen["geometric",], seen["bare",]),
    }
