"""``huauv claims``: the paper's claims as distributions over seeded draws, not single runs.

docs/paper-reading.md lists the paper's claims; each is judged on the manoeuvres it speaks of, by
one metric of :mod:`huauv_mj.experiments.metrics` (:data:`CLAIMS`). Every *draw* changes what
a single run fixes by hand (:data:`SPREADS`, each ``--spread`` name):

* ``amplitude``: Lambda's amplitude times ``1 + s U(-1, 1)`` (default s = 0.2: U(0.8, 1.2));
* ``phase``: the phase of Lambda's sine, U(0, s) rad (default 2 pi);
* ``offset``: the start position plus s U(-1, 1) m on each axis (default 0.1 m);
* ``heading``: the start's yaw and the yaw set point, s U(-1, 1) rad (default pi).

Draw ``i`` of seed ``S`` comes from ``SeedSequence([S, i])`` alone, and every controller and
manoeuvre runs on the same draws, so each comparison is paired: robust backstepping *beats*
an opponent on a draw when its metric is lower by more than the metric's resolution
(:data:`RESOLUTION`; within it the draw is a tie; a run that diverges, or whose metric is
NaN because it never settled, counts as infinitely bad; a run that completed but missed the
campaign's success criteria keeps its metric and is counted as failed). Step metrics are
those of the nominal step: the start offset is an initial error, not a change of the step.
The plant is otherwise nominal: no sensor noise, delay or rotor faults
(``huauv sweep`` draws those). The runs go through :mod:`huauv_mj.experiments.campaign` on
``mujoco.batch`` (:class:`~huauv_mj.sim.batch.BatchSimulation`); the statistics and tables are
:mod:`huauv_mj.experiments.claims_report`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.experiments import campaign

__all__ = [
    "CHALLENGERS",
    "CLAIMS",
    "CONTROLLERS",
    "OPPONENTS",
    "RESOLUTION",
    "SPREADS",
    "Claim",
    "Draw",
    "draw",
    "jobs",
    "parse_claims",
    "parse_reference_spreads",
    "run",
]


@dataclass(frozen=True)
class Claim:
    """A claim of the paper: robust backstepping has the lower ``metric`` on ``manoeuvres``."""

    name: str
    text: str
    manoeuvres: tuple[str, ...]
    metric: str  # a field of huauv_mj.experiments.metrics.Metrics; lower is better


CLAIMS: dict[str, Claim] = {
    c.name: c
    for c in (
        Claim("tracking", "robust backstepping tracks the figure 8 under uncertainty (RMSE)",
              ("figure8",), "rmse_m"),
        Claim("overshoot", "leaving the water, robust backstepping overshoots less than PID "
              "(first peak)", ("water-to-air", "surface-to-air"), "overshoot_m"),
        Claim("settling", "robust backstepping settles faster (2 % band)",
              ("air-to-water", "water-to-air", "air-to-surface", "surface-to-water",
               "water-to-surface", "surface-to-air"), "settling_s"),
    )
}  # fmt: skip
CONTROLLERS = ("pid", "backstepping", "robust", "robust-aw")
CHALLENGERS = ("robust", "robust-aw")  # the paper's law, and its anti-windup extension
OPPONENTS = ("pid", "backstepping")
RESOLUTION = {"rmse_m": 1e-4, "overshoot_m": 1e-3, "settling_s": 0.01}  # m, m, s (a period)
SPREADS = {"amplitude": 0.2, "phase": 2.0 * math.pi, "offset": 0.1, "heading": math.pi}
CHUNK = 128  # runs per batch: bounds the logs held at once (about 2.5 MB a run)


def parse_claims(text: str | None) -> tuple[str, ...]:
    """``"tracking,settling"`` (None: all); an unknown name raises, listing the valid ones."""
    if text is None:
        return tuple(CLAIMS)
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    for name in names:
        if name not in CLAIMS:
            raise ParameterError(f"unknown claim {name!r}; valid names: {', '.join(CLAIMS)}")
    if not names:
        raise ParameterError(f"no claims given in {text!r}; valid names: {', '.join(CLAIMS)}")
    return names


def parse_reference_spreads(text: str | None) -> dict[str, float]:
    """``"amplitude=0.1,heading=0"`` over :data:`SPREADS`; unknown names, non-numbers and
    negative spreads raise, naming the value."""
    spreads = {**SPREADS, **campaign.spread_items(text, SPREADS, "spread")}
    if spreads["amplitude"] >= 1:
        raise ParameterError(
            f"spread amplitude={spreads['amplitude']} must be < 1 (the amplitude stays > 0)"
        )
    return spreads


@dataclass(frozen=True)
class Draw:
    index: int
    seed: int
    amplitude: float  # Lambda's amplitude [m/s^2, rad/s^2]
    phase: float  # rad
    offset: tuple[float, float, float]  # m
    heading: float  # rad


def draw(index: int, seed: int, spreads: dict[str, float]) -> Draw:
    """Draw ``index`` of the claims campaign seeded ``seed`` (independent of every other)."""
    draw_seed = int(np.random.SeedSequence([seed, index]).generate_state(1)[0])
    rng = np.random.default_rng(draw_seed)
    u = rng.uniform(-1.0, 1.0, 6)
    nominal = VehicleParams().uncertainty_amplitude
    return Draw(
        index,
        draw_seed,
        float(nominal * (1.0 + spreads["amplitude"] * u[0])),
        float(spreads["phase"] * 0.5 * (u[1] + 1.0)),
        tuple(float(spreads["offset"] * x) for x in u[2:5]),  # type: ignore[arg-type]
        float(spreads["heading"] * u[5]),
    )


def jobs(claims: Sequence[str], draws: int, seed: int, spreads: dict[str, float]) -> list:
    """The campaign's jobs: every draw x manoeuvre of the claims x controller, once each."""
    manoeuvres = list(dict.fromkeys(m for c in claims for m in CLAIMS[c].manoeuvres))
    out = []
    for i in range(draws):
        d = draw(i, seed, spreads)
        sample = campaign.Sample(i, d.seed, {}, 0.0, 0, None, 1.0, 0.0)  # a nominal plant
        overrides = {"uncertainty_amplitude": d.amplitude, "uncertainty_phase": d.phase}
        for m in manoeuvres:
            for c in CONTROLLERS:
                out.append(campaign.Job(sample, c, m, overrides=overrides,
                                        start_offset=d.offset, heading=d.heading))  # fmt: skip
    return out


def run(
    claims: Sequence[str],
    draws: int,
    seed: int = 0,
    spreads: dict[str, float] | None = None,
    progress: bool = True,
) -> list[dict]:
    """Run the campaign; its records (:func:`huauv_mj.experiments.campaign.record`), in job
    order."""
    if not isinstance(draws, int) or draws < 1:
        raise ParameterError(f"draws must be an integer >= 1, got {draws!r}")
    todo = jobs(parse_claims(",".join(claims)), draws, seed, spreads or dict(SPREADS))
    return campaign.run_pieces(todo, campaign.vehicle, campaign.job_record, CHUNK, "claims",
                               progress)  # fmt: skip
