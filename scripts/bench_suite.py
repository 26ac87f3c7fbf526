"""Environment steps per second of every huauv task against dm_control's cartpole/swingup.

Usage: .venv/bin/python scripts/bench_suite.py [--steps N]
Random actions, resets not timed, both measured in this run. Prints figures; asserts nothing.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "osmesa")

from huauv_mj import suite  # noqa: E402
from huauv_mj.suite import score  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    n = parser.parse_args().steps
    reference = score.cartpole_steps_per_second(n)
    print(f"dm_control cartpole/swingup  {reference:7.0f} steps/s")
    for task in suite.SUITE:
        env = suite.load(task, task_kwargs={"random": 0})
        rate = score.steps_per_second(env, n)
        env.physics.free()
        print(f"huauv {task:<22} {rate:7.0f} steps/s  ({rate / reference:.2f} x cartpole)")


if __name__ == "__main__":
    main()
