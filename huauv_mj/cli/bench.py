"""``huauv bench``: its options and its command (every figure, ``--only`` a few sections of
:mod:`huauv_mj.bench.sections`, or ``--profile`` one target)."""

from __future__ import annotations

import argparse

from huauv_mj.bench.profile import TARGETS as PROFILE_TARGETS
from huauv_mj.bench.sections import SECTIONS
from huauv_mj.cli import args as argtypes
from huauv_mj.core.errors import ParameterError

__all__ = ["add_parser", "cmd_bench"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """The ``bench`` subcommand's parser, added to ``sub``."""
    p = sub.add_parser("bench", help="what the simulator costs, measured now")
    p.add_argument("--json", action="store_true", help="one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--steps", type=argtypes.count, default=50000, help="steps per figure")
    p.add_argument("--mission", type=argtypes.positive, default=3000.0, help="mission s")
    p.add_argument(
        "--sweep", type=argtypes.count0, default=200, help="campaign samples to time (0: none)"
    )
    p.add_argument(
        "--only",
        type=argtypes.bench_sections,
        default=None,
        metavar="SECTIONS",
        help="only these sections, comma-separated, each with its own lines (--json: only "
        f"their keys): {', '.join(SECTIONS)}",
    )
    p.add_argument(
        "--jobs",
        type=argtypes.count,
        default=None,
        help="--only mission: the main job's worker processes (default: cores)",
    )
    p.add_argument(
        "--profile",
        choices=tuple(PROFILE_TARGETS),
        default=None,
        help="only TARGET: sweep (where the --sweep campaign's wall goes, by category), "
        "meshes (a mesh's cost by its faces) or surface (each term of a surface step)",
        metavar="TARGET",
    )
    p.set_defaults(func=cmd_bench)
    return p


def cmd_bench(args: argparse.Namespace) -> int:
    import json

    if args.profile is not None and args.only is not None:
        raise ParameterError("give --only or --profile, not both")
    if args.profile is not None:
        from huauv_mj.bench import profile

        report = profile.profile(args.profile, args.sweep or 200)
        print(json.dumps(report, indent=1) if args.json else profile.table(report))
        return 0
    if args.only is not None:
        from huauv_mj.bench import sections

        by_section = sections.measure(args.only, steps=args.steps, mission=args.mission,
                                      jobs=args.jobs, progress=not args.quiet)  # fmt: skip
        merged = {k: v for figures in by_section.values() for k, v in figures.items()}
        print(json.dumps(merged, indent=1) + "\n" if args.json else sections.report(by_section),
              end="")  # fmt: skip
        return 0
    from huauv_mj.bench import measure as bench

    figures = bench.measure(steps=args.steps, mission=args.mission, sweep=args.sweep,
                            progress=not args.quiet)  # fmt: skip
    print(json.dumps(figures, indent=1) if args.json else bench.table(figures), end="\n")
    return 0
