"""Step-response and tracking metrics, as docs/paper-reading.md defines them, and their tables.

For a step of the altitude set point from ``y0`` to ``y1`` at ``t0`` (a segment ending at
``t_end``), with ``delta = y1 - y0``:

* **overshoot** (first peak): the peak of the first excursion beyond ``y1`` in the step's
  direction, from the first crossing of ``y1`` until the response comes back across it, in m
  and as % of ``|delta|``; 0 if the response never passes ``y1`` before it settles (a
  crossing after settling, such as a disturbance's ripple or an overshoot smaller than the
  band that comes after the band is entered for good, is not counted: the floor is 2 %);
* **excursion**: the worst ``|y - y1|`` after the response first enters the 2 % band (NaN if
  it never does). It is at least about the band's half-width, since the entry itself counts;
  more means the response left the band again (a late dip, a limit cycle);
* **settling time**: from ``t0`` until the response last leaves the band ``|y - y1| <= 2 %
  |delta|`` (NaN if it is outside the band at the segment's end);
* **rise time**: from the first crossing of 10 % of the step to the first crossing of 90 %
  (NaN if 90 % is never reached);
* **RMSE** of the altitude error ``y - y_ref`` over the segment;
* **steady-state error**: the mean ``|y - y1|`` over the segment's last 10 %;
* **maximum tilt**: the largest angle between body z and world z, in degrees;
* **control effort**: the integral of ``sum_i |u_i|`` over the segment, in N s.

For a step that moves the set point in x or y too, from ``p0`` to ``p1`` (``D = p1 - p0``),
the same two definitions on the 3-D position ``p(t)``:

* **3-D settling**: from ``t0`` until ``|p - p1|`` last leaves the band ``2 % |D|``;
* **3-D overshoot**: the first peak of the progress ``(p - p0) . D / |D|`` beyond ``|D|``.

Crossings are interpolated linearly between samples. Tracking metrics (the figure 8) are the
RMSE and maximum of the 3-D position error.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from huauv_mj.experiments import tables

__all__ = ["Metrics", "step_3d", "step_metrics", "tracking_metrics", "to_csv", "to_markdown"]

BAND = 0.02


@dataclass(frozen=True)
class Metrics:
    """One row of ``metrics.csv``."""

    manoeuvre: str
    controller: str
    overshoot_m: float = math.nan
    overshoot_pct: float = math.nan
    excursion_m: float = math.nan
    settling_s: float = math.nan
    rise_s: float = math.nan
    rmse_m: float = math.nan
    steady_state_m: float = math.nan
    max_error_m: float = math.nan
    max_tilt_deg: float = math.nan
    effort_Ns: float = math.nan  # noqa: N815 - the unit is part of the column name
    start_s: float = math.nan
    step_m: float = math.nan
    settling_3d_s: float = math.nan
    overshoot_3d_m: float = math.nan


def _first_crossing(t: np.ndarray, x: np.ndarray, level: float) -> float:
    """First time the rising signal ``x`` reaches ``level`` (linear interpolation)."""
    above = np.flatnonzero(x >= level)
    if above.size == 0:
        return math.nan
    k = int(above[0])
    if k == 0:
        return float(t[0])
    x0, x1 = x[k - 1], x[k]
    return float(t[k - 1] + (level - x0) / (x1 - x0) * (t[k] - t[k - 1]))


def tilt_deg(euler: np.ndarray) -> np.ndarray:
    """Angle between body z and world z for Z-Y-X angles: acos(cos(roll) cos(pitch))."""
    c = np.cos(euler[:, 0]) * np.cos(euler[:, 1])
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def _effort(t: np.ndarray, ctrl: np.ndarray | None) -> float:
    if ctrl is None or len(t) < 2:
        return math.nan
    dt = np.diff(t, append=t[-1] + (t[-1] - t[-2]))
    return float(np.sum(np.abs(ctrl).sum(axis=1) * dt))


def _settling(t: np.ndarray, err: np.ndarray, band: float, t0: float) -> float:
    """Time from ``t0`` until ``err`` last leaves ``[0, band]``; NaN if outside at the end."""
    outside = np.flatnonzero(err > band)
    if outside.size == 0:
        return 0.0
    if outside[-1] == len(t) - 1:
        return math.nan
    k = int(outside[-1])  # last sample outside; interpolate the band crossing after it
    e0, e1 = err[k], err[k + 1]
    frac = (e0 - band) / (e0 - e1) if e0 != e1 else 0.0
    return float(t[k] + frac * (t[k + 1] - t[k]) - t0)


def _first_peak(t: np.ndarray, progress: np.ndarray, size: float, settled_at: float) -> float:
    """Peak of the first excursion of ``progress`` beyond ``size`` that starts before
    ``settled_at``; 0 if there is none."""
    above = progress > size
    if not above.any():
        return 0.0
    k = int(np.argmax(above))
    if t[k] > settled_at:
        return 0.0
    back = np.flatnonzero(~above[k:])
    end = k + int(back[0]) if back.size else len(t)
    return float(np.max(progress[k:end]) - size)


def _excursion(err: np.ndarray, band: float) -> float:
    """Worst ``err`` from the first sample inside ``[0, band]`` on; NaN if never inside."""
    inside = np.flatnonzero(err <= band)
    return float(np.max(err[int(inside[0]) :])) if inside.size else math.nan


def step_metrics(
    t: np.ndarray,
    y: np.ndarray,
    t0: float,
    y0: float,
    y1: float,
    *,
    y_ref: np.ndarray | None = None,
    euler: np.ndarray | None = None,
    ctrl: np.ndarray | None = None,
    manoeuvre: str = "",
    controller: str = "",
) -> Metrics:
    """Metrics of the step response ``y(t)`` (samples from ``t0`` to the segment's end)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    delta = y1 - y0
    if delta == 0.0:
        raise ValueError(f"a step needs y1 != y0, got y0 = y1 = {y0}")
    sign = 1.0 if delta > 0 else -1.0
    size = abs(delta)
    progress = sign * (y - y0)  # rises from 0 towards size
    err = np.abs(y - y1)
    settling = _settling(t, err, BAND * size, t0)
    settled_at = t0 + settling if math.isfinite(settling) else math.inf
    over = _first_peak(t, progress, size, settled_at)
    rise = _first_crossing(t, progress, 0.9 * size) - _first_crossing(t, progress, 0.1 * size)
    ref = np.full_like(y, y1) if y_ref is None else np.asarray(y_ref, float)
    tail = t >= t[0] + 0.9 * (t[-1] - t[0])
    return Metrics(
        manoeuvre=manoeuvre,
        controller=controller,
        overshoot_m=over,
        overshoot_pct=100.0 * over / size,
        excursion_m=_excursion(err, BAND * size),
        settling_s=settling,
        rise_s=rise,
        rmse_m=float(np.sqrt(np.mean((y - ref) ** 2))),
        steady_state_m=float(np.mean(err[tail])),
        max_error_m=float(np.max(np.abs(y - ref))),
        max_tilt_deg=float(np.max(tilt_deg(euler))) if euler is not None else math.nan,
        effort_Ns=_effort(t, ctrl),
        start_s=t0,
        step_m=delta,
    )


def step_3d(
    t: np.ndarray, pos: np.ndarray, t0: float, p0: np.ndarray, p1: np.ndarray
) -> dict[str, float]:
    """3-D settling and overshoot of the response ``pos(t)`` (N x 3) to a step from ``p0``
    to ``p1``: the fields ``settling_3d_s`` and ``overshoot_3d_m`` of :class:`Metrics`."""
    t, pos = np.asarray(t, float), np.asarray(pos, float)
    d = np.asarray(p1, float) - np.asarray(p0, float)
    size = float(np.linalg.norm(d))
    if size == 0.0:
        raise ValueError(f"a step needs p1 != p0, got p0 = p1 = {tuple(p0)}")
    settling = _settling(t, np.linalg.norm(pos - p1, axis=1), BAND * size, t0)
    settled_at = t0 + settling if math.isfinite(settling) else math.inf
    progress = (pos - p0) @ (d / size)
    return {
        "settling_3d_s": settling,
        "overshoot_3d_m": _first_peak(t, progress, size, settled_at),
    }


def tracking_metrics(
    t: np.ndarray,
    pos: np.ndarray,
    ref: np.ndarray,
    *,
    euler: np.ndarray | None = None,
    ctrl: np.ndarray | None = None,
    manoeuvre: str = "",
    controller: str = "",
) -> Metrics:
    """RMSE and maximum of the 3-D tracking error ``|pos - ref|``."""
    e = np.linalg.norm(np.asarray(pos) - np.asarray(ref), axis=1)
    tail = t >= t[0] + 0.9 * (t[-1] - t[0])
    return Metrics(
        manoeuvre=manoeuvre,
        controller=controller,
        rmse_m=float(np.sqrt(np.mean(e**2))),
        steady_state_m=float(np.mean(e[tail])),
        max_error_m=float(np.max(e)),
        max_tilt_deg=float(np.max(tilt_deg(euler))) if euler is not None else math.nan,
        effort_Ns=_effort(np.asarray(t), ctrl),
        start_s=float(t[0]),
    )


COLUMNS = tuple(f.name for f in fields(Metrics))


def to_csv(rows: list[Metrics]) -> str:
    """``metrics.csv``: every field, floats to six significant digits."""
    cell = lambda v: f"{v:.6g}" if isinstance(v, float) else v  # noqa: E731
    return tables.to_csv((asdict(row) for row in rows), COLUMNS, cell)


_MD_COLUMNS = (
    ("manoeuvre", "manoeuvre", "{}"),
    ("controller", "controller", "{}"),
    ("overshoot_m", "overshoot [m]", "{:.3f}"),
    ("overshoot_pct", "overshoot [%]", "{:.1f}"),
    ("excursion_m", "excursion [m]", "{:.3f}"),
    ("settling_s", "settling 2% [s]", "{:.2f}"),
    ("rise_s", "rise 10-90% [s]", "{:.2f}"),
    ("rmse_m", "RMSE [m]", "{:.3f}"),
    ("steady_state_m", "steady-state [m]", "{:.4f}"),
    ("max_tilt_deg", "max tilt [deg]", "{:.1f}"),
    ("effort_Ns", "effort [N s]", "{:.0f}"),
    ("settling_3d_s", "3-D settling [s]", "{:.2f}"),
    ("overshoot_3d_m", "3-D overshoot [m]", "{:.3f}"),
)


def to_markdown(rows: list[Metrics]) -> str:
    """A Markdown table; NaN shows as a dash (not applicable or never reached)."""

    def cells(row: Metrics) -> list[str]:
        values = ((getattr(row, key), fmt) for key, _, fmt in _MD_COLUMNS)
        return ["-" if isinstance(v, float) and math.isnan(v) else f.format(v) for v, f in values]

    return tables.to_markdown([title for _, title, _ in _MD_COLUMNS], map(cells, rows))
