"""The ``huauv`` command line.

Exit codes: 0 success, 1 a simulation or I/O failure, 2 a usage error (bad argument).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from controllers import PAPER_CONTROLLERS
from huauv_mj import __version__
from huauv_mj.cli import args as argtypes
from huauv_mj.cli import bench, commands
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.water import IMMERSION

__all__ = ["main"]


def _water(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--vehicle",
        choices=("octorotor", "quadrotor"),
        default="octorotor",
        help="the paper's octorotor (default) or the quadrotor of models/quadrotor",
    )
    p.add_argument(
        "--immersion",
        choices=IMMERSION,
        default=None,
        help="blend: eq. 5's density blend at the CoM (the paper's); geometric: the vehicle's "
        "fluid geoms, its volume and centre of buoyancy against the local surface (default: the "
        "vehicle's own, blend for the octorotor, geometric for the quadrotor)",
    )
    # an alias: --fluid paper is --immersion blend, --fluid geometric --immersion geometric
    p.add_argument(
        "--fluid", dest="immersion", type=argtypes.fluid_alias,
        help="the same as --immersion: paper (blend) or geometric"
    )  # fmt: skip
    p.add_argument(
        "--waves",
        type=argtypes.waves,
        default=None,
        metavar="HEIGHT,PERIOD[,DIRECTION]",
        help="a linear deep-water wave: height m, period s, direction deg",
    )
    p.add_argument(
        "--sea",
        type=argtypes.sea,
        default=None,
        metavar="HS,TP[,GAMMA[,DIR[,SPREAD]]]",
        help="a seeded JONSWAP sea of 64 components: significant height m, peak period s, "
        "peakedness (3.3), direction deg (0), cos-2s spreading exponent 0-100 (0)",
    )
    p.add_argument(
        "--rotor-effects",
        type=argtypes.rotor_effects,
        default=(),
        metavar="EFFECTS",
        help="the rotors' surface effects: all, none, or of near_water,lost_area,ventilation "
        "(default none, the paper's medium blend)",
    )
    p.add_argument(
        "--rotor-radius",
        type=argtypes.rotor_radius,
        default=None,
        metavar="R[,R2,...]",
        help="the rotors' disc radii m, one for all or one per rotor (default: the model's)",
    )
    p.add_argument(
        "--wave-inertia",
        type=argtypes.wave_inertia,
        default=None,
        metavar="C",
        help="geometric immersion: the waves' inertia (Froude-Krylov) force's coefficient, "
        "0 to switch it off (default 1, the linear wave's)",
    )
    p.add_argument(
        "--current",
        type=argtypes.current,
        default=None,
        metavar="VX,VY[,SHEAR]",
        help="surface current m/s, less SHEAR m/s per metre of depth",
    )


def _common(p: argparse.ArgumentParser) -> None:
    _water(p)
    p.add_argument("--seed", type=argtypes.count0, default=0, help="sensor-noise seed (default 0)")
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
    p_list.set_defaults(func=commands.cmd_list)

    p_run = sub.add_parser("run", help="run one scenario with one controller")
    p_run.add_argument("scenario", type=argtypes.scenario, help="see `huauv list`")
    p_run.add_argument("--controller", type=argtypes.controller, default="robust")
    p_run.add_argument(
        "--duration", type=argtypes.positive, default=None, help="seconds (default: the scenario's)"
    )
    p_run.add_argument("--out", default=None, help="directory for SCENARIO_CONTROLLER.npz")
    _common(p_run)
    p_run.set_defaults(func=commands.cmd_run)

    p_mission = sub.add_parser("mission", help="the main job: figure 8 and the 3000 s mission")
    p_mission.add_argument(
        "--controllers",
        type=argtypes.controller_list,
        default=list(PAPER_CONTROLLERS),
        help="comma-separated (default: the paper's three, " + ",".join(PAPER_CONTROLLERS) + ")",
    )
    p_mission.add_argument(
        "--duration", type=argtypes.positive, default=3000.0, help="seconds (default 3000)"
    )
    p_mission.add_argument("--out", default="results/mission", help="default results/mission")
    p_mission.add_argument(
        "--jobs", type=argtypes.count, default=None, help="worker processes (default: cores)"
    )
    _common(p_mission)
    p_mission.set_defaults(func=commands.cmd_mission)
    p_seas = sub.add_parser("seas", help="crossing the surface in irregular seas: success vs Hs")
    p_seas.add_argument("--draws", type=argtypes.count, default=50, help="per sea state (50)")
    p_seas.add_argument("--controllers", type=argtypes.controller_list, default=None,
                        help="the paper's three and wave, the wave-aware crossing")  # fmt: skip
    p_seas.add_argument(
        "--heights",
        type=argtypes.heights,
        default=None,
        metavar="HS,...",
        help="significant wave heights m (0,0.1,...,0.5; with --map 0.1,0.2,...,1)",
    )
    p_seas.add_argument(
        "--map",
        action="store_true",
        help="each height at each peak steepness Hs/lambda_p of 1-8 %% (Tp from it), instead "
        "of the wind sea's Tp: seas_map.csv and seas_map.png",
    )
    p_seas.add_argument(
        "--immersion",
        choices=IMMERSION,
        default="geometric",
        help="geometric: the fluid geoms, Table 1's vehicle against the local surface "
        "(default); blend: the paper's model, eq. 5 at the CoM, which feels no wave slope",
    )
    p_seas.add_argument("--seed", type=argtypes.count0, default=0)
    p_seas.add_argument("--quiet", action="store_true", help="no progress bar")
    p_seas.add_argument("--out", default=None, help="results/seas (--map: results/seas_map)")
    p_seas.set_defaults(func=commands.cmd_seas)

    p_sweep = sub.add_parser("sweep", help="a Monte Carlo robustness campaign")
    p_sweep.add_argument("--samples", type=argtypes.count, required=True)
    p_sweep.add_argument("--controllers", type=argtypes.controller_list, default=["pid", "robust"])
    p_sweep.add_argument(
        "--manoeuvres", type=argtypes.manoeuvre_list, default=["water-to-air", "surface-to-air"]
    )
    p_sweep.add_argument(
        "--spread",
        default=None,
        help="e.g. mass=0.2,r_c=0.5 (relative); wave_height=0.5,current=0.3 (up to m, m/s)",
    )
    p_sweep.add_argument("--seed", type=argtypes.count0, default=0)
    p_sweep.add_argument(
        "--backend",
        choices=("batch", "local", "ray"),
        default="batch",
        help="batch: mujoco.batch on this machine's cores (default); local: a process per "
        "run; ray: batches on a Ray cluster",
    )
    p_sweep.add_argument("--address", default=None, help="Ray cluster host:port")
    p_sweep.add_argument("--duration", type=argtypes.positive, default=None, help="s per run")
    p_sweep.add_argument(
        "--jobs", type=argtypes.count, default=None, help="workers (default: cores)"
    )
    p_sweep.add_argument("--out", default="results/sweep")
    p_sweep.add_argument("--quiet", action="store_true")
    p_sweep.set_defaults(func=commands.cmd_sweep)

    p_claims = sub.add_parser("claims", help="the paper's claims over seeded draws, with CIs")
    p_claims.add_argument(
        "--claims", default=None, help="comma-separated: tracking,overshoot,settling (all)"
    )
    p_claims.add_argument("--draws", type=argtypes.count, default=100, help="default 100")
    p_claims.add_argument(
        "--spread",
        default=None,
        help="e.g. amplitude=0.2,phase=6.283,offset=0.1,heading=3.1416 (the defaults)",
    )
    p_claims.add_argument("--seed", type=argtypes.count0, default=0)
    p_claims.add_argument("--out", default="results/claims")
    p_claims.add_argument("--quiet", action="store_true")
    p_claims.set_defaults(func=commands.cmd_claims)

    bench.add_parser(sub)

    p_check = sub.add_parser(
        "fluid-check", help="is a model ready for the water? checks and a table (exit 1: not)"
    )
    p_check.add_argument("model", help="an MJCF or URDF file")
    p_check.add_argument(
        "body", help="the body to put in the water, with its subtree (a free joint, or none)"
    )
    p_check.add_argument(
        "--geoms", default="collision", help="collision (default), all, group:N[,M...], "
        "class:NAME, or names"
    )  # fmt: skip
    p_check.add_argument(
        "--open-meshes", choices=("refuse", "hull"), default="refuse",
        help="an open mesh: refuse (default), or float it by its convex hull"
    )  # fmt: skip
    p_check.add_argument("--rho-water", type=argtypes.positive, default=1000.0, help="kg/m^3")
    p_check.add_argument("--contacts", action="store_true", help="keep the model's contacts")
    p_check.add_argument("--settle", type=argtypes.positive, default=30.0, help="drop length, s")
    p_check.add_argument("--energy", type=argtypes.positive, default=60.0, help="energy runs, s")
    p_check.add_argument("--samples", type=argtypes.count, default=20000, help="points per geom")
    p_check.add_argument("--timestep", type=argtypes.positive, default=None, help="s (the model's)")
    p_check.add_argument(
        "--accept-density",
        action="store_true",
        help="a mean density outside 100-10000 kg/m^3 is reported, not failed",
    )
    p_check.add_argument("--json", action="store_true", help="one JSON object")
    p_check.set_defaults(func=commands.cmd_fluid_check)

    p_suite = sub.add_parser("suite", help="the dm_control tasks: list, bench")
    suite_sub = p_suite.add_subparsers(dest="suite_command", required=True)
    suite_sub.add_parser("list", help="list the tasks").set_defaults(func=commands.cmd_suite_list)
    p_bench = suite_sub.add_parser("bench", help="baseline returns and steps per second")
    p_bench.add_argument(
        "--episodes", type=argtypes.count, default=10, help="seeds per policy (10)"
    )
    p_bench.add_argument("--tasks", type=argtypes.task_list, default=None, help="comma-separated")
    p_bench.add_argument("--policy", default=None, help="an SB3 policy file: a column 'file'")
    p_bench.add_argument("--quiet", action="store_true", help="no progress bar")
    p_bench.set_defaults(func=commands.cmd_suite_bench)

    p_train = suite_sub.add_parser("train", help="train PPO or SAC (the [rl] extra)")
    p_train.add_argument("task", help="a task of `huauv suite list`")
    p_train.add_argument("--algo", default="ppo", help="ppo or sac (default ppo)")
    p_train.add_argument("--steps", type=argtypes.count, required=True, help="steps in all")
    p_train.add_argument("--seed", type=argtypes.count0, default=0)
    from huauv_mj.training.train import HYPERPARAMETERS  # light: SB3 and torch load on training

    p_train.add_argument(
        "--gamma",
        type=float,
        default=None,
        help="the discount, in (0, 1) (default: "
        + ", ".join(f"{a} {h['gamma']:g}" for a, h in HYPERPARAMETERS.items())
        + ")",
    )
    p_train.add_argument(
        "--vec-env",
        choices=("batch", "dummy"),
        default="batch",
        help="batch: all environments in one mujoco.batch (default); dummy: SB3's DummyVecEnv",
    )
    p_train.add_argument("--action", default="rotors",
                         help="the action space: rotors (default), ctbr or residual")  # fmt: skip
    p_train.add_argument("--residual-law", default="robust",
                         help="the residual's classical law (default robust)")  # fmt: skip
    p_train.add_argument("--out", required=True, help="its directory (rerun to resume)")
    p_train.add_argument("--quiet", action="store_true")
    p_train.set_defaults(func=commands.cmd_suite_train)

    p_render = sub.add_parser("render", help="an offscreen MP4 of a scenario (OSMesa)")
    p_render.add_argument("scenario", type=argtypes.scenario)
    p_render.add_argument(
        "--controller",
        type=argtypes.controller_list,
        default=["robust"],
        help="one name, or two comma-separated for side by side",
    )
    p_render.add_argument("--duration", type=argtypes.positive, default=None)
    p_render.add_argument("--width", type=int, default=640)
    p_render.add_argument("--height", type=int, default=360)
    p_render.add_argument("--fps", type=int, default=30)
    p_render.add_argument("--speed", type=argtypes.positive, default=1.0, help="x real time")
    p_render.add_argument("--gl", choices=("osmesa", "egl"), default=None, help="default osmesa")
    p_render.add_argument("--no-uncertainty", action="store_true", help="switch Lambda(t) off")
    _water(p_render)
    p_render.add_argument("--out", required=True, help="FILE.mp4")
    p_render.set_defaults(func=commands.cmd_render)

    p_clips = sub.add_parser("clips", help="render the committed clips (renders/) offscreen")
    p_clips.add_argument("--out", default="renders", help="their directory (default renders)")
    p_clips.add_argument("--only", default=None, help="comma-separated clip names (default all)")
    p_clips.add_argument("--gl", choices=("osmesa", "egl"), default=None, help="default osmesa")
    p_clips.set_defaults(func=commands.cmd_clips)

    p_view = sub.add_parser("view", help="a scenario live in the MuJoCo viewer (needs a display)")
    p_view.add_argument("scenario", type=argtypes.scenario)
    p_view.add_argument("--controller", type=argtypes.controller, default="robust")
    p_view.add_argument("--duration", type=argtypes.positive, default=None)
    p_view.add_argument("--speed", type=argtypes.positive, default=1.0, help="x real time")
    p_view.add_argument("--ui", action="store_true", help="show the viewer's side panels")
    p_view.add_argument("--no-uncertainty", action="store_true", help="switch Lambda(t) off")
    _water(p_view)
    p_view.set_defaults(func=commands.cmd_view)
    for p in _parsers(parser)[1:]:  # a usage error after parsing prints its command's usage
        p.set_defaults(_prog=p.prog)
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


def _parsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    """``parser`` and every subcommand's parser below it."""
    out = [parser]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                out += _parsers(sub)
    return out


