"""The controller interface: plain data in, a wrench out. Nothing here knows the simulator."""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol

__all__ = [
    "ControllerError",
    "Controller",
    "Reference",
    "State",
    "Wrench",
    "check_gain",
    "euler_rates",
]

Vec3 = tuple[float, float, float]


class ControllerError(ValueError):
    """Bad controller input: an unknown name, a negative or NaN gain, a bad rate."""


class State(NamedTuple):
    """What the controller measures (immutable; a NamedTuple, built at every update).

    ``pos``/``vel`` are the world position and velocity of the CoM (z up, z = 0 the
    surface); ``euler`` is (alpha, beta, gamma) = roll, pitch, yaw (Z-Y-X); ``omega`` is the
    body angular velocity eta.
    """

    pos: Vec3
    vel: Vec3
    euler: Vec3
    omega: Vec3


class Reference(NamedTuple):
    """The desired position with its first two derivatives, and the desired yaw."""

    pos: Vec3
    vel: Vec3 = (0.0, 0.0, 0.0)
    acc: Vec3 = (0.0, 0.0, 0.0)
    yaw: float = 0.0


class Wrench(NamedTuple):
    """Desired total thrust along body z [N] and body moments (roll, pitch, yaw) [N m]."""

    thrust: float
    moments: Vec3


class Controller(Protocol):
    """What the fixed-rate loop drives."""

    name: str

    def reset(self) -> None:
        """Forget all internal state (integrators, adaptive terms)."""

    def update(self, state: State, ref: Reference, t: float) -> Wrench:
        """One control step at time ``t``."""


def check_gain(name: str, value: float) -> float:
    """Return ``value`` if it is a finite non-negative number, else raise naming it."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ControllerError(f"gain {name} must be a finite number, got {value!r}")
    if value < 0:
        raise ControllerError(f"gain {name} must be non-negative, got {value!r}")
    return float(value)


def euler_rates(euler: Vec3, omega: Vec3) -> Vec3:
    """Z-Y-X Euler angle rates from the body rates (the matrix in eq. 1, corrected).

    alpha' = p + sin(a) tan(b) q + cos(a) tan(b) r; beta' = cos(a) q - sin(a) r;
    gamma' = (sin(a) q + cos(a) r) / cos(b).
    """
    a, b, _ = euler
    p, q, r = omega
    sa, ca = math.sin(a), math.cos(a)
    cb = math.cos(b)
    cb = cb if abs(cb) > 1e-6 else math.copysign(1e-6, cb)
    tb = math.sin(b) / cb
    return (p + sa * tb * q + ca * tb * r, ca * q - sa * r, (sa * q + ca * r) / cb)
