"""Where a batch campaign's wall goes: thread-seconds by category (``huauv bench --profile``).

A machine of ``lanes`` cores offers ``lanes x wall`` thread-seconds. A :class:`Profile`
counts each category's seconds on the thread that spent them: the main thread's serial work
(model compiles, metrics, records and I/O) and each batch thread's stepping
(:mod:`huauv_mj.sim.batch_parts`: physics, control updates, reference tables, row checks).
What no thread spends is idle: while the main thread works alone, ``lanes - 1`` cores idle;
while the batch's threads run, a thread that finished early idles until the last one does. The rest,
``lanes x wall`` minus all of these, is what no clock saw (``other``): the accounting
holds where it is small.
"""

from __future__ import annotations

import threading
import time
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext

__all__ = ["CATEGORIES", "Profile", "timed"]

CATEGORIES = {
    "compile": "the vehicles' set-up, model compiles and mujoco.batch's set_models (also the "
    "contact gate's)",
    "physics": "mujoco.batch's steps (the CPU time of the batch's threads), less the "
    "control updates run inside them",
    "control": "the control updates: compiled ones inside the steps (timed by the rate "
    "divider), the others one call per law and period between them",
    "waiting": "a batch thread's step call waiting, not computing: for Python's lock as it "
    "returns, or for a core another thread holds (its wall less its CPU time)",
    "references": "the reference tables and update times, tabulated ahead in Python",
    "checks": "the log rows taken and checked for divergence, per vehicle",
    "logs": "each run's log assembled from its rows",
    "metrics": "each run's metrics and record, from its log",
    "records": "the records written (JSON lines, fsync) and the summary read and written",
    "idle_serial": "cores with nothing to run beside the main thread's serial work",
    "idle_threads": "a batch thread done before the others, and cores beyond the threads",
}


class Profile:
    """Seconds per category, summed over threads, and the batch phases' lane accounting."""

    def __init__(self, lanes: int) -> None:
        if lanes < 1:
            raise ValueError(f"a profile needs lanes >= 1, got {lanes!r}")
        self.lanes = lanes
        self.seconds: dict[str, float] = defaultdict(float)
        self._lock = threading.Lock()
        self._start = time.perf_counter()
        self.parallel = 0.0  # the batch phases' wall
        self.busy = 0.0  # the batch threads' own walls, summed

    def add(self, category: str, seconds: float) -> None:
        if category not in CATEGORIES:
            raise ValueError(f"unknown profile category {category!r}")
        with self._lock:
            self.seconds[category] += seconds

    @contextmanager
    def timed(self, category: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self.add(category, time.perf_counter() - start)

    def threads(self, wall: float, busy: list[float]) -> None:
        """A batch phase of ``wall`` seconds whose threads ran ``busy`` seconds each."""
        with self._lock:
            self.parallel += wall
            self.busy += sum(busy)
            self.seconds["idle_threads"] += sum(max(0.0, wall - b) for b in busy)
            self.seconds["idle_threads"] += (self.lanes - len(busy)) * wall

    def report(self) -> dict:
        """The wall, each category's thread-seconds and share of ``lanes x wall``, and the
        share no clock saw (``other``)."""
        wall = time.perf_counter() - self._start
        seconds = {k: self.seconds.get(k, 0.0) for k in CATEGORIES}
        serial = wall - self.parallel  # the main thread alone: the other lanes idle
        seconds["idle_serial"] += (self.lanes - 1) * max(0.0, serial)
        budget = self.lanes * wall
        other = budget - sum(seconds.values())
        return {
            "wall_s": wall,
            "lanes": self.lanes,
            "seconds": seconds,
            "shares": {k: v / budget for k, v in seconds.items()},
            "other_share": other / budget,
        }


def timed(profile: Profile | None, category: str):
    """``profile.timed(category)``, or nothing without a profile."""
    return profile.timed(category) if profile is not None else nullcontext()
