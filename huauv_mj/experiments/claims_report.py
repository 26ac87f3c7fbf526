"""The claims campaign's statistics and tables (``claims.csv``, ``claims.md``).

Per claim, manoeuvre and controller: the median and 90th percentile of the settling time,
the first-peak overshoot and the RMSE over the draws (a run that diverges or never settles
counts as +inf, so a percentile may be inf). Per challenger (robust backstepping and its
anti-windup extension): the fraction of draws in which it beats PID, plain backstepping and
both on the claim's metric (:data:`~huauv_mj.experiments.claims.RESOLUTION` decides ties), with a
Wilson 95 % interval:

    p = (k + z^2/2) / (n + z^2) +- z sqrt(n) / (n + z^2) sqrt(p_hat (1 - p_hat) + z^2 / (4 n))

with ``p_hat = k / n`` and z = 1.96 (Wilson 1927; Agresti and Coull 1998).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from huauv_mj.experiments import scenarios, tables
from huauv_mj.experiments.claims import CHALLENGERS, CLAIMS, CONTROLLERS, OPPONENTS, RESOLUTION

__all__ = ["COLUMNS", "summarise", "to_csv", "to_markdown", "verdicts"]

STATS = (("settling", "settling_s"), ("overshoot", "overshoot_m"), ("rmse", "rmse_m"))
RIVALS = (*OPPONENTS, "both")
COLUMNS = (
    "claim", "manoeuvre", "controller", "draws", "failed",
    *(f"{s}_{q}" for s, _ in STATS for q in ("p50", "p90")),
    *(f"{w}_{r}{x}" for r in RIVALS for w, x in (("beats", ""), ("beats", "_lo"),
                                                  ("beats", "_hi"), ("ties", ""))),
)  # fmt: skip


def _value(rec: dict, metric: str) -> float:
    """The record's metric; +inf where the run failed or the metric is NaN (never settled)."""
    m = rec.get("metrics") if rec.get("outcome") == "completed" else None
    v = None if m is None else m.get(metric)
    return math.inf if v is None or not math.isfinite(v) else float(v)


def summarise(records: Sequence[dict], claims: Sequence[str]) -> list[dict]:
    """One row per claim x manoeuvre x controller (see the module docstring)."""
    by = {(r["sample"], r["manoeuvre"], r["controller"]): r for r in records}
    draws = sorted({r["sample"] for r in records})
    rows = []
    for name in claims:
        claim = CLAIMS[name]
        for man in claim.manoeuvres:
            values = {(c, m): np.array([_value(by[(i, man, c)], m) for i in draws])
                      for c in CONTROLLERS for _, m in STATS}  # fmt: skip
            for c in CONTROLLERS:
                failed = sum(not by[(i, man, c)]["success"] for i in draws)
                row: dict = {"claim": name, "manoeuvre": man, "controller": c,
                             "draws": len(draws), "failed": failed}  # fmt: skip
                steps = bool(scenarios.get(man).segments)  # the figure 8 has no step metrics
                for stat, metric in STATS:
                    v = values[(c, metric)]
                    for q in (50, 90):
                        relevant = steps or metric == "rmse_m"
                        row[f"{stat}_p{q}"] = tables.percentile(v, q) if relevant else math.nan
                if c in CHALLENGERS:
                    row.update(_beats(values, c, claim.metric))
                rows.append(row)
    return rows


def _beats(values: dict, challenger: str, metric: str) -> dict:
    """Paired wins and ties of ``challenger`` against each opponent and against both."""
    res, mine = RESOLUTION[metric], values[(challenger, metric)]
    out, wins, ties = {}, {}, {}
    for rival in OPPONENTS:
        theirs = values[(rival, metric)]
        both_inf = np.isinf(mine) & np.isinf(theirs)
        with np.errstate(invalid="ignore"):
            diff = np.where(both_inf, 0.0, theirs - mine)
        wins[rival], ties[rival] = diff > res, np.abs(diff) <= res
    wins["both"] = np.logical_and.reduce([wins[r] for r in OPPONENTS])
    ties["both"] = np.logical_and.reduce([wins[r] | ties[r] for r in OPPONENTS]) & ~wins["both"]
    n = len(mine)
    for rival in RIVALS:
        k = int(wins[rival].sum())
        lo, hi = tables.wilson(k, n)
        out |= {f"beats_{rival}": k / n, f"beats_{rival}_lo": lo, f"beats_{rival}_hi": hi,
                f"ties_{rival}": float(ties[rival].mean())}  # fmt: skip
    return out


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else ("inf" if math.isinf(v) else f"{v:.6g}")
    return str(v)


def to_csv(rows: Sequence[dict]) -> str:
    return tables.to_csv(rows, COLUMNS, _fmt)


def _cell(v: float, fmt: str) -> str:
    return "-" if math.isnan(v) else ("never" if math.isinf(v) else fmt.format(v))


def _pct(row: dict, rival: str) -> str:
    """``"62 % [52, 71]"``: the fraction of draws won and its Wilson interval."""
    k = f"beats_{rival}"
    return f"{100 * row[k]:.0f} % [{100 * row[k + '_lo']:.0f}, {100 * row[k + '_hi']:.0f}]"


def verdicts(rows: Sequence[dict]) -> list[str]:
    """One line per claim x manoeuvre x challenger: "holds in X % of draws [CI]"."""
    lines = []
    for row in rows:
        if row["controller"] not in CHALLENGERS:
            continue
        claim = CLAIMS[row["claim"]]
        ties = ", ".join(f"{100 * row[f'ties_{r}']:.0f} %" for r in RIVALS)
        lines.append(
            f"- **{row['claim']}, {row['manoeuvre']}, {row['controller']}** ({claim.metric}): "
            f"beats PID in {_pct(row, 'pid')}, backstepping in {_pct(row, 'backstepping')}, "
            f"both in {_pct(row, 'both')} of {row['draws']} draws (ties {ties})"
        )
    return lines


def to_markdown(rows: Sequence[dict], header: str = "") -> str:
    """The table (p50 / p90 of each metric; wins with their 95 % interval) and verdicts."""
    titles = ("claim", "manoeuvre", "controller", "failed", "settling p50/p90 [s]",
              "overshoot p50/p90 [m]", "RMSE p50/p90 [m]", "beats PID", "beats backstepping",
              "beats both")  # fmt: skip

    def cells(r: dict) -> list[str]:
        def pair(s: str, f: str) -> str:
            return f"{_cell(r[s + '_p50'], f)} / {_cell(r[s + '_p90'], f)}"

        wins = [_pct(r, x) if r["controller"] in CHALLENGERS else "" for x in RIVALS]
        return [r["claim"], r["manoeuvre"], r["controller"], str(r["failed"]),
                pair("settling", "{:.2f}"), pair("overshoot", "{:.3f}"),
                pair("rmse", "{:.3f}"), *wins]  # fmt: skip

    table = tables.to_markdown(titles, map(cells, rows))
    return "\n".join(([header, ""] if header else []) + [table, *verdicts(rows)]) + "\n"
