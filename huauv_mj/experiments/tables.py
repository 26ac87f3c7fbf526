"""Tables and statistics, for every results file: percentiles, Wilson intervals, CSV and
Markdown.

The mission's ``metrics.csv``/``metrics.md`` (:mod:`~huauv_mj.experiments.metrics`), the
campaign's ``summary.csv``/``summary.md`` (:mod:`~huauv_mj.experiments.sweep`) and the
claims' ``claims.csv``/``claims.md`` (:mod:`~huauv_mj.experiments.claims_report`) are all
written by these functions; each module says only its columns and how a cell reads.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np

__all__ = ["Z95", "percentile", "to_csv", "to_markdown", "wilson"]

Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval for ``k`` successes in ``n`` trials.

    p = k/n; centre (k + z^2/2) / (n + z^2); half-width
    z sqrt(n) / (n + z^2) sqrt(p (1 - p) + z^2 / (4 n)) (Wilson, JASA 22:209, 1927).
    """
    if n <= 0 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n and n >= 1, got k={k}, n={n}")
    p = k / n
    centre = (k + z * z / 2) / (n + z * z)
    half = z * math.sqrt(n) / (n + z * z) * math.sqrt(p * (1 - p) + z * z / (4 * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def percentile(values: Sequence[float] | np.ndarray, q: float) -> float:
    """numpy's linear percentile, where +inf (a diverged or unsettled run) counts as larger
    than any value: inf if the interpolation reaches an inf; NaN for no values."""
    s = np.sort(np.asarray(values, dtype=float))
    if not s.size:
        return math.nan
    pos = q / 100.0 * (len(s) - 1)
    lo, hi = math.floor(pos), math.ceil(pos)
    if math.isinf(s[hi]) and (hi != lo or math.isinf(s[lo])):
        return math.inf
    return float(np.percentile(s, q, method="linear"))


def to_csv(
    rows: Iterable[Mapping[str, object]], columns: Sequence[str], cell: Callable[[object], str]
) -> str:
    """A CSV text: a header of ``columns``, then each row's values as ``cell`` writes them
    (a missing value is NaN)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: cell(row.get(k, math.nan)) for k in columns})
    return buf.getvalue()


def to_markdown(titles: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """A Markdown table of ``titles`` and rows of cells already written."""
    lines = ["| " + " | ".join(titles) + " |", "|" + "---|" * len(titles)]
    lines += ["| " + " | ".join(cells) + " |" for cells in rows]
    return "\n".join(lines) + "\n"
