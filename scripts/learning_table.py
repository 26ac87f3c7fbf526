"""The README's learning table: every committed baseline against the best classical controller.

For each ``baselines/TASK_ALGO/run.json``: the budget (steps, wall time, the command), the
learned policy's mean return over the evaluation seeds 0-4 (``eval_return_5``, recorded at
the end of training) and, measured now on the same seeds, the better of PID and robust
backstepping, with the ratio. Tasks without a committed policy are listed as untrained.
Run: ``.venv/bin/python scripts/learning_table.py``.
"""

from __future__ import annotations

import json
import os
import sys

os.environ.setdefault("MUJOCO_GL", "osmesa")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numpy as np  # noqa: E402

from huauv_mj.suite import SUITE, score
from huauv_mj.suite.policies import POLICIES  # noqa: E402
from huauv_mj.training import baselines

SEEDS = range(5)


def classical(task: str) -> tuple[str, float]:
    scores = {n: np.mean([score.episode(task, POLICIES[n], s)[0] for s in SEEDS])
              for n in ("pid", "robust")}  # fmt: skip
    best = max(scores, key=scores.get)
    return best, float(scores[best])


def main() -> None:
    print("| task | learner | budget: steps, wall | return, seeds 0-4 | best classical | ratio |")
    print("|---|---|---|---|---|---|")
    for task in SUITE:
        name, score = classical(task)
        runs = sorted(baselines.BASELINES.glob(f"{task}_*/run.json"))
        if not runs:
            print(f"| {task} | not trained | - | - | {name} {score:.1f} | - |")
        for path in runs:
            run = json.loads(path.read_text())
            ours, minutes = run["eval_return_5"], run["wall_s"] / 60
            budget = f"{run['steps']:,} steps, {minutes:.0f} min"
            print(f"| {task} | {run['algo']} | {budget} | {ours:.1f} | {name} {score:.1f} "
                  f"| {ours / score:.0%} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
