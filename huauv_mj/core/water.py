"""The water a vehicle is in: immersion mode, linear waves, current and wind (parameters only,
standard library only; the huauv.fluid plugin turns them into forces)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.rotor_effects import RotorEffects

__all__ = ["DRAG", "IMMERSION", "Sea", "Water", "Wave"]

IMMERSION = ("blend", "geometric")  # the fluid plugin's immersion modes (huauv_mj.physics.hydro)
DRAG = ("vehicle", "geoms")  # geometric immersion's drag: the vehicle's D_P, D_zeta, or C_d A


def _triple(name: str, value: object) -> tuple[float, float, float]:
    if not isinstance(value, tuple) or len(value) != 3:
        raise ParameterError(f"{name} must be 3 numbers, got {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ParameterError(f"{name} must be 3 finite numbers, got {value!r}")
    return value  # type: ignore[return-value]


@dataclass(frozen=True)
class Wave:
    """One linear (Airy) deep-water wave component: eta = a cos(k x' - omega t + phase).

    Its amplitude a in metres and its heading in radians; the command line's ``--waves
    HEIGHT,PERIOD[,DIRECTION]`` takes the height 2a and degrees, as sea states are quoted."""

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
    vehicle's volume at its centre of buoyancy); "geometric" immerses the vehicle's fluid
    geoms (solved to its volume and centre of buoyancy: :mod:`huauv_mj.physics.fluid_body`)
    against the local surface and adds their added mass. In geometric immersion ``drag``
    "vehicle" is the vehicle's own drag per body axis (Table 1's D_P and D_zeta for the
    octorotor), weighted by the submerged fraction; "geoms" is C_d A geom by geom, each at
    its own immersion and flow. ``wave_inertia`` scales the waves' inertia (Froude-Krylov)
    force in geometric immersion, rho V_sub Du/Dt on each geom's wet part (1: the linear
    wave's pressure; 0: off; blend has none). The current at depth d below the surface is
    ``current - d * current_shear`` (world frame, m/s and 1/s). ``rotor_effects`` is how the
    surface acts on the rotors near it (none: the medium blend alone).
    """

    immersion: str = "blend"
    waves: tuple[Wave, ...] = ()
    current: tuple[float, float, float] = (0.0, 0.0, 0.0)
    current_shear: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotor_effects: RotorEffects = RotorEffects()
    drag: str = "vehicle"
    wave_inertia: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.rotor_effects, RotorEffects):
            raise ParameterError(
                f"rotor_effects must be a RotorEffects, got {self.rotor_effects!r}"
            )
        if self.immersion not in IMMERSION:
            raise ParameterError(
                f"unknown immersion mode {self.immersion!r}; known: {', '.join(IMMERSION)}"
            )
        if self.drag not in DRAG:
            raise ParameterError(f"unknown drag {self.drag!r}; known: {', '.join(DRAG)}")
        fk = self.wave_inertia
        if isinstance(fk, bool) or not isinstance(fk, int | float) or not fk >= 0 or fk == math.inf:
            raise ParameterError(f"wave_inertia must be a finite number >= 0, got {fk!r}")
        if self.immersion == "blend" and (fk != 1.0 or self.drag != "vehicle"):
            raise ParameterError(
                "drag and wave_inertia apply to geometric immersion (blend is the paper's model)"
            )
        if not isinstance(self.waves, tuple) or not all(isinstance(w, Wave) for w in self.waves):
            raise ParameterError(f"waves must be a tuple of Wave, got {self.waves!r}")
        for name in ("current", "current_shear", "wind"):
            _triple(name, getattr(self, name))


G = 9.81  # [m/s^2]: the dispersion relation of the sea's components (the plugin takes the model's)


