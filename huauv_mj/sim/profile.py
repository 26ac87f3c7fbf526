"""Where a batch campaign's wall goes: thread-seconds by category (``huauv bench --profile``).

A machine of ``lanes`` cores offers ``lanes x wall`` thread-seconds. A :class:`Profile`
counts each category's CPU seconds on the thread that spent them (``time.thread_time``):
the main thread's serial work (model compiles, metrics, records and I/O) and each batch
thread's stepping (:mod:`huauv_mj.sim.batch_parts`: physics, control updates, reference
tables, row checks). The rest of the machine is not computing: ``idle_serial`` while the
main thread works alone (``lanes - 1`` cores), and ``idle_threads`` the remainder while the
batch runs (a thread done before the others, a thread waiting for Python's lock or for
I/O). What the process computed outside every clock is ``other``: the accounting holds
where it is small. The categories, the idle and ``other`` sum to ``lanes x wall``.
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
    "references": "the reference tables and update times, tabulated ahead in Python",
    "checks": "the log rows taken and checked for divergence, per vehicle",
    "logs": "each run's log assembled from its rows",
    "metrics": "each run's metrics and record, from its log",
    "records": "the records written (JSON lines, fsync) and the summary read and written",
    "idle_serial": "cores with nothing to run beside the main thread's serial work",
    "idle_threads": "cores not computing while the batch runs: a thread done before the "
    "others, or waiting for Python's lock or for I/O",
}


class Profile:
    """CPU seconds per category, summed over threads, and the batch phases' walls."""

    def __init__(self, lanes: int) -> None:
        if lanes < 1:
            raise ValueError(f"a profile needs lanes >= 1, got {lanes!r}")
        self.lanes = lanes
        self.seconds: dict[str, float] = defaultdict(float)
        self._lock = threading.Lock()
        self._start = time.perf_counter()
        self._cpu = time.process_time()
        self.parallel = 0.0  # the batch phases' wall

    def add(self, category: str, seconds: float) -> None:
        if category not in CATEGORIES or category.startswith("idle"):
            raise ValueError(f"unknown profile category {category!r}")
        with self._lock:
            self.seconds[category] += seconds

    @contextmanager
    def timed(self, category: str) -> Iterator[None]:
        """The ``with`` block's CPU time on this thread, as ``category``."""
        start = time.thread_time()
        try:
            yield
        finally:
            self.add(category, time.thread_time() - start)

    def threads(self, wall: float) -> None:
        """A batch phase of ``wall`` seconds (its threads' clocks are their own)."""
        with self._lock:
            self.parallel += wall

    def report(self) -> dict:
        """The wall, each category's thread-seconds and share of ``lanes x wall`` (the
        computing ones, the idle ones), and the share of the process's CPU no clock saw
        (``other``)."""
        wall = time.perf_counter() - self._start
        computed = time.process_time() - self._cpu  # every thread of the process
        seconds = {k: self.seconds.get(k, 0.0) for k in CATEGORIES}
        budget = self.lanes * wall
        seconds["idle_serial"] = (self.lanes - 1) * max(0.0, wall - self.parallel)
        seconds["idle_threads"] = max(0.0, budget - computed - seconds["idle_serial"])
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
