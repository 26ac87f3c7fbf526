"""Vehicle and fluid parameters: the single home of Table 1 and docs/paper-reading.md's defaults.

Everything physical about the vehicle lives in :class:`VehicleParams`. The MJCF in
``models/octorotor/octorotor.xml`` carries the same numbers; ``tests/test_model.py`` checks
that the two agree, so neither is a copy that can drift silently.

This module imports no MuJoCo (the standard library, and numba through
:mod:`huauv_mj.core.jit` where it is installed), so the controllers can use it for their
nominal model.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.jit import jitable
from huauv_mj.core.water import Water

__all__ = [
    "ForceTerms",
    "LAYOUTS",
    "VehicleParams",
    "density",
    "medium_blend",
]


@dataclass(frozen=True)
class ForceTerms:
    """Switches for the composable fluid force terms (all on by default)."""

    buoyancy: bool = True
    linear_drag: bool = True
    angular_drag: bool = True
    gyroscopic: bool = True
    medium: bool = True  # per-rotor medium effectiveness
    uncertainty: bool = True  # the matched disturbance Lambda(t)

    def without(self, *names: str) -> ForceTerms:
        """A copy with the named terms switched off."""
        known = {f.name for f in fields(self)}
        for name in names:
            if name not in known:
                raise ParameterError(f"unknown force term {name!r}; known: {sorted(known)}")
        return dataclasses.replace(self, **{n: False for n in names})


LAYOUTS = ("octorotor", "quadrotor")  # rotor arrangements: huauv_mj/core/vehicles.py names each

_POSITIVE = (
    "mass",
    "arm_length",
    "volume",
    "gravity",
    "rho_air",
    "rho_water",
    "r_c",
    "b_air",
    "d_air",
    "omega_max_air",
    "b_water",
    "d_water",
    "omega_max_water",
    "rotor_inertia_air",
    "rotor_inertia_water",
    "rotor_blend",
    "timestep",
)
_POSITIVE_TRIPLES = ("inertia",)
_NONNEGATIVE_TRIPLES = ("drag_linear", "drag_angular")


@dataclass(frozen=True)
class VehicleParams:
    """Physical parameters of the two-layer octorotor (SI units).

    Table 1 of Khatri et al. (2023) gives ``mass`` .. ``drag_angular``. The rotor
    coefficients, the density band ``r_c``, the layer heights and the timestep are
    docs/paper-reading.md's defaults. ``models/octorotor/README.md`` gives each number's source.
    """

    # --- Table 1 -------------------------------------------------------------------
    mass: float = 1.5  # m [kg]
    arm_length: float = 0.27  # l [m], rotor centre to CoM, X layout
    volume: float = 1.3427e-3  # V [m^3]
    inertia: tuple[float, float, float] = (0.014464898, 0.014464861, 0.015410484)  # [kg m^2]
    rotor_inertia_air: float = 4.439e-5  # I_ar, read as g m^2 (docs/paper-reading.md, correction 6)
    rotor_inertia_water: float = 1.0e-5  # I_wr, read as g m^2
    gravity: float = 9.81  # g [m/s^2]
    cob_offset: float = 0.02  # d_e [m], centre of buoyancy above the CoM
    rho_air: float = 1.24  # [kg/m^3]
    rho_water: float = 1000.0  # [kg/m^3]
    drag_linear: tuple[float, float, float] = (0.016321, 0.016321, 0.02568)  # D_P, body frame
    drag_angular: tuple[float, float, float] = (0.004738, 0.004738, 0.009477)  # D_zeta
    # --- docs/paper-reading.md defaults -------------------------------------------------------
    b_air: float = 3.13e-5  # aerial thrust coefficient [N s^2]
    d_air: float = 7.5e-7  # aerial drag-torque coefficient [N m s^2]
    omega_max_air: float = 500.0  # [rad/s]
    b_water: float = 2.55e-3  # screw thrust coefficient [N s^2]
    d_water: float = 6.1e-5  # screw torque coefficient [N m s^2]
    omega_max_water: float = 50.0  # [rad/s]
    r_c: float = 0.10  # half-width of the density band [m]
    layer_height: float = 0.08  # aerial discs this far above the CoM, screws below [m]
    rotor_blend: float = 0.05  # half-width of a rotor's own medium blend [m] (chosen)
    timestep: float = 0.001  # physics step [s]
    # --- the matched uncertainty Lambda(t) = scale * (bias + amplitude sin(freq t)) ---
    uncertainty_bias: float = 0.02
    uncertainty_amplitude: float = 0.2
    uncertainty_frequency: float = 1.0  # [rad/s]
    uncertainty_scale: float = 1.0
    uncertainty_phase: float = 0.0  # [rad]: Lambda's sine starts here (0 in the paper)
    # --- faults (robustness campaigns): thrust delivered per unit command, rotors 1-8 ---
    rotor_gain: tuple[float, ...] = (1.0,) * 8
    # first-order rotor lag [s], 0 = none (docs/paper-reading.md's realistic levels: 0.0125 air,
    # 0.05 water)
    rotor_lag_air: float = 0.0
    rotor_lag_water: float = 0.0
    terms: ForceTerms = field(default_factory=ForceTerms)
    water: Water = field(default_factory=Water)
    # the rotor arrangement: "octorotor" (the paper's two layers, aerial rotors and screws)
    # or "quadrotor" (four propellers that work in both media; huauv_mj/core/vehicles.py)
    layout: str = "octorotor"

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "layout":
                if value not in LAYOUTS:
                    raise ParameterError(f"unknown layout {value!r}; known: {', '.join(LAYOUTS)}")
                continue
            if f.name in ("terms", "water"):
                kind = ForceTerms if f.name == "terms" else Water
                if not isinstance(value, kind):
                    raise ParameterError(f"{f.name} must be a {kind.__name__}, got {value!r}")
                continue
            if f.name == "rotor_gain":
                n = 8 if self.layout == "octorotor" else 4
                ok = isinstance(value, tuple) and len(value) == n
                if not ok or not all(isinstance(g, float | int) and 0 < g <= 2 for g in value):
                    raise ParameterError(f"rotor_gain must be {n} numbers in (0, 2], got {value!r}")
                continue
            values = value if isinstance(value, tuple) else (value,)
            if isinstance(value, tuple) and len(value) != 3:
                raise ParameterError(f"{f.name} must have 3 components, got {value!r}")
            for v in values:
                if isinstance(v, bool) or not isinstance(v, int | float):
                    raise ParameterError(f"{f.name} must be a number, got {v!r}")
                if not math.isfinite(v):
                    raise ParameterError(f"{f.name} must be finite, got {value!r}")
            if f.name in _POSITIVE and value <= 0:
                raise ParameterError(f"{f.name} must be positive, got {value!r}")
            if f.name in _POSITIVE_TRIPLES and min(values) <= 0:
                raise ParameterError(f"{f.name} must be positive, got {value!r}")
            if f.name in _NONNEGATIVE_TRIPLES and min(values) < 0:
                raise ParameterError(f"{f.name} must be non-negative, got {value!r}")
        if self.rotor_lag_air < 0 or self.rotor_lag_water < 0:
            raise ParameterError(
                f"rotor lags must be >= 0 s, got {self.rotor_lag_air}, {self.rotor_lag_water}"
            )
        if self.cob_offset < 0 or self.layer_height < 0 or self.uncertainty_scale < 0:
            raise ParameterError("cob_offset, layer_height and uncertainty_scale must be >= 0")
        if self.rho_water <= self.rho_air:
            raise ParameterError(
                f"rho_water ({self.rho_water}) must exceed rho_air ({self.rho_air})"
            )

    def replace(self, **changes: object) -> VehicleParams:
        """A validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    # --- derived quantities ----------------------------------------------------------
    @property
    def thrust_max_air(self) -> float:
        """Largest aerial rotor thrust b * omega_max^2 [N]; aerial rotors only push."""
        return self.b_air * self.omega_max_air**2

    @property
    def thrust_max_water(self) -> float:
        """Largest screw thrust magnitude b_w * omega_w,max^2 [N]; screws are bidirectional."""
        return self.b_water * self.omega_max_water**2

    @property
    def half_arm(self) -> float:
        """The x and y offset of each rotor in the X layout, l / sqrt(2) [m]."""
        return self.arm_length / math.sqrt(2.0)

    @property
    def medium_reach(self) -> float:
        """Beyond this |z| of the CoM every rotor disc is wholly in one medium [m]."""
        return math.sqrt(2.0 * self.half_arm**2 + self.layer_height**2) + self.rotor_blend

    @property
    def n_rotors(self) -> int:
        return 8 if self.layout == "octorotor" else 4

    def rotor_positions(self) -> tuple[tuple[float, float, float], ...]:
        """Body-frame disc centres of the rotors: octorotor 1-8 (1-4 aerial, 5-8 screw),
        quadrotor 1-4, layer_height above the CoM.

        Rotor 1 is front-left (+x, +y), then 2 rear-left, 3 rear-right, 4 front-right, so
        that roll = a(T1 + T2 - T3 - T4) and pitch = a(-T1 + T2 + T3 - T4), the sign
        patterns of eqs. 4-A/4-B. Screw 4+i sits under aerial rotor i.
        """
        a, h = self.half_arm, self.layer_height
        xy = ((a, a), (-a, a), (-a, -a), (a, -a))
        top = tuple((x, y, h) for x, y in xy)
        return top if self.layout == "quadrotor" else top + tuple((x, y, -h) for x, y in xy)

    def yaw_ratios(self) -> tuple[float, ...]:
        """Reaction yaw torque per newton of thrust for each rotor [m].

        Eq. 4-A: yaw = d(w1^2 - w2^2 + w3^2 - w4^2); eq. 4-B: d_w(-w5^2 + w6^2 - w7^2 + w8^2).
        The quadrotor's propellers turn as the aerial layer's, with d/b of air in both media
        (the paper's water ratio d_w/b_w differs from it by 0.2 %).
        """
        ka, kw = self.d_air / self.b_air, self.d_water / self.b_water
        air = (ka, -ka, ka, -ka)
        return air if self.layout == "quadrotor" else air + (-kw, kw, -kw, kw)

    def thrust_ranges(self) -> tuple[tuple[float, float], ...]:
        """(low, high) of each rotor's command: octorotor thrust [N] (aerial rotors only
        push, screws both ways); quadrotor a throttle in [-1, 1] (reversible speed
        controllers), whose thrust is :meth:`rotor_media`'s."""
        if self.layout == "quadrotor":
            return ((-1.0, 1.0),) * 4
        air, water = self.thrust_max_air, self.thrust_max_water
        return ((0.0, air),) * 4 + ((-water, water),) * 4

    def rotor_media(self) -> tuple[tuple[float, float], ...]:
        """What each rotor delivers per unit of command, (in air, in water): the octorotor's
        aerial rotors (1, 0) and screws (0, 1); the quadrotor's propellers their largest
        thrust in each medium, b omega_max^2 with that medium's coefficients [N]."""
        if self.layout == "quadrotor":
            return ((self.thrust_max_air, self.thrust_max_water),) * 4
        return ((1.0, 0.0),) * 4 + ((0.0, 1.0),) * 4

    def density(self, z: float) -> float:
        """Fluid density at altitude ``z`` (eq. 5, read as docs/paper-reading.md corrects it)."""
        return density(z, self.rho_air, self.rho_water, self.r_c)

    def uncertainty(self, t: float) -> float:
        """The matched disturbance Lambda(t) = s (bias + amplitude sin(freq t + phase)), 0 when
        off."""
        if not self.terms.uncertainty:
            return 0.0
        return self.uncertainty_scale * (
            self.uncertainty_bias
            + self.uncertainty_amplitude
            * math.sin(self.uncertainty_frequency * t + self.uncertainty_phase)
        )

    def rotor_lags(self) -> tuple[float, ...]:
        """First-order time constant of each rotor [s] (0: the thrust follows the command)."""
        if self.layout == "quadrotor":
            return (self.rotor_lag_air,) * 4
        return (self.rotor_lag_air,) * 4 + (self.rotor_lag_water,) * 4

    def hover_thrust(self, z: float) -> float:
        """Total thrust that balances weight and buoyancy at altitude ``z``: (m - rho V) g."""
        return (self.mass - self.density(z) * self.volume) * self.gravity


@jitable
def density(z: float, rho_air: float, rho_water: float, r_c: float) -> float:
    """Eq. 5: rho_a above r_c, rho_w below -r_c, linear in between.

    ``s = clip((r_c - z) / (2 r_c), 0, 1)``, ``rho = rho_a + s (rho_w - rho_a)``.
    """
    s = (r_c - z) / (2.0 * r_c)
    s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
    return rho_air + s * (rho_water - rho_air)


@jitable
def medium_blend(height: float, half_width: float) -> float:
    """Fraction of a rotor disc in air at ``height`` above the surface, smooth (C1).

    0 at ``height <= -half_width``, 1 at ``height >= half_width``, a cubic smoothstep
    between, so a rotor's thrust never jumps as it crosses the surface.
    """
    x = (height + half_width) / (2.0 * half_width)
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)
