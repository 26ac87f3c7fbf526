"""The ``huauv`` command line.

Exit codes: 0 success, 1 a simulation or I/O failure, 2 a usage error (bad argument).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path

from controllers import CONTROLLERS
from huauv_mj import __version__
from huauv_mj.params import ParameterError

__all__ = ["main"]

CONTROLLER_NAMES = tuple(CONTROLLERS)  # the registry in controllers/ is the one list


class UsageError(ValueError):
    """A bad command-line argument (exit status 2)."""


def _scenario(value: str) -> str:
    from huauv_mj.scenarios import SCENARIOS

    if value not in SCENARIOS:
        raise argparse.ArgumentTypeError(
            f"unknown scenario {value!r}; valid names: {', '.join(SCENARIOS)}"
        )
    return value


def _controller_list(value: str) -> list[str]:
    names = [v.strip() for v in value.split(",") if v.strip()]
    if not names:
        raise argparse.ArgumentTypeError("no controllers given")
    return [_controller(n) for n in names]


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


def cmd_list(_args: argparse.Namespace) -> int:
    from huauv_mj.scenarios import SCENARIOS

    print("scenarios:")
    for name, sc in SCENARIOS.items():
        print(f"  {name:<18} {sc.description}")
    print("controllers:")
    for name in CONTROLLER_NAMES:
        print(f"  {name}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from huauv_mj import experiments, metrics
    from huauv_mj.simulation import request_stop

    signal.signal(signal.SIGINT, request_stop)  # Ctrl-C stops between steps, cleanly

    if args.out is not None:
        experiments.check_writable(args.out)
    result = experiments.run(
        args.scenario,
        args.controller,
        duration=args.duration,
        out=args.out,
        seed=args.seed,
        uncertainty=not args.no_uncertainty,
        smooth=args.smooth,
        progress=not args.quiet,
    )
    print(metrics.to_markdown(result.metrics), end="")
    if result.path is not None:
        print(f"log: {result.path}")
    return 0


def cmd_mission(args: argparse.Namespace) -> int:
    from huauv_mj import experiments, metrics

    table = experiments.mission(
        args.controllers,
        duration=args.duration,
        out=args.out,
        seed=args.seed,
        uncertainty=not args.no_uncertainty,
        smooth=args.smooth,
        progress=not args.quiet,
        jobs=args.jobs,
    )
    print(metrics.to_markdown(table), end="")
    print(f"results: {args.out}/ (mission_*.npz, figure8_*.npz, metrics.csv, metrics.md, *.png)")
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    from huauv_mj import render

    settings = render.RenderSettings(args.width, args.height, args.fps, args.speed)
    render.select_backend(args.gl)  # before MuJoCo's GL is touched; fails fast if missing
    out = Path(args.out)
    experiments_check = out.parent if str(out.parent) else Path(".")
    from huauv_mj.experiments import check_writable

    check_writable(experiments_check)
    path = render.render(
        args.scenario,
        args.controller,
        out,
        duration=args.duration,
        settings=settings,
        backend=args.gl,
        uncertainty=not args.no_uncertainty,
    )
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    return 0


def _task_list(value: str) -> list[str]:
    from huauv_mj.suite import SUITE

    names = [v.strip() for v in value.split(",") if v.strip()]
    for n in names:
        if n not in SUITE:
            raise argparse.ArgumentTypeError(f"unknown task {n!r}; valid names: {', '.join(SUITE)}")
    if not names:
        raise argparse.ArgumentTypeError("no tasks given")
    return names


def _count(value: str) -> int:
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {value!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value!r}")
    return n


def cmd_suite_list(_args: argparse.Namespace) -> int:
    from huauv_mj.suite import SUITE, huauv

    print("tasks (domain huauv; load with huauv_mj.suite.load(name)):")
    for name in SUITE:
        print(f"  {name:<12} time limit {huauv.TIME_LIMITS[name]:g} s")
    return 0


def cmd_suite_bench(args: argparse.Namespace) -> int:
    from huauv_mj.suite import SUITE, bench

    print(bench.table(args.tasks or list(SUITE), args.episodes), end="")
    return 0


def _manoeuvre_list(value: str) -> list[str]:
    names = [v.strip() for v in value.split(",") if v.strip()]
    if not names:
        raise argparse.ArgumentTypeError("no manoeuvres given")
    return [_scenario(n) for n in names]


def cmd_sweep(args: argparse.Namespace) -> int:
    from huauv_mj import campaign, sweep
    from huauv_mj.experiments import check_writable

    spreads = campaign.parse_spreads(args.spread)
    if args.backend == "ray" and args.address:
        sweep.check_ray_address(args.address)  # fail fast, before anything is written
    out = check_writable(args.out)
    records = sweep.run_sweep(
        args.samples,
        args.controllers,
        args.manoeuvres,
        spreads,
        out,
        seed=args.seed,
        backend=args.backend,
        address=args.address,
        duration=args.duration,
        jobs=args.jobs,
        progress=not args.quiet,
    )
    print((out / "summary.md").read_text(), end="")
    print(f"{len(records)} runs in {out / 'samples.jsonl'}")
    return 0


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=int, default=0, help="sensor-noise seed (default 0)")
    p.add_argument("--no-uncertainty", action="store_true", help="switch Lambda(t) off")
    p.add_argument("--smooth", action="store_true", help="minimum-jerk instead of step references")
    p.add_argument("--quiet", action="store_true", help="no progress bars")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="huauv", description="MuJoCo simulator for hybrid aerial-underwater vehicles."
    )
    parser.add_argument("--version", action="version", version=f"huauv-mj {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p_list = sub.add_parser("list", help="list scenarios and controllers")
    p_list.set_defaults(func=cmd_list)

    p_run = sub.add_parser("run", help="run one scenario with one controller")
    p_run.add_argument("scenario", type=_scenario, help="see `huauv list`")
    p_run.add_argument("--controller", type=_controller, default="robust")
    p_run.add_argument(
        "--duration", type=_positive, default=None, help="seconds (default: the scenario's)"
    )
    p_run.add_argument("--out", default=None, help="directory for SCENARIO_CONTROLLER.npz")
    _common(p_run)
    p_run.set_defaults(func=cmd_run)

    p_mission = sub.add_parser("mission", help="the main job: figure 8 and the 3000 s mission")
    p_mission.add_argument(
        "--controllers",
        type=_controller_list,
        default=list(CONTROLLER_NAMES),
        help="comma-separated (default: all)",
    )
    p_mission.add_argument(
        "--duration", type=_positive, default=3000.0, help="seconds (default 3000)"
    )
    p_mission.add_argument("--out", default="results/mission", help="default results/mission")
    p_mission.add_argument(
        "--jobs", type=int, default=None, help="worker processes (default: cores)"
    )
    _common(p_mission)
    p_mission.set_defaults(func=cmd_mission)
    p_sweep = sub.add_parser("sweep", help="a Monte Carlo robustness campaign")
    p_sweep.add_argument("--samples", type=_count, required=True)
    p_sweep.add_argument("--controllers", type=_controller_list, default=["pid", "robust"])
    p_sweep.add_argument(
        "--manoeuvres", type=_manoeuvre_list, default=["water-to-air", "surface-to-air"]
    )
    p_sweep.add_argument("--spread", default=None, help="e.g. mass=0.2,r_c=0.5 (relative)")
    p_sweep.add_argument("--seed", type=int, default=0)
    p_sweep.add_argument("--backend", choices=("local", "ray"), default="local")
    p_sweep.add_argument("--address", default=None, help="Ray cluster host:port")
    p_sweep.add_argument("--duration", type=_positive, default=None, help="s per run")
    p_sweep.add_argument("--jobs", type=_count, default=None, help="workers (default: cores)")
    p_sweep.add_argument("--out", default="results/sweep")
    p_sweep.add_argument("--quiet", action="store_true")
    p_sweep.set_defaults(func=cmd_sweep)

    p_suite = sub.add_parser("suite", help="the dm_control tasks: list, bench")
    suite_sub = p_suite.add_subparsers(dest="suite_command", required=True)
    suite_sub.add_parser("list", help="list the tasks").set_defaults(func=cmd_suite_list)
    p_bench = suite_sub.add_parser("bench", help="baseline returns and steps per second")
    p_bench.add_argument("--episodes", type=_count, default=5, help="seeds per policy (5)")
    p_bench.add_argument("--tasks", type=_task_list, default=None, help="comma-separated")
    p_bench.set_defaults(func=cmd_suite_bench)

    p_render = sub.add_parser("render", help="an offscreen MP4 of a scenario (OSMesa)")
    p_render.add_argument("scenario", type=_scenario)
    p_render.add_argument(
        "--controller",
        type=_controller_list,
        default=["robust"],
        help="one name, or two comma-separated for side by side",
    )
    p_render.add_argument("--duration", type=_positive, default=None)
    p_render.add_argument("--width", type=int, default=640)
    p_render.add_argument("--height", type=int, default=360)
    p_render.add_argument("--fps", type=int, default=30)
    p_render.add_argument("--speed", type=_positive, default=1.0, help="x real time")
    p_render.add_argument("--gl", choices=("osmesa", "egl"), default=None, help="default osmesa")
    p_render.add_argument("--no-uncertainty", action="store_true", help="switch Lambda(t) off")
    p_render.add_argument("--out", required=True, help="FILE.mp4")
    p_render.set_defaults(func=cmd_render)
    return parser


def _preselect_gl(argv: Sequence[str]) -> None:
    """MuJoCo reads MUJOCO_GL when it is imported, which parsing may already do: set it first.

    The tool renders headless: OSMesa unless ``--gl egl`` is given or MUJOCO_GL is set.
    """
    args = list(argv)
    for i, a in enumerate(args):
        if a == "--gl" and i + 1 < len(args):
            os.environ["MUJOCO_GL"] = args[i + 1]
        elif a.startswith("--gl="):
            os.environ["MUJOCO_GL"] = a.split("=", 1)[1]
    os.environ.setdefault("MUJOCO_GL", "osmesa")


def main(argv: Sequence[str] | None = None) -> int:
    _preselect_gl(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (UsageError, ParameterError) as exc:
        parser.print_usage(sys.stderr)
        print(f"huauv: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("huauv: interrupted; no partial results were written", file=sys.stderr)
        return 130
    except (RuntimeError, OSError) as exc:  # includes RenderError
        print(f"huauv: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
