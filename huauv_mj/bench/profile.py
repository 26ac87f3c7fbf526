"""``huauv bench --profile TARGET``: where a command's wall goes, by category.

Target ``sweep``: the campaign of ``huauv sweep --samples N`` on the batch backend (the
paper's three laws on the four manoeuvres, 60 s each), run once with a
:class:`~huauv_mj.sim.profile.Profile` on this machine's cores, into a temporary folder. The
table gives each category's thread-seconds and its share of cores x wall, with the share
no clock saw.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from huauv_mj.sim.profile import CATEGORIES, Profile

__all__ = ["TARGETS", "profile", "table"]

TARGETS = {
    "sweep": "the campaign of huauv sweep on the batch backend",
    "meshes": "a mesh's cost by its faces, deep and at the surface, beside a box",
    "surface": "what each term of one surface step costs, the paper's vehicle in a sea",
}


def profile(target: str, samples: int = 200) -> dict:
    """The profile of ``target`` (:data:`TARGETS`) as :meth:`Profile.report` gives it."""
    if target not in TARGETS:
        raise ValueError(f"unknown profile target {target!r}; valid: {', '.join(TARGETS)}")
    if target in ("meshes", "surface"):
        import datetime

        import mujoco

        from huauv_mj.bench.meshes import mesh_costs
        from huauv_mj.bench.surface import profile as surface_profile

        out = mesh_costs() if target == "meshes" else surface_profile()
        out.update(target=target, machine=f"{os.cpu_count()} cores", mujoco=mujoco.__version__,
                   date=datetime.date.today().isoformat())  # fmt: skip
        return out
    from huauv_mj.bench.batch import CONTROLLERS, MANOEUVRES
    from huauv_mj.experiments import campaign, sweep

    lanes = os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as tmp:
        prof = Profile(lanes)
        records = sweep.run_sweep(samples, CONTROLLERS, MANOEUVRES,
                                  dict(campaign.DEFAULT_SPREADS), Path(tmp) / "sweep",
                                  jobs=lanes, progress=False, profile=prof)  # fmt: skip
        out = prof.report()
    out.update(target=target, samples=samples, runs=len(records))
    return out


def table(report: dict) -> str:
    """The report as a Markdown table, one row per category, then the unseen share (the
    ``meshes`` target: :func:`huauv_mj.bench.meshes.table`)."""
    if report["target"] == "meshes":
        from huauv_mj.bench.meshes import table as mesh_table

        return mesh_table(report)
    if report["target"] == "surface":
        from huauv_mj.bench.surface import table as surface_table

        return surface_table(report)
    lanes, wall = report["lanes"], report["wall_s"]
    lines = [
        f"`huauv bench --profile {report['target']}`: {report['runs']} runs, {wall:.1f} s wall "
        f"on {lanes} cores ({lanes * wall:.1f} thread-seconds)",
        "",
        "| category | thread-seconds | share | what |",
        "|---|---|---|---|",
    ]
    for key, what in CATEGORIES.items():
        s, share = report["seconds"][key], report["shares"][key]
        lines.append(f"| {key} | {s:.1f} | {100 * share:.1f} % | {what} |")
    other = report["other_share"]
    lines.append(f"| other | {other * lanes * wall:.1f} | {100 * other:.1f} % "
                 "| CPU the process spent where no clock was |")  # fmt: skip
    return "\n".join(lines)
