"""One progress bar for every long command: tqdm on stderr, shown after 2 s, off with
``--quiet`` (``enabled=False``) and when stderr is not a terminal."""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["bar"]


def bar(total: int, desc: str, enabled: bool = True, unit: str = "run") -> Any:
    """A tqdm bar of ``total`` ``unit``s labelled ``desc`` (a no-op one when disabled or not
    on a terminal): ``update(n)``, ``close()``, and a context manager."""
    from tqdm import tqdm

    live = enabled and sys.stderr.isatty()
    return tqdm(total=total, desc=desc, unit=unit, delay=2.0, file=sys.stderr,
                disable=not live, leave=False)  # fmt: skip
