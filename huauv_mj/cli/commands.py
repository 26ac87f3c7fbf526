"""The ``huauv`` subcommands: each takes the parsed arguments and returns an exit status."""

from __future__ import annotations

import argparse
import signal
from pathlib import Path

from huauv_mj.cli.args import CONTROLLER_NAMES, water_of
from huauv_mj.core.errors import ParameterError

__all__ = ["cmd_fluid_check", "cmd_list", "cmd_mission", "cmd_render", "cmd_run",
           "cmd_suite_bench", "cmd_suite_list", "cmd_sweep"]  # fmt: skip


def cmd_list(_args: argparse.Namespace) -> int:
    from huauv_mj.experiments.scenarios import SCENARIOS

    print("scenarios:")
    for name, sc in SCENARIOS.items():
        print(f"  {name:<18} {sc.description}")
    print("controllers:")
    for name in CONTROLLER_NAMES:
        print(f"  {name}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from huauv_mj.experiments import metrics
    from huauv_mj.experiments import runs as experiments
    from huauv_mj.sim.simulation import request_stop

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
        water=water_of(args),
        vehicle=args.vehicle,
    )
    print(metrics.to_markdown(result.metrics), end="")
    if result.path is not None:
        print(f"log: {result.path}")
    return 0


def cmd_mission(args: argparse.Namespace) -> int:
    from huauv_mj.experiments import metrics
    from huauv_mj.experiments import runs as experiments

    table = experiments.mission(
        args.controllers,
        duration=args.duration,
        out=args.out,
        seed=args.seed,
        uncertainty=not args.no_uncertainty,
        smooth=args.smooth,
        progress=not args.quiet,
        jobs=args.jobs,
        water=water_of(args),
        vehicle=args.vehicle,
    )
    print(metrics.to_markdown(table), end="")
    print(f"results: {args.out}/ (mission_*.npz, figure8_*.npz, metrics.csv, metrics.md, *.png)")
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    from huauv_mj.pictures import render

    settings = render.RenderSettings(args.width, args.height, args.fps, args.speed)
    render.select_backend(args.gl)  # before MuJoCo's GL is touched; fails fast if missing
    from huauv_mj.experiments.runs import check_writable

    out = Path(args.out)
    check_writable(out.parent)
    path = render.render(
        args.scenario,
        args.controller,
        out,
        duration=args.duration,
        settings=settings,
        backend=args.gl,
        uncertainty=not args.no_uncertainty,
        water=water_of(args),
        vehicle=args.vehicle,
    )
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    return 0


def cmd_clips(args: argparse.Namespace) -> int:
    from huauv_mj.experiments.runs import check_writable
    from huauv_mj.pictures import clips, render

    chosen = clips.select(args.only)  # a usage error before anything is set up
    render.select_backend(args.gl)
    check_writable(args.out)
    for path in clips.render_clips(args.out, chosen):
        print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB) and {path.with_suffix('.png')}")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    from huauv_mj.experiments import metrics
    from huauv_mj.pictures import viewer

    result = viewer.view(
        args.scenario,
        args.controller,
        duration=args.duration,
        speed=args.speed,
        water=water_of(args),
        vehicle=args.vehicle,
        uncertainty=not args.no_uncertainty,
        show_ui=args.ui,
    )
    t = float(result.log["t"][-1])
    how = "closed by the user" if result.closed_by_user else "ran to the end"
    name = f"{args.scenario} | {args.controller}"
    print(f"{name}: {t:.2f} s simulated in {result.wall_s:.2f} s ({how})")
    print(metrics.to_markdown(result.metrics), end="")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from huauv_mj.experiments import campaign, sweep

    spreads = campaign.parse_spreads(args.spread)
    out = Path(args.out)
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


