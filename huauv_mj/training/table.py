"""The learning table of docs/learning.md: every committed baseline against the best
classical controller.

For each ``baselines/TASK_LEARNER/run.json``: its action space, the budget (steps, wall
time), the learned policy's mean return over the evaluation seeds 0-4 (``eval_return_5``,
recorded at the end of training), its success rate on them (measured now), the second
training seed's return where ``seed1/run.json`` records one and, measured now on the same
seeds, the better of PID and robust backstepping, with the ratio. Tasks without a committed
policy are listed as untrained. ``scripts/docs.py --learning`` writes it into the page;
``studies/learning_table.py`` prints it.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence

from huauv_mj.core.errors import ParameterError

__all__ = ["HEADER", "SEEDS", "classical", "learning_rows", "learning_table"]

SEEDS = range(5)
HEADER = (
    "| task | learner | action space | budget: steps, wall | return, seeds 0-4 | success "
    "| second seed's return (success) | best classical | ratio |\n"
    "|---|---|---|---|---|---|---|---|---|\n"
)


def classical(task: str) -> tuple[str, float]:
    """The better of PID and robust backstepping on ``task``: its name and its mean return
    over :data:`SEEDS`."""
    import numpy as np

    from huauv_mj.suite import score
    from huauv_mj.suite.policies import POLICIES

    scores = {n: np.mean([score.episode(task, POLICIES[n], s)[0] for s in SEEDS])
              for n in ("pid", "robust")}  # fmt: skip
    best = max(scores, key=scores.get)
    return best, float(scores[best])


def _success(task: str, factory: Callable) -> float:
    import numpy as np

    from huauv_mj.suite import score

    return float(np.mean([score.episode(task, factory, s)[1] for s in SEEDS]))


def learning_rows(task: str) -> list[str]:
    """The table's rows of ``task`` (one per committed learner, or one "not trained"), each
    a Markdown line with its newline."""
    from huauv_mj.training import baselines

    name, best = classical(task)
    learners = baselines.committed(task)
    if not learners:
        return [f"| {task} | not trained | - | - | - | - | - | {name} {best:.1f} | - |\n"]
    rows = []
    for learner in learners:
        folder = baselines.BASELINES / f"{task}_{learner}"
        run = json.loads((folder / "run.json").read_text())
        ours, minutes = run["eval_return_5"], run["wall_s"] / 60
        budget = f"{run['steps']:,} steps, {minutes:.0f} min"
        success = _success(task, baselines.from_file(folder / "policy.zip", task))
        second = folder / "seed1" / "run.json"
        other = "-"
        if second.exists():
            won = _success(task, baselines.from_file(second.parent / "policy.zip", task))
            other = f"{json.loads(second.read_text())['eval_return_5']:.1f} ({won:.0%})"
        rows.append(f"| {task} | {learner} | {run.get('action', 'rotors')} | {budget} | "
                    f"{ours:.1f} | {success:.0%} | {other} | {name} {best:.1f} | "
                    f"{ours / best:.0%} |\n")  # fmt: skip
    return rows


def learning_table(tasks: Sequence[str] | None = None) -> str:
    """The Markdown table (:data:`HEADER` and the rows of ``tasks``, every task of the suite
    by default; ParameterError naming an unknown task). It scores the classical controllers
    and the committed policies now: about a minute for every task."""
    from huauv_mj.suite import SUITE

    tasks = list(tasks or SUITE)
    unknown = [t for t in tasks if t not in SUITE]
    if unknown:
        raise ParameterError(f"unknown task {unknown[0]!r}; tasks: {', '.join(SUITE)}")
    return HEADER + "".join(row for task in tasks for row in learning_rows(task))
