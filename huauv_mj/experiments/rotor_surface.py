"""The rotors' surface effects, measured on the plugin: a one-rotor probe model whose disc is
put at chosen heights above still water, and the figure of each effect against h/R
(``docs/figures/rotor_surface.png``; ``studies/rotor_surface.py`` writes it)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from huauv_mj.core.files import atomic_write
from huauv_mj.physics import hydro

__all__ = ["figure", "probe", "sweep"]


def probe(
    effects: str = "all",
    zaxis: tuple[float, float, float] = (0.0, 0.0, 1.0),
    radius: float = 0.1,
    blend: float = 1e-4,
    air: float = 1.0,
    water: float = 1.0,
    config: dict[str, str] | None = None,
) -> mujoco.MjModel:
    """One rotor of ``radius`` on a 1e6 kg body that slides along z, with gravity off and
    only the rotors' medium in the fluid (``terms`` "medium"): its disc's axis is ``zaxis``,
    its gains ``air`` and ``water``, and ``config`` any further plugin attributes. qpos[0] is
    the disc's height above the surface; the keyframe commands 1 N."""
    keys = {"terms": "medium", "rotors": "r", "rotor_air": air, "rotor_water": water,
            "rotor_blend": blend, "rotor_effects": effects} | (config or {})  # fmt: skip
    attrs = "".join(f'<config key="{k}" value="{v}"/>' for k, v in keys.items())
    axis = " ".join(repr(float(a)) for a in zaxis)
    xml = f"""<mujoco>
  <option gravity="0 0 0" density="0"/>
  <extension><plugin plugin="huauv.fluid"><instance name="w">{attrs}</instance></plugin>
  </extension>
  <worldbody>
    <body name="b"><joint name="z" type="slide" axis="0 0 1"/><plugin instance="w"/>
      <geom type="sphere" size="0.05" mass="1e6"/>
      <site name="disc" zaxis="{axis}" size="{radius!r}"/>
    </body>
  </worldbody>
  <actuator><motor name="r" site="disc" gear="0 0 1 0 0 0" ctrlrange="-10 10"/></actuator>
  <keyframe><key ctrl="1"/></keyframe>
</mujoco>"""
    hydro.load_plugin()
    return mujoco.MjModel.from_xml_string(xml)


def sweep(model: mujoco.MjModel, heights, data: mujoco.MjData | None = None) -> np.ndarray:
    """Rows of (effectiveness, height, air, ventilated) with the disc at each height in turn,
    on one ``data`` (its ventilation state carried from one height to the next)."""
    data = data or mujoco.MjData(model)
    data.ctrl[0] = 1.0
    read = hydro.Readout(model)
    out = []
    for h in heights:
        data.qpos[0] = h
        mujoco.mj_forward(model, data)
        out.append((read.rotor(data, 0)[0], *read.rotor_surface(data, 0)))
    return np.array(out)


def figure(out: str | Path) -> Path:
    """Each effect against h/R, as the plugin gives it with its default coefficients."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = 0.1
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    x = np.linspace(0.05, 4.0, 400)
    near = sweep(probe("near_water", radius=r, water=0.0), x * r)[:, 0]
    rigid = 1.0 / (1.0 - (1.0 / (4.0 * x)) ** 2)
    ax[0].plot(x, near, label="over water (plugin, default coefficients)")
    ax[0].plot(x[x > 0.3], rigid[x > 0.3], "--", label="rigid ground, Cheeseman & Bennett 1955")
    ax[0].axhline(1.0, color="grey", lw=0.5)
    ax[0].set(xlabel="h / R (disc above the surface)", ylabel="T / T_inf (air rotor)",
              ylim=(0.7, 1.4), title="near_water")  # fmt: skip
    h = np.linspace(-1.3, 1.3, 261)
    vertical = sweep(probe("lost_area", (1.0, 0.0, 0.0), r, 1e-6, 0.0, 1.0), h * r)[:, 0]
    level = sweep(probe("lost_area", radius=r, blend=0.05, air=0.0), h * r)[:, 0]
    ax[1].plot(h, vertical, label="vertical disc (axis along the surface)")
    ax[1].plot(h, level, label="level disc, blend 0.05 m")
    ax[1].set(xlabel="h / R", ylabel="T / T_water (water propeller)", title="lost_area")
    depth = np.linspace(2.0, -0.2, 221)
    model = probe("ventilation", radius=r, air=0.0)
    data = mujoco.MjData(model)
    up = sweep(model, -depth * r, data)[:, 0]
    down = sweep(model, -depth[::-1] * r, data)[:, 0]
    ax[2].plot(depth, up, label="rising (starts at 0.75 R)")
    ax[2].plot(depth[::-1], down, "--", label="sinking (stops at 1.5 R)")
    ax[2].set(xlabel="depth / R (disc below the surface)", ylabel="T / T_water",
              ylim=(0.4, 1.1), title="ventilation")  # fmt: skip
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(
        "huauv.fluid rotor surface effects, default coefficients (chosen, not fitted: "
        "no source points plotted)",
        fontsize=9,
    )
    fig.tight_layout()
    path = atomic_write(out, lambda f: fig.savefig(f, dpi=110, format="png"))
    plt.close(fig)
    return path