def cmd_seas(args: argparse.Namespace) -> int:
    import time

    from huauv_mj.experiments import seas
    from huauv_mj.experiments.runs import check_writable

    args.out = args.out or ("results/seas_map" if args.map else "results/seas")
    check_writable(args.out)
    start = time.perf_counter()
    names = args.controllers or seas.CONTROLLERS
    if args.map:
        heights = tuple(args.heights or seas.MAP_HEIGHTS)
        if 0.0 in heights:
            raise ParameterError("--map needs heights > 0 (a calm sea has no steepness)")
        records = seas.run(names, args.draws, args.seed, heights, args.immersion,
                           steepness=seas.MAP_STEEPNESS, progress=not args.quiet)  # fmt: skip
        seas.write_map(records, args.out)
        files = "seas_map.csv, seas_map.png, records.json"
    else:
        heights = tuple(args.heights or seas.HEIGHTS)
        records = seas.run(names, args.draws, args.seed, heights, args.immersion,
                           progress=not args.quiet)  # fmt: skip
        seas.write(records, args.out)
        print((Path(args.out) / "seas.md").read_text(), end="")
        files = "seas.md, seas.csv, seas.png, records.json"
    n = len(records)
    print(f"{n} runs in {time.perf_counter() - start:.0f} s; {args.out}/ ({files})")
    return 0


def cmd_claims(args: argparse.Namespace) -> int:
    import json
    import time

    from huauv_mj.core.files import atomic_write
    from huauv_mj.experiments import claims, claims_report
    from huauv_mj.experiments.runs import check_writable
    from huauv_mj.experiments.sweep import json_ready

    names = claims.parse_claims(args.claims)
    spreads = claims.parse_reference_spreads(args.spread)
    out = check_writable(args.out)
    began = time.perf_counter()
    records = claims.run(names, args.draws, args.seed, spreads, progress=not args.quiet)
    wall = time.perf_counter() - began
    rows = claims_report.summarise(records, names)
    spread_text = ", ".join(f"{k} {v:.4g}" for k, v in spreads.items())
    header = (f"`huauv claims --draws {args.draws} --seed {args.seed}` (spreads: {spread_text}): "
              f"{len(records)} runs in {wall:.0f} s")  # fmt: skip
    md = claims_report.to_markdown(rows, header)
    lines = "".join(json.dumps(json_ready(r)) + "\n" for r in records)
    atomic_write(out / "claims.jsonl", lambda f: f.write(lines.encode()))
    atomic_write(out / "claims.csv", lambda f: f.write(claims_report.to_csv(rows).encode()))
    atomic_write(out / "claims.md", lambda f: f.write(md.encode()))
    print(md, end="")
    print(f"results: {out}/ (claims.csv, claims.md, claims.jsonl)")
    return 0


def cmd_suite_list(_args: argparse.Namespace) -> int:
    from huauv_mj.suite import SUITE, huauv

    print("tasks (domain huauv; load with huauv_mj.suite.load(name)):")
    for name in SUITE:
        print(f"  {name:<12} time limit {huauv.TIME_LIMITS[name]:g} s")
    return 0


def cmd_suite_bench(args: argparse.Namespace) -> int:
    from huauv_mj.suite import SUITE, score
    from huauv_mj.training import baselines

    tasks = args.tasks or list(SUITE)
    if args.policy and not args.tasks:  # a policy file is scored on the task it was made for
        tasks = [baselines.policy_task(args.policy) or tasks[0]]
    policies = lambda task: baselines.policies(task, extra=args.policy)  # noqa: E731
    print(score.table(tasks, args.episodes, policies=policies, progress=not args.quiet), end="")
    return 0


def cmd_suite_train(args: argparse.Namespace) -> int:
    import shlex

    from huauv_mj.training import train as learn

    command = "huauv " + " ".join(shlex.quote(a) for a in args.argv)
    policy = learn.train(args.task, args.algo, args.steps, args.seed, args.out,
                         progress=not args.quiet, command=command, gamma=args.gamma,
                         vec=args.vec_env, action=args.action,
                         residual_law=args.residual_law)  # fmt: skip
    print(f"policy: {policy} (curve.csv, run.json, checkpoints/ beside it)")
    return 0


def cmd_fluid_check(args: argparse.Namespace) -> int:
    import json

    from huauv_mj.experiments.fluid_check import CheckSettings, check_model

    settings = CheckSettings(
        geoms=args.geoms,
        open_meshes=args.open_meshes,
        rho_water=args.rho_water,
        contacts=args.contacts,
        settle=args.settle,
        energy=args.energy,
        samples=args.samples,
        timestep=args.timestep,
        accept_density=args.accept_density,
    )
    report = check_model(args.model, args.body, settings)
    print(
        json.dumps(report.as_dict(), indent=1) if args.json else report.table(),
        end="\n" if args.json else "",
    )
    return 0 if report.ok else 1
