"""``huauv bench --profile surface``: what each term of one surface step costs, on the
paper's vehicle in the geometric fluid (Table 1's volume and centre of buoyancy in its
fluid geoms) in a 64-component JONSWAP sea (Hs 0.5 m, Tp 4 s), its CoM 5 cm above the
still level and moving, as ``huauv bench``'s surface cases.

Each row adds one part to the row above (the terms of the plugin's ``terms`` attribute,
then the waves' inertia force, then the rotors' surface effects), and its cost is the
difference of two ``mj_forward`` times at that one state, its time a step later at each
call (the sea moves on; best of five runs of 2000 calls, the rows interleaved): a term's
cost per step, with what it shares (the sea's elevation and orbital velocity at the points
it asks for) charged to the first row that asks.
"""

from __future__ import annotations

import time

__all__ = ["ROWS", "profile", "table"]

NO_FX = {"rotor_effects": "none", "near_water": "", "ventilation": ""}  # and their settings
ALL = "buoyancy linear_drag angular_drag added_mass radiation gyroscopic medium disturbance"
ROWS = (  # (label, plugin attributes over the full sea's; None: the bare step)
    ("bare mj_forward (no plugin)", None),
    ("the plugin, no term, still water", {"terms": "none", "waves": "", "wave_inertia": 0.0,
                                          **NO_FX}),
    ("buoyancy, still water", {"terms": "buoyancy", "waves": "", "wave_inertia": 0.0,
                               **NO_FX}),
    ("buoyancy in the sea", {"terms": "buoyancy", "wave_inertia": 0.0, **NO_FX}),
    ("+ linear and angular drag", {"terms": "buoyancy linear_drag angular_drag",
                                   "wave_inertia": 0.0, **NO_FX}),
    ("+ added mass", {"terms": "buoyancy linear_drag angular_drag added_mass",
                      "wave_inertia": 0.0, **NO_FX}),
    ("+ radiation damping", {"terms": "buoyancy linear_drag angular_drag added_mass radiation",
                             "wave_inertia": 0.0, **NO_FX}),
    ("+ gyroscopic, medium, disturbance", {"terms": ALL, "wave_inertia": 0.0,
                                           **NO_FX}),
    ("+ the waves' inertia force", {"terms": ALL, **NO_FX}),
    ("+ the rotors' surface effects", {"terms": ALL}),
)  # fmt: skip


def profile(calls: int = 2000, repeats: int = 5) -> dict:
    """µs per ``mj_forward`` of each row (:data:`ROWS`), and each row's cost over the row
    above."""
    import mujoco

    from huauv_mj.bench.fluid import SEA, START_VEL, SURFACE_POSE
    from huauv_mj.core.params import VehicleParams
    from huauv_mj.core.rotor_effects import ROTOR_EFFECTS, RotorEffects
    from huauv_mj.core.water import Sea, Water
    from huauv_mj.physics.model import load_model

    water = Water(immersion="geometric", waves=Sea(*SEA).waves(),
                  rotor_effects=RotorEffects(effects=ROTOR_EFFECTS))  # fmt: skip
    params = VehicleParams(water=water)
    models = [load_model(params=params, plugin=over is not None, fluid=over) for _, over in ROWS]
    datas = []
    for model in models:
        data = mujoco.MjData(model)
        data.qpos[:7] = SURFACE_POSE
        data.qvel[:6] = START_VEL
        data.ctrl[:] = (0.5,) * 4 + (0.3,) * 4
        datas.append(data)
    best = [float("inf")] * len(ROWS)
    for _ in range(repeats):
        for i, (model, data) in enumerate(zip(models, datas, strict=True)):
            t = time.perf_counter()
            for k in range(calls):  # each call a step later: a new sea (the plugin keeps
                data.time = k * model.opt.timestep  # the last points' surface by time)
                mujoco.mj_forward(model, data)
            best[i] = min(best[i], (time.perf_counter() - t) / calls * 1e6)
    rows = [{"what": label, "us": us, "adds_us": us - (best[i - 1] if i else 0.0)}
            for i, ((label, _), us) in enumerate(zip(ROWS, best, strict=True))]  # fmt: skip
    return {"target": "surface", "rows": rows, "total_over_bare": best[-1] / best[0]}


def table(report: dict) -> str:
    """The breakdown as a Markdown table."""
    head = "`huauv bench --profile surface`"
    if "date" in report:
        head += f", {report['date']}, {report['machine']}, mujoco {report['mujoco']}"
    lines = [head, "", "| part | µs per mj_forward | adds, µs |", "|---|---|---|"]
    for r in report["rows"]:
        lines.append(f"| {r['what']} | {r['us']:.2f} | {r['adds_us']:+.2f} |")
    lines += ["", f"Every part: {report['total_over_bare']:.2f}x the bare step."]
    return "\n".join(lines)
