"""The mission's figures as matplotlib PNGs (Agg backend, written atomically).

* ``mission_altitude.png``: altitude against time for every controller, with the reference
  (the paper's Figs. 6/7);
* ``mission_crossings.png``: zoomed panels around each set-point step, every one of which
  crosses or meets the surface;
* ``mission_tracking_error.png``: the 3-D position error against time;
* ``figure8.png``: the figure 8 in 3-D and from the top (the paper's Fig. 5).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from huauv_mj.core.files import atomic_write
from huauv_mj.experiments.scenarios import Scenario  # noqa: E402
from huauv_mj.sim.log import Log  # noqa: E402

__all__ = ["write_all"]

COLOURS = {"pid": "tab:orange", "backstepping": "tab:blue", "robust": "tab:green"}
ZOOM = (-2.0, 25.0)  # seconds around each step


def _save(fig: plt.Figure, path: Path) -> Path:
    atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return path


def _colour(name: str) -> str:
    return COLOURS.get(name, "tab:gray")


def altitude(logs: dict[str, Log], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(11, 4))
    first = next(iter(logs.values()))
    ax.plot(first["t"], first["ref_pos"][:, 2], "k--", lw=1, label="reference")
    for name, log in logs.items():
        ax.plot(log["t"], log["pos"][:, 2], color=_colour(name), lw=1, label=name)
    ax.axhspan(-0.1, 0.1, color="tab:cyan", alpha=0.15, label="density band (±r_c)")
    ax.axhline(0.0, color="tab:cyan", lw=0.8)
    ax.set(xlabel="t [s]", ylabel="z [m]", title="Altitude over the mission")
    ax.legend(loc="upper right", ncol=5, fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def crossings(logs: dict[str, Log], scenario: Scenario, path: Path) -> Path:
    segs = scenario.segments
    cols = 4
    rows = max(1, int(np.ceil(len(segs) / cols)))
    fig, axes = plt.subplots(rows, cols, figsize=(14, 3.2 * rows), squeeze=False)
    for ax, seg in zip(axes.flat, segs):
        lo, hi = seg.start + ZOOM[0], seg.start + ZOOM[1]
        for name, log in logs.items():
            t = log["t"]
            m = (t >= lo) & (t <= hi)
            ax.plot(t[m], log["pos"][m, 2], color=_colour(name), lw=1.2, label=name)
        t = next(iter(logs.values()))["t"]
        m = (t >= lo) & (t <= hi)
        ax.plot(t[m], next(iter(logs.values()))["ref_pos"][m, 2], "k--", lw=1)
        ax.axhline(0.0, color="tab:cyan", lw=0.8)
        ax.set_title(f"{seg.label} (t = {seg.start:g} s)", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(segs) :]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.supxlabel("t [s]")
    fig.supylabel("z [m]")
    fig.tight_layout()
    return _save(fig, path)


def tracking_error(logs: dict[str, Log], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(11, 3.5))
    for name, log in logs.items():
        e = np.linalg.norm(log["pos"] - log["ref_pos"], axis=1)
        ax.semilogy(log["t"], np.maximum(e, 1e-5), color=_colour(name), lw=0.8, label=name)
    ax.set(xlabel="t [s]", ylabel="|p - p_ref| [m]", title="Tracking error over the mission")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return _save(fig, path)


def figure8(logs: dict[str, Log], path: Path) -> Path:
    fig = plt.figure(figsize=(12, 5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    top = fig.add_subplot(1, 2, 2)
    ref = next(iter(logs.values()))["ref_pos"]
    ax3.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=1, label="reference")
    top.plot(ref[:, 0], ref[:, 1], "k--", lw=1, label="reference")
    for name, log in logs.items():
        p = log["pos"]
        ax3.plot(p[:, 0], p[:, 1], p[:, 2], color=_colour(name), lw=1, label=name)
        top.plot(p[:, 0], p[:, 1], color=_colour(name), lw=1, label=name)
    ax3.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="Figure 8 (3-D)")
    top.set(xlabel="x [m]", ylabel="y [m]", title="Figure 8 (top view)", aspect="equal")
    top.legend(fontsize=8)
    top.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


def write_all(
    out: Path, mission: dict[str, Log], fig8: dict[str, Log], scenario: Scenario
) -> list[Path]:
    """Every mission figure into ``out``; returns the paths."""
    return [
        altitude(mission, out / "mission_altitude.png"),
        crossings(mission, scenario, out / "mission_crossings.png"),
        tracking_error(mission, out / "mission_tracking_error.png"),
        figure8(fig8, out / "figure8.png"),
    ]
