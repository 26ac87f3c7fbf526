"""The learning table: every committed baseline against the best classical controller.

Makes the table of docs/learning.md, "Trained baselines" (its generated ``learning`` block,
which ``scripts/docs.py --learning`` writes). The table itself is
:func:`huauv_mj.training.table.learning_table`: for each ``baselines/TASK_LEARNER/run.json``
its action space, budget, recorded return on the evaluation seeds 0-4, its success rate on
them and the better of PID and robust backstepping, both measured now (about a minute).

Run: ``.venv/bin/python studies/learning_table.py [TASK ...]`` (the rows of those tasks only).
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("MUJOCO_GL", "osmesa")  # before huauv_mj is imported (its OSMesa guard)
sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from huauv_mj.core.errors import ParameterError  # noqa: E402
from huauv_mj.training.table import learning_table  # noqa: E402


def main(tasks: list[str]) -> int:
    try:
        table = learning_table(tasks)
    except ParameterError as exc:
        print(f"learning_table.py: {exc}", file=sys.stderr)
        return 2
    print(table, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
