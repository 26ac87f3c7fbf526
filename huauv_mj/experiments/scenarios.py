"""The paper's experiments as data: a start state, a duration and a reference generator.

The timeline, set points and figure 8 follow ``docs/paper-reading.md`` ("The paper's
experiments, made concrete"). References are steps by default, as the overshoot and settling
metrics need; ``smooth=True`` replaces each step by a minimum-jerk transition of
``smooth_time`` seconds (position, velocity and acceleration all continuous). Every
controller gets the same reference object.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from controllers import Reference
from huauv_mj.core.errors import ParameterError
from huauv_mj.sim.episode import Start

__all__ = ["MISSION", "SCENARIOS", "Heading", "Scenario", "Segment", "Shifted", "get", "turned"]

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Segment:
    """From ``start`` [s] the set point is ``setpoint``; ``label`` names the manoeuvre."""

    start: float
    setpoint: Vec3
    label: str


# docs/paper-reading.md's table: the six transmedia manoeuvres over 3000 s, from rest at (0, 0, 2)
MISSION: tuple[Segment, ...] = (
    Segment(0.0, (0.0, 0.0, -2.0), "air-to-water"),
    Segment(300.0, (0.0, 0.0, 2.0), "water-to-air"),
    Segment(600.0, (1.0, 1.0, -3.0), "air-to-water-diagonal"),
    Segment(900.0, (0.0, 0.0, 2.0), "water-to-air-diagonal"),
    Segment(1200.0, (0.0, 0.0, 0.0), "air-to-surface"),
    Segment(1500.0, (0.0, 0.0, -2.0), "surface-to-water"),
    Segment(2000.0, (0.0, 0.0, 0.0), "water-to-surface"),
    Segment(2500.0, (0.0, 0.0, 2.0), "surface-to-air"),
)
MISSION_DURATION = 3000.0
FIGURE8_AMPLITUDE = 2.0  # A [m]
FIGURE8_PERIOD = 40.0  # T [s]
FIGURE8_ALTITUDE = 2.0  # [m]
SINGLE_DURATION = 60.0  # a manoeuvre on its own: one step, then 60 s to settle


@dataclass(frozen=True)
class Scenario:
    """A named experiment. ``segments`` is empty for trajectory scenarios (the figure 8)."""

    name: str
    description: str
    start: Start
    duration: float
    segments: tuple[Segment, ...] = ()

    def reference(self, smooth: bool = False, smooth_time: float = 8.0) -> Callable:
        """The reference generator t -> :class:`~controllers.Reference` (shared by all)."""
        if not self.segments:
            return figure8
        if not (math.isfinite(smooth_time) and smooth_time > 0):
            raise ParameterError(f"smooth_time must be positive, got {smooth_time!r}")
        return StepReference(self.start.pos, self.segments, smooth_time if smooth else 0.0)

    def truncated(self, duration: float) -> Scenario:
        """The same scenario, run for ``duration`` seconds (segments after it dropped)."""
        if not (math.isfinite(duration) and duration > 0):
            raise ParameterError(f"duration must be positive, got {duration!r}")
        kept = tuple(s for s in self.segments if s.start < duration)
        return Scenario(self.name, self.description, self.start, duration, kept)


class StepReference:
    """Piecewise-constant set points, or minimum-jerk transitions of ``blend`` seconds."""

    def __init__(self, origin: Vec3, segments: tuple[Segment, ...], blend: float = 0.0) -> None:
        starts = [s.start for s in segments]
        if not segments or any(b <= a for a, b in zip(starts, starts[1:])):
            raise ParameterError(f"segment starts must increase, got {starts}")
        self.segments = segments
        self.blend = blend
        self._from = [origin] + [s.setpoint for s in segments[:-1]]

    def _segment(self, t: float) -> int:
        i = len(self.segments) - 1
        while i > 0 and t < self.segments[i].start:
            i -= 1
        return i

    def constant_until(self, t: float) -> float:
        """A time T such that the reference is ``self(t)`` for every t' in [t, T).

        T is ``t`` itself inside a transition; between transitions it is the next segment's
        start (``inf`` after the last). The control loop uses it to tabulate a stretch of
        set point at once (:meth:`huauv_mj.sim.control_loop.ControlLoop.prepare`).
        """
        i = self._segment(t)
        if self.blend > 0.0 and t - self.segments[i].start < self.blend:
            return t
        return self.segments[i + 1].start if i + 1 < len(self.segments) else math.inf

    def __call__(self, t: float) -> Reference:
        i = self._segment(t)
        seg, prev = self.segments[i], self._from[i]
        tau = t - seg.start
        if self.blend <= 0.0 or tau >= self.blend:
            return Reference(seg.setpoint)
        s = max(tau, 0.0) / self.blend
        shape = s**3 * (10.0 - 15.0 * s + 6.0 * s * s)  # 10 s^3 - 15 s^4 + 6 s^5
        rate = 30.0 * s * s * (1.0 - s) ** 2 / self.blend
        curve = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / self.blend**2
        d = [b - a for a, b in zip(prev, seg.setpoint)]
        pos = tuple(a + shape * di for a, di in zip(prev, d))
        vel = tuple(rate * di for di in d)
        acc = tuple(curve * di for di in d)
        return Reference(pos, vel, acc)  # type: ignore[arg-type]


class Heading:
    """``reference`` with the yaw set point ``yaw`` [rad] in place of its own."""

    def __init__(self, reference: Callable[[float], Reference], yaw: float) -> None:
        if not math.isfinite(yaw):
            raise ParameterError(f"yaw must be finite, got {yaw!r}")
        self.reference, self.yaw = reference, yaw

    def constant_until(self, t: float) -> float:
        """As the wrapped reference's (``t`` itself where it has none)."""
        until = getattr(self.reference, "constant_until", None)
        return until(t) if until is not None else t

    def __call__(self, t: float) -> Reference:
        return self.reference(t)._replace(yaw=self.yaw)


