"""The ``huauv`` command line.

Exit codes: 0 success, 1 a simulation or I/O failure, 2 a usage error (bad argument).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from controllers import CONTROLLERS
from huauv_mj import __version__

__all__ = ["main"]

CONTROLLER_NAMES = tuple(CONTROLLERS)  # the registry in controllers/ is the one list
# Scenarios available now; the paper's manoeuvres and the mission come with their issue.
SCENARIOS = {
    "dive": "air to water: a step from z = +2 m to z = -2 m (the default main job for now)",
}


class UsageError(ValueError):
    """A bad command-line argument (exit status 2)."""


def _controller(value: str) -> str:
    if value not in CONTROLLER_NAMES:
        raise argparse.ArgumentTypeError(
            f"unknown controller {value!r}; valid names: {', '.join(CONTROLLER_NAMES)}"
        )
    return value


def _positive(value: str) -> float:
    try:
        x = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None
    if not x > 0 or x != x or x == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {value!r}")
    return x


def _writable_dir(path: Path) -> Path:
    """Create ``path`` if needed and check it is writable, before any simulation."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {path}: cannot create directory ({exc.strerror})") from None
    if not os.access(path, os.W_OK):
        raise UsageError(f"--out {path}: directory is not writable")
    return path


def cmd_list(_args: argparse.Namespace) -> int:
    print("scenarios:")
    for name, text in SCENARIOS.items():
        print(f"  {name:<14} {text}")
    print("controllers:")
    for name in CONTROLLER_NAMES:
        print(f"  {name}")
    return 0


def cmd_dive(args: argparse.Namespace) -> int:
    from huauv_mj.demo import dive

    out = _writable_dir(Path(args.out)) if args.out else None
    report = dive(
        controller=args.controller,
        duration=args.duration,
        uncertainty=not args.no_uncertainty,
        seed=args.seed,
        out=out,
        progress=not args.quiet,
    )
    print(report)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="huauv", description="MuJoCo simulator for hybrid aerial-underwater vehicles."
    )
    parser.add_argument("--version", action="version", version=f"huauv-mj {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p_list = sub.add_parser("list", help="list scenarios and controllers")
    p_list.set_defaults(func=cmd_list)

    p_dive = sub.add_parser("dive", help="a short dive across the surface, with a report")
    p_dive.add_argument("--controller", type=_controller, default="robust")
    p_dive.add_argument("--duration", type=_positive, default=30.0, help="seconds (default 30)")
    p_dive.add_argument("--seed", type=int, default=0)
    p_dive.add_argument("--no-uncertainty", action="store_true", help="switch Lambda(t) off")
    p_dive.add_argument("--out", default=None, help="directory for dive_<controller>.npz")
    p_dive.add_argument("--quiet", action="store_true", help="no progress bar")
    p_dive.set_defaults(func=cmd_dive)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except UsageError as exc:
        parser.print_usage(sys.stderr)
        print(f"huauv: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("huauv: interrupted; no partial results were written", file=sys.stderr)
        return 130
    except (RuntimeError, OSError) as exc:
        print(f"huauv: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