@dataclass(frozen=True)
class Sea:
    """A seeded irregular sea: the JONSWAP spectrum of significant height ``hs`` and peak
    period ``tp`` (peakedness ``gamma``; 1 is Pierson-Moskowitz), travelling towards
    ``direction`` with the cos-2s spreading D(theta) ~ cos^(2s)((theta - direction) / 2) of
    exponent ``spread`` (0: long-crested), as ``components`` Airy waves.

    S(w) = alpha g^2 w^-5 exp(-5/4 (wp / w)^4) gamma^r, r = exp(-(w - wp)^2 / (2 sigma^2 wp^2)),
    sigma = 0.07 below wp and 0.09 above (Hasselmann et al. 1973; DNV-RP-C205, 2019,
    sec. 3.5.5), with alpha set so that 4 sqrt(m0) = hs. The components sit at the midpoints
    of equal frequency bins over [0.5 wp, 3 wp], a_i = sqrt(2 S(w_i) dw), each with a seeded
    phase and a direction drawn from D (one direction per frequency: no phase locking).
    """

    hs: float  # significant wave height [m]
    tp: float  # peak period [s]
    gamma: float = 3.3  # peakedness, >= 1
    direction: float = 0.0  # mean direction of travel, from +x towards +y [rad]
    spread: float = 0.0  # the cos-2s exponent s, 0 (long-crested) to 100
    components: int = 64
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("hs", "tp", "gamma", "direction", "spread"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"sea {name} must be a finite number, got {v!r}")
        if self.hs < 0:
            raise ParameterError(f"sea Hs must be >= 0, got {self.hs}")
        if self.tp <= 0:
            raise ParameterError(f"sea Tp must be > 0, got {self.tp}")
        if self.gamma < 1:
            raise ParameterError(f"sea gamma must be >= 1, got {self.gamma}")
        if not 0 <= self.spread <= 100:
            raise ParameterError(f"sea spreading exponent must be in [0, 100], got {self.spread}")
        if isinstance(self.components, bool) or not isinstance(self.components, int):
            raise ParameterError(f"sea components must be an integer, got {self.components!r}")
        if not 1 <= self.components <= 512:
            raise ParameterError(f"sea components must be 1 to 512, got {self.components}")

    def frequencies(self) -> tuple[list[float], float]:
        """The components' angular frequencies [rad/s] and the bin width dw."""
        wp = 2.0 * math.pi / self.tp
        lo, hi = 0.5 * wp, 3.0 * wp
        dw = (hi - lo) / self.components
        return [lo + (i + 0.5) * dw for i in range(self.components)], dw

    def spectrum(self, w: float) -> float:
        """The JONSWAP shape at w, unscaled (alpha = 1) [m^2 s]."""
        wp = 2.0 * math.pi / self.tp
        sigma = 0.07 if w <= wp else 0.09
        r = math.exp(-((w - wp) ** 2) / (2.0 * sigma**2 * wp**2))
        return G**2 * w**-5 * math.exp(-1.25 * (wp / w) ** 4) * self.gamma**r

    def waves(self) -> tuple[Wave, ...]:
        """The sea as Airy components (all of them, amplitude 0 where hs is 0)."""
        import random

        rng = random.Random(self.seed)
        ws, dw = self.frequencies()
        shape = [self.spectrum(w) for w in ws]
        m0 = sum(shape) * dw
        alpha = (self.hs / 4.0) ** 2 / m0 if m0 > 0 else 0.0
        out = []
        for w, s in zip(ws, shape, strict=True):
            heading = self.direction + (self._offset(rng) if self.spread > 0 else 0.0)
            phase = rng.uniform(0.0, 2.0 * math.pi)
            out.append(Wave(math.sqrt(2.0 * alpha * s * dw), 2.0 * math.pi / w, heading, phase))
        return tuple(out)

    def _offset(self, rng) -> float:
        """A direction offset from cos^(2s)(theta / 2) on (-pi, pi], by rejection."""
        while True:
            theta = rng.uniform(-math.pi, math.pi)
            if rng.random() <= math.cos(theta / 2.0) ** (2.0 * self.spread):
                return theta
