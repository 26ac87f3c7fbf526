"""Wall time of the main job: the figure 8 and the 3000 s mission for every controller.

Usage: .venv/bin/python scripts/bench_mission.py [--duration S] [--jobs N]
A benchmark script, not a test: it prints figures and asserts nothing. It also times one
controller's mission alone, to give the real-time factor of a single process.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

from huauv_mj.experiments import runs
from huauv_mj.physics import native


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3000.0)
    parser.add_argument("--jobs", type=int, default=None)
    args = parser.parse_args()
    print(f"cores: {os.cpu_count()}, compiled control loop: {native.available()}")
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        runs.run("mission", "robust", duration=args.duration, log_rate=20.0)
        alone = time.perf_counter() - t
        print(
            f"one mission alone (robust): {alone:6.1f} s wall, real-time factor "
            f"{args.duration / alone:5.0f}, {alone / (args.duration * 1000) * 1e6:5.2f} us/step"
        )
        t0, c0 = time.perf_counter(), os.times()
        runs.mission(duration=args.duration, out=out, progress=False, jobs=args.jobs)
        wall = time.perf_counter() - t0
        c1 = os.times()
        cpu = (c1.children_user + c1.children_system) - (c0.children_user + c0.children_system)
        print(
            f"main job (figure 8 + mission, 3 controllers): {wall:6.1f} s wall, "
            f"{cpu:6.1f} s CPU in the workers; real-time factor "
            f"{3 * (args.duration + 80) / wall:5.0f} (simulated seconds per wall second, all)"
        )


if __name__ == "__main__":
    main()
