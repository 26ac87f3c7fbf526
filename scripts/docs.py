"""Write the generated blocks of the docs, or check that they are current.

A block is the text between ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->`` in a page
of ``docs/`` (or the README). Each is written by the code or the command that measures it:

* ``cli`` (docs/cli.md): every command's ``--help``, from the argparse parsers;
* ``observation`` (docs/suite.md): the Gymnasium observation's fields, from the code;
* ``mission`` (docs/results.md): ``metrics.md`` of a ``huauv mission`` run (``--mission DIR``);
* ``mission_geometric`` (docs/results.md): the paper's metrics in blend and in geometric
  immersion side by side, from ``metrics.csv`` of ``huauv mission`` and of ``huauv mission
  --immersion geometric`` (``--mission DIR --mission-geometric DIR``);
* ``claims`` (docs/results.md), and ``headline`` (README.md: robust backstepping's wins),
  from ``claims.md`` of a ``huauv claims`` run (``--claims DIR``);
* ``sweep`` (docs/campaigns.md): ``summary.md`` of ``huauv sweep --samples 200``
  (``--sweep DIR``);
* ``seas`` (docs/results.md), and ``seas_headline`` (README.md: success against Hs), from
  ``seas.md`` and ``seas.csv`` of a ``huauv seas`` run (``--seas DIR``, whose ``seas.png``
  is copied to docs/figures/); ``--seas-map DIR`` (a ``huauv seas --map`` run) copies its
  ``seas_map.png`` and ``seas_map.csv`` there;
* ``learning`` (docs/learning.md): the learning table,
  :func:`huauv_mj.training.table.learning_table` (``--learning``, which scores the committed
  policies and the classical controllers now, about a minute);
* ``bench`` (docs/performance.md): the figures table, from :data:`BENCH`, the report of
  ``huauv bench --json`` (committed);
* ``surface`` (docs/performance.md): one surface step term by term, from :data:`SURFACE`,
  the report of ``huauv bench --profile surface --json`` (committed);
* ``meshes`` (docs/performance.md): the mesh cost table, from :data:`MESHES`, the report of
  ``huauv bench --profile meshes --json`` (committed);
* ``profile`` (docs/performance.md), and ``profile_headline`` (README.md: the campaign's
  physics share), from :data:`PROFILE`, the report of ``huauv bench --profile sweep --json``
  (committed; ``--profile FILE`` takes another and writes it there).

Run: ``.venv/bin/python scripts/docs.py [--check] [--mission DIR] [--mission-geometric DIR]
[--claims DIR] [--sweep DIR] [--seas DIR] [--seas-map DIR] [--learning]``.
Without a source option only the blocks made from code and committed files (cli,
observation, profile, meshes, bench, surface) are written.
``--check`` writes nothing and exits 1 if a block differs, naming it.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "osmesa")  # before huauv_mj is imported (its OSMesa guard)
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # this checkout's huauv_mj, whichever is installed
PAGES = {"cli": "docs/cli.md", "observation": "docs/suite.md", "mission": "docs/results.md",
         "mission_geometric": "docs/results.md",
         "claims": "docs/results.md", "headline": "README.md",
         "sweep": "docs/campaigns.md", "learning": "docs/learning.md", "seas": "docs/results.md",
         "seas_headline": "README.md", "profile": "docs/performance.md",
         "profile_headline": "README.md", "meshes": "docs/performance.md",
         "bench": "docs/performance.md", "surface": "docs/performance.md"}  # fmt: skip
PROFILE = ROOT / "docs" / "figures" / "profile_sweep.json"
MESHES = ROOT / "docs" / "figures" / "mesh_costs.json"  # huauv bench --profile meshes --json
BENCH = ROOT / "docs" / "figures" / "bench.json"  # huauv bench --json
SURFACE = ROOT / "docs" / "figures" / "surface_profile.json"  # huauv bench --profile surface


def block(text: str, name: str) -> str:
    """The body of block ``name`` in ``text`` (ValueError if the page has none)."""
    match = re.search(rf"<!-- generated: {name} -->\n(.*?)<!-- end: {name} -->", text, re.S)
    if match is None:
        raise ValueError(f"no block {name!r} (<!-- generated: {name} --> ... <!-- end -->)")
    return match.group(1)


def replace(text: str, name: str, body: str) -> str:
    block(text, name)  # it exists
    pattern = rf"(<!-- generated: {name} -->\n).*?(<!-- end: {name} -->)"
    return re.sub(pattern, lambda m: m.group(1) + body + m.group(2), text, count=1, flags=re.S)


def cli() -> str:
    from huauv_mj.cli import reference

    return reference.markdown() + "\n"


def observation() -> str:
    from huauv_mj.gym.env import observation_table

    return observation_table()


def _table(path: Path) -> str:
    """A results file's Markdown table (its lines that start with "|")."""
    return "".join(line for line in path.read_text().splitlines(True) if line.startswith("|"))


