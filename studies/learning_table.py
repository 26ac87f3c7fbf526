"""The learning table: every committed baseline against the best classical controller.

For each ``baselines/TASK_LEARNER/run.json``: its action space, the budget (steps, wall
time), the learned policy's mean return over the evaluation seeds 0-4 (``eval_return_5``,
recorded at the end of training), its success rate on them (measured now), the second
training seed's return where ``seed1/run.json`` records one and, measured now on the same
seeds, the better of PID and robust backstepping, with the ratio. Tasks without a committed
policy are listed as untrained.

Makes the table of docs/learning.md, "Trained baselines" (its generated ``learning`` block,
which ``scripts/docs.py --learning`` writes).

Run: ``.venv/bin/python studies/learning_table.py [TASK ...]`` (the rows of those tasks only).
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


def main(tasks: list[str]) -> None:
    print("| task | learner | action space | budget: steps, wall | return, seeds 0-4 | success "
          "| second seed's return (success) | best classical | ratio |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for task in tasks or SUITE:
        name, best = classical(task)
        learners = baselines.committed(task)
        if not learners:
            print(f"| {task} | not trained | - | - | - | - | - | {name} {best:.1f} | - |")
        for learner in learners:
            folder = baselines.BASELINES / f"{task}_{learner}"
            run = json.loads((folder / "run.json").read_text())
            ours, minutes = run["eval_return_5"], run["wall_s"] / 60
            budget = f"{run['steps']:,} steps, {minutes:.0f} min"
            factory = baselines.from_file(folder / "policy.zip", task)
            success = np.mean([score.episode(task, factory, s)[1] for s in SEEDS])
            second = folder / "seed1" / "run.json"
            other = "-"
            if second.exists():
                again = baselines.from_file(second.parent / "policy.zip", task)
                won = np.mean([score.episode(task, again, s)[1] for s in SEEDS])
                other = f"{json.loads(second.read_text())['eval_return_5']:.1f} ({won:.0%})"
            print(f"| {task} | {learner} | {run.get('action', 'rotors')} | {budget} | {ours:.1f} "
                  f"| {success:.0%} | {other} | {name} {best:.1f} | {ours / best:.0%} |",
                  flush=True)  # fmt: skip


if __name__ == "__main__":
    unknown = [t for t in sys.argv[1:] if t not in SUITE]
    if unknown:
        print(
            f"learning_table.py: unknown task {unknown[0]!r}; tasks: {', '.join(SUITE)}",
            file=sys.stderr,
        )
        sys.exit(2)
    main(sys.argv[1:])