def _glue_negative_values(parser: argparse.ArgumentParser, argv: list[str]) -> list[str]:
    """``--current -0.3,0`` as ``--current=-0.3,0``: argparse takes a value that starts with
    a minus sign and is not a plain number for an option, so every option that takes a value
    gets the next word glued on when that word starts with "-" and is no option itself."""
    takes, known = set(), set()
    for p in _parsers(parser):
        for action in p._actions:
            known.update(action.option_strings)
            if action.option_strings and action.nargs is None and action.const is None:
                takes.update(action.option_strings)
    out, i = [], 0
    while i < len(argv):
        word = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if word in takes and nxt and nxt.startswith("-") and nxt.split("=")[0] not in known:
            out.append(f"{word}={nxt}")
            i += 2
            continue
        out.append(word)
        i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    typed = list(sys.argv[1:] if argv is None else argv)
    _preselect_gl(typed)
    parser = build_parser()
    args = parser.parse_args(_glue_negative_values(parser, typed))
    args.argv = typed  # as typed, for run records
    try:
        return int(args.func(args))
    except ParameterError as exc:  # bad input found after parsing: a usage error
        usage = next((p for p in _parsers(parser) if p.prog == getattr(args, "_prog", "")), parser)
        usage.print_usage(sys.stderr)
        print(f"huauv: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("huauv: interrupted; no partial results were written", file=sys.stderr)
        return 130
    except (RuntimeError, OSError) as exc:  # includes RenderError
        print(f"huauv: error: {exc}", file=sys.stderr)
        return 1
