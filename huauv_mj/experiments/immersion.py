"""The paper's vehicle through the still surface in both immersion modes: buoyancy and centre
of buoyancy against the CoM's height, upright and tilted (docs/figures/immersion.png).

Blend (the paper's eq. 5) puts the density band of half-width r_c at the CoM and keeps the
centre of buoyancy d_e above it, in the body; the geometric twin immerses its fluid geoms
under the plane z = 0, so its buoyancy follows the hull's shape and its centre of buoyancy
moves to the wet side when it tilts (the righting arm). Wholly in either medium the two are
the same vehicle (tests/test_twin.py).

Run: ``python -m huauv_mj.experiments.immersion [PNG]`` (default docs/figures/immersion.png).
"""

from __future__ import annotations

import math
import sys

import mujoco
import numpy as np

from huauv_mj.core.params import VehicleParams
from huauv_mj.core.water import IMMERSION, Water
from huauv_mj.physics import hydro
from huauv_mj.physics.model import load_model

__all__ = ["TILTS", "curves", "plot"]

TILTS = (0.0, 30.0)  # deg, about the body's x axis


def curves(heights: np.ndarray, tilt_deg: float, immersion: str) -> dict[str, np.ndarray]:
    """At each CoM height [m] (still water, level at z = 0) and a roll of ``tilt_deg``: the
    buoyancy [N] (water and air), the submerged volume [m^3], and the submerged volume's
    centroid from the CoM, across (world y: the righting arm of the roll) and up (world z)
    [m], NaN where nothing is under water."""
    p = VehicleParams(water=Water(immersion=immersion))
    model = load_model(params=p, textures=False)
    data = mujoco.MjData(model)
    read = hydro.Readout(model)
    half = math.radians(tilt_deg) / 2.0
    out = {k: np.empty(len(heights)) for k in ("buoyancy", "across", "up", "volume")}
    for i, z in enumerate(heights):
        data.qpos[:7] = (0.0, 0.0, z, math.cos(half), math.sin(half), 0.0, 0.0)
        mujoco.mj_forward(model, data)
        body = read.body(data, "huauv")
        wet = body.volume
        out["volume"][i] = wet
        out["buoyancy"][i] = (p.rho_water * wet + p.rho_air * (p.volume - wet)) * p.gravity
        com = data.xipos[model.body("huauv").id]
        cb = np.asarray(body.buoyancy_centre) if wet > 0 else np.full(3, np.nan)
        out["across"][i] = cb[1] - com[1]
        out["up"][i] = cb[2] - com[2]
    return out


def plot(path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from huauv_mj.core.files import atomic_write

    heights = np.linspace(-0.25, 0.25, 201)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for immersion, style in zip(IMMERSION, ("-", "--")):
        for tilt, colour in zip(TILTS, ("tab:blue", "tab:orange")):
            c = curves(heights, tilt, immersion)
            label = f"{immersion}, {tilt:.0f}°"
            axes[0].plot(heights, c["buoyancy"], style, color=colour, label=label)
            axes[1].plot(heights, 1000 * c["across"], style, color=colour, label=label)
            axes[2].plot(heights, 1000 * c["up"], style, color=colour, label=label)
    axes[0].set(ylabel="buoyancy [N]", title="buoyancy")
    axes[1].set(ylabel="CoB across the roll [mm]", title="righting arm (CoB - CoM, world y)")
    axes[2].set(ylabel="CoB above the CoM [mm]", title="CoB height (CoB - CoM, world z)")
    for ax in axes:
        ax.set_xlabel("CoM height above the still surface [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Table 1's octorotor through the still surface: blend (eq. 5) and the "
                 "geometric twin", fontsize=10)  # fmt: skip
    fig.tight_layout()
    atomic_write(path, lambda f: fig.savefig(f, dpi=100, format="png"))
    plt.close(fig)


if __name__ == "__main__":
    plot(sys.argv[1] if len(sys.argv) > 1 else "docs/figures/immersion.png")
