"""The learning curve of a ``huauv suite train`` run: its Monitor files merged, and the plot."""

from __future__ import annotations

import csv
from pathlib import Path

from huauv_mj.core.files import atomic_write

__all__ = ["episodes", "plot", "write"]


def episodes(monitor: Path, end: int) -> list[dict]:
    """The Monitor files' episodes: per training run (a resume starts another), merged in
    time order, with cumulative timesteps and wall time."""
    runs: dict[int, list[dict]] = {}
    for f in monitor.glob("from*_env*.monitor.csv"):
        start = int(f.name[4:14])
        lines = f.read_text().splitlines()[1:]  # the first line is Monitor's JSON header
        runs.setdefault(start, []).extend(csv.DictReader(lines))
    out, wall = [], 0.0
    starts = sorted(runs)
    for k, start in enumerate(starts):
        # a run's episodes past the checkpoint the next run resumed from were thrown away
        # (and so were those past the final step count ``end``)
        stop = starts[k + 1] if k + 1 < len(starts) else end
        rows = sorted(runs[start], key=lambda r: float(r["t"]))
        steps, base = start, wall
        for r in rows:
            if steps + int(r["l"]) > stop:
                break
            steps += int(r["l"])
            wall = base + float(r["t"])
            out.append({"timesteps": steps, "return": float(r["r"]), "length": int(r["l"]),
                        "wall_s": wall})  # fmt: skip
    return out


def plot(curve: list[dict], out: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 3.2), dpi=100)
    if curve:
        x = np.array([r["timesteps"] for r in curve])
        y = np.array([r["return"] for r in curve])
        ax.plot(x, y, ".", ms=2, alpha=0.3, color="tab:blue", label="training episode")
        k = min(50, len(y))
        mean = np.convolve(y, np.ones(k) / k, mode="valid")
        ax.plot(x[k - 1 :], mean, color="tab:blue", label=f"mean of {k}")
        ax.legend(loc="upper left", fontsize=8)
    ax.set(xlabel="timesteps", ylabel="episode return", title=title)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    atomic_write(out, lambda f: fig.savefig(f, format="png"))
    plt.close(fig)


def write(curve: list[dict], out: Path, title: str) -> None:
    """``out/curve.csv`` (timesteps, return, length, wall_s) and ``out/curve.png``."""
    buf = ["timesteps,return,length,wall_s"] + [
        f"{r['timesteps']},{r['return']:.6g},{r['length']},{r['wall_s']:.3f}" for r in curve
    ]
    atomic_write(out / "curve.csv", lambda f: f.write(("\n".join(buf) + "\n").encode()))
    plot(curve, out / "curve.png", title)