# the paper's metrics, blend beside geometric: (csv column, title, format)
COMPARED = (("overshoot_pct", "overshoot [%]", "{:.1f}"), ("settling_s", "settling 2% [s]",
            "{:.2f}"), ("rmse_m", "RMSE [m]", "{:.3f}"), ("max_tilt_deg", "max tilt [deg]",
            "{:.1f}"))  # fmt: skip


def mission_geometric(blend: Path, geometric: Path) -> str:
    """Each manoeuvre and controller: the metrics in blend (the paper's) and in geometric
    immersion (the twin), from the two runs' ``metrics.csv``."""
    import csv

    def rows(path: Path) -> dict:
        out = {}
        for r in csv.DictReader((path / "metrics.csv").read_text().splitlines()):
            out[r["manoeuvre"], r["controller"]] = r
        return out

    a, b = rows(blend), rows(geometric)
    head = "| manoeuvre | controller | " + " | ".join(
        f"{t}, blend | {t}, geometric" for _, t, _ in COMPARED) + " |"  # fmt: skip
    lines = [head, "|---|---|" + "---|---|" * len(COMPARED)]

    def cell(r: dict, key: str, fmt: str) -> str:
        v = r.get(key, "")
        try:
            return fmt.format(float(v)) if v not in ("", "nan") else "-"
        except ValueError:
            return "-"

    for key in a:
        cells = [f"{cell(a[key], c, f)} | {cell(b[key], c, f)}" for c, _, f in COMPARED]
        lines.append(f"| {key[0]} | {key[1]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def headline(path: Path) -> str:
    """The README's table: robust backstepping's share of draws won, from ``claims.md``."""
    lines = ["| claim | manoeuvre | robust beats PID | robust beats backstepping |",
             "|---|---|---|---|"]  # fmt: skip
    for line in _table(path).splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        if cells[2] == "robust":
            lines.append(f"| {cells[0]} | {cells[1]} | {cells[7]} | {cells[8]} |")
    return "\n".join(lines) + "\n"


def seas_headline(path: Path) -> str:
    """The README's table: each controller's dive success rate against Hs (and, where one
    takes off in fewer than all of the draws, its takeoffs too)."""
    import csv

    rows = list(csv.DictReader(path.read_text().splitlines()))
    heights = sorted({float(r["hs_m"]) for r in rows})
    lines = ["| crossing | " + " | ".join(f"Hs {h:g} m" for h in heights) + " |",
             "|---|" + "---|" * len(heights)]  # fmt: skip
    for crossing, word in (("air-to-water", "dive"), ("water-to-air", "takeoff")):
        for c in sorted({r["controller"] for r in rows}):
            cell = {float(r["hs_m"]): float(r["success"]) for r in rows
                    if r["crossing"] == crossing and r["controller"] == c}  # fmt: skip
            if word == "takeoff" and all(v == 1.0 for v in cell.values()):
                continue
            cells = " | ".join(f"{100 * cell[h]:.0f} %" for h in heights)
            lines.append(f"| {word}, {c} | {cells} |")
    return "\n".join(lines) + "\n"


def _copy(src: Path, *names: str) -> None:
    import shutil

    for name in names:
        shutil.copyfile(src / name, ROOT / "docs" / "figures" / name)


def _profile_report() -> dict:
    import json

    return json.loads(PROFILE.read_text())


def profile() -> str:
    """The campaign's profile table (:func:`huauv_mj.bench.profile.table`)."""
    from huauv_mj.bench.profile import table

    return table(_profile_report()) + "\n"


def profile_headline() -> str:
    """The README's line: where the campaign's two cores went."""
    r = _profile_report()
    share = r["shares"]
    rest = 100 * (1 - share["physics"] - share["control"])
    return (f"**Speed:** `huauv sweep --samples {r['samples']}` ({r['runs']} runs) ran "
            f"{r['wall_s']:.0f} s on {r['lanes']} cores: {100 * share['physics']:.1f} % of "
            f"their time in MuJoCo's steps, {100 * share['control']:.1f} % in the laws, "
            f"{rest:.1f} % [elsewhere](docs/performance.md#the-campaign) "
            f"(`huauv bench --profile sweep`).\n")  # fmt: skip


def bench() -> str:
    """The figures table (:func:`huauv_mj.bench.measure.table`) from :data:`BENCH`."""
    import json

    from huauv_mj.bench.measure import table

    return table(json.loads(BENCH.read_text())) + "\n"


def surface() -> str:
    """The surface step's breakdown (:func:`huauv_mj.bench.surface.table`) from :data:`SURFACE`."""
    import json

    from huauv_mj.bench.surface import table

    return table(json.loads(SURFACE.read_text())) + "\n"


def meshes() -> str:
    """The mesh cost table (:func:`huauv_mj.bench.meshes.table`) from :data:`MESHES`."""
    import json

    from huauv_mj.bench.meshes import table

    return table(json.loads(MESHES.read_text())) + "\n"


def learning() -> str:
    """The learning table (:func:`huauv_mj.training.table.learning_table`), scored now."""
    from huauv_mj.training.table import learning_table

    return learning_table()


def sources(args: argparse.Namespace) -> dict[str, Callable[[], str]]:
    out: dict[str, Callable[[], str]] = {"cli": cli, "observation": observation,
                                         "profile": profile, "meshes": meshes, "bench": bench,
                                         "surface": surface,
                                         "profile_headline": profile_headline}  # fmt: skip
    if args.mission:
        out["mission"] = lambda: _table(Path(args.mission) / "metrics.md")
    if args.mission and args.mission_geometric:
        out["mission_geometric"] = lambda: mission_geometric(
            Path(args.mission), Path(args.mission_geometric)
        )
    if args.claims:
        out["claims"] = lambda: _table(Path(args.claims) / "claims.md")
        out["headline"] = lambda: headline(Path(args.claims) / "claims.md")
    if args.sweep:
        out["sweep"] = lambda: _table(Path(args.sweep) / "summary.md")
    if args.seas:
        out["seas"] = lambda: _table(Path(args.seas) / "seas.md")
        out["seas_headline"] = lambda: seas_headline(Path(args.seas) / "seas.csv")
    if args.learning:
        out["learning"] = learning
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if stale")
    parser.add_argument("--mission", metavar="DIR", help="a huauv mission output folder")
    parser.add_argument(
        "--mission-geometric",
        metavar="DIR",
        help="a huauv mission --immersion geometric output folder",
    )
    parser.add_argument("--claims", metavar="DIR", help="a huauv claims output folder")
    parser.add_argument("--sweep", metavar="DIR", help="a huauv sweep --samples 200 output folder")
    parser.add_argument("--seas", metavar="DIR", help="a huauv seas output folder")
    parser.add_argument("--seas-map", metavar="DIR", help="a huauv seas --map output folder")
    parser.add_argument("--learning", action="store_true", help="score the learning table now")
    parser.add_argument("--profile", metavar="FILE", help="a huauv bench --profile sweep --json")
    args = parser.parse_args(argv)
    if args.profile and not args.check:
        PROFILE.write_text(Path(args.profile).read_text())
    if args.seas and not args.check:
        _copy(Path(args.seas), "seas.png")
    if args.seas_map and not args.check:
        _copy(Path(args.seas_map), "seas_map.png", "seas_map.csv")
    stale = []
    for name, make in sources(args).items():
        page = ROOT / PAGES[name]
        text = page.read_text()
        body = make()
        if block(text, name) == body:
            continue
        stale.append(name)
        if not args.check:
            page.write_text(replace(text, name, body))
            print(f"docs: wrote {name} in {PAGES[name]}")
    if args.check and stale:
        print(f"docs: stale blocks: {', '.join(stale)} (run scripts/docs.py)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