class Shifted:
    """``reference`` moved horizontally by ``offset`` (x, y) [m]."""

    def __init__(self, reference: Callable[[float], Reference], offset: tuple[float, float]):
        self.reference, self.offset = reference, offset

    def __call__(self, t: float) -> Reference:
        r = self.reference(t)
        p = (r.pos[0] + self.offset[0], r.pos[1] + self.offset[1], r.pos[2])
        return r._replace(pos=p)


def turned(start: Start, reference: Callable[[float], Reference], offset: Vec3,
           heading: float, carried: bool = False) -> tuple[Start, Heading]:  # fmt: skip
    """A run's start moved by ``offset`` [m] and turned to yaw ``heading`` [rad], and its
    reference turned with it (its yaw set point ``heading``); with ``carried`` the set
    points move with the start (by the offset's x and y). The rule for every campaign
    that places its runs (a sweep's jobs, a sea's draws)."""
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, np.array([0.0, 0.0, heading]), "xyz")
    pos = tuple(float(a + b) for a, b in zip(start.pos, offset))
    moved = replace(start, pos=pos, quat=tuple(float(q) for q in quat))
    ref = Shifted(reference, (offset[0], offset[1])) if carried else reference
    return moved, Heading(ref, heading)


def figure8(t: float) -> Reference:
    """Lemniscate of Gerono at 2 m: x = A sin(wt), y = (A/2) sin(2wt), w = 2 pi / T."""
    a, w = FIGURE8_AMPLITUDE, 2.0 * math.pi / FIGURE8_PERIOD
    s1, c1, s2, c2 = math.sin(w * t), math.cos(w * t), math.sin(2 * w * t), math.cos(2 * w * t)
    return Reference(
        (a * s1, 0.5 * a * s2, FIGURE8_ALTITUDE),
        (a * w * c1, a * w * c2, 0.0),
        (-a * w * w * s1, -2.0 * a * w * w * s2, 0.0),
    )


def _single(name: str, text: str) -> Scenario:
    """One mission step on its own, from rest at the set point before it."""
    i = next(k for k, s in enumerate(MISSION) if s.label == name)
    origin = MISSION[i - 1].setpoint if i else (0.0, 0.0, 2.0)
    return Scenario(
        name, text, Start(pos=origin), SINGLE_DURATION, (Segment(0.0, MISSION[i].setpoint, name),)
    )


SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in (
        Scenario(
            "hover-air",
            "hold (0, 0, 2) from a 0.36 m offset, 60 s",
            Start(pos=(0.3, -0.2, 2.5)),
            60.0,
            (Segment(0.0, (0.0, 0.0, 2.0), "hover-air"),),
        ),
        Scenario(
            "hover-water",
            "hold (0, 0, -2) from a 0.36 m offset, 60 s",
            Start(pos=(0.3, -0.2, -1.5)),
            60.0,
            (Segment(0.0, (0.0, 0.0, -2.0), "hover-water"),),
        ),
        Scenario(
            "figure8",
            "aerial lemniscate, A = 2 m, T = 40 s, z = 2 m, two laps (80 s)",
            Start(pos=(0.0, 0.0, 2.0)),
            2.0 * FIGURE8_PERIOD,
        ),
        _single("air-to-water", "dive: step from z = +2 to -2 m"),
        _single("water-to-air", "takeoff: step from z = -2 to +2 m"),
        _single("air-to-surface", "landing on the surface: step from z = +2 to 0 m"),
        _single("surface-to-water", "dive from the surface: step from z = 0 to -2 m"),
        _single("water-to-surface", "surfacing: step from z = -2 to 0 m"),
        _single("surface-to-air", "takeoff from the surface: step from z = 0 to +2 m"),
        Scenario(
            "mission",
            "the six manoeuvres over 3000 s (docs/paper-reading.md's timeline)",
            Start(pos=(0.0, 0.0, 2.0)),
            MISSION_DURATION,
            MISSION,
        ),
    )
}


class UnknownScenario(ParameterError):
    """A scenario name that is not in :data:`SCENARIOS`."""


def get(name: str) -> Scenario:
    """The scenario called ``name``; raises :class:`UnknownScenario` listing the valid ones."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise UnknownScenario(
            f"unknown scenario {name!r}; valid names: {', '.join(SCENARIOS)}"
        ) from None
