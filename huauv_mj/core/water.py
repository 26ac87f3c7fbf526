"""The water a vehicle is in: immersion mode, linear waves, current and wind (parameters only,
standard library only; the huauv.fluid plugin turns them into forces)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from huauv_mj.core.errors import ParameterError

__all__ = ["IMMERSION", "Water", "Wave"]

IMMERSION = ("blend", "geometric")  # the fluid plugin's immersion modes (huauv_mj.physics.hydro)


def _triple(name: str, value: object) -> tuple[float, float, float]:
    if not isinstance(value, tuple) or len(value) != 3:
        raise ParameterError(f"{name} must be 3 numbers, got {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ParameterError(f"{name} must be 3 finite numbers, got {value!r}")
    return value  # type: ignore[return-value]


@dataclass(frozen=True)
class Wave:
    """One linear (Airy) deep-water wave component: eta = a cos(k x' - omega t + phase)."""

    amplitude: float  # a [m]
    period: float  # T [s]; omega = 2 pi / T, k = omega^2 / g
    heading: float = 0.0  # direction of travel, from +x towards +y [rad]
    phase: float = 0.0  # [rad]

    def __post_init__(self) -> None:
        for name in ("amplitude", "period", "heading", "phase"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"wave {name} must be a finite number, got {v!r}")
        if self.amplitude < 0 or self.period <= 0:
            raise ParameterError(
                f"a wave needs amplitude >= 0 and period > 0, got {self.amplitude}, {self.period}"
            )


@dataclass(frozen=True)
class Water:
    """The water the vehicle is in: how it is immersed, the waves, the current and the wind.

    ``immersion`` "blend" is the paper's (eq. 5's density blend at the CoM, buoyancy from the
    vehicle's volume at its centre of buoyancy); "geometric" immerses the collision geoms
    against the local surface and adds their added mass. The current at depth d below the
    surface is ``current - d * current_shear`` (world frame, m/s and 1/s).
    """

    immersion: str = "blend"
    waves: tuple[Wave, ...] = ()
    current: tuple[float, float, float] = (0.0, 0.0, 0.0)
    current_shear: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.immersion not in IMMERSION:
            raise ParameterError(
                f"unknown immersion mode {self.immersion!r}; known: {', '.join(IMMERSION)}"
            )
        if not isinstance(self.waves, tuple) or not all(isinstance(w, Wave) for w in self.waves):
            raise ParameterError(f"waves must be a tuple of Wave, got {self.waves!r}")
        for name in ("current", "current_shear", "wind"):
            _triple(name, getattr(self, name))
