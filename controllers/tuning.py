"""Documented gain choices: every controller's gains come from here.

Method: **matched closed-loop poles.** Linearised about hover, each channel is a double
integrator ``x'' = u`` (the nominal F(.) terms are compensated or, for PID, small at rest).

* Backstepping (eqs. 7-16) closes ``e1' = -k1 e1 + e2``, ``e2' = -k2 e2``: poles at -k1 and
  -k2. The paper's k1 = 2, k2 = 3 give poles -2, -3 on position and altitude.
* PID gets the *same two poles* plus an integrator pole at -p_i:
  ``s^3 + Kd s^2 + Kp s + Ki = (s + k1)(s + k2)(s + p_i)``, i.e. Kd = k1 + k2 + p_i,
  Kp = k1 k2 + (k1 + k2) p_i, Ki = k1 k2 p_i. p_i = 1 on position (half the slowest pole)
  and p_i = 5 on attitude.
* Attitude must be faster than position: k1 = 15, k2 = 25 (poles 7.5x and 8.3x those of
  position; at 100 Hz the fastest pole, 25 rad/s, is 25x below the sampling rate). A search
  over (6, 10), (10, 15), (15, 25), (20, 30) for the robust law's hover under Lambda(t) gave
  11.7, 4.2, 0.4 and 0.3 cm: its sign-driven lambda limit-cycles through the attitude lag
  when the attitude loop is slow. (15, 25) is the slowest that holds 1 cm.
* Gain scheduling (eq. 6B): underwater the buoyancy acting above the CoM adds a restoring
  stiffness rho_w V g d_e / I = 18.2 rad/s^2 per rad to roll and pitch, so the water roll and
  pitch Kp is lowered by that amount to keep the same poles. Underwater, lateral motion comes
  from tilting a thrust that barely exceeds the net weight (1.54 N: 0.37 m/s^2 at the 20 deg
  tilt limit) through a drag-limited attitude loop; with the air poles the PID's lateral loop
  saturates and limit-cycles (16 cm, 19 deg at a hover). A search over lateral pole scales
  {1, 0.5, 0.33} (hover from a 0.36 m offset, 30 s) gave 15.6, 0.02 and 0.40 cm: the water
  x, y gains use scale 0.5, poles (1, 1.5, 0.5). Altitude and yaw keep the air poles; the
  feed-forward (m - rho(z) V) g carries the medium change.

No gain is detuned for the comparison: the PID and the backstepping laws share the dominant
poles, and the PID's extra integrator only adds disturbance rejection.
"""

from __future__ import annotations

from dataclasses import dataclass

from controllers.base import check_gain
from huauv_mj.core.params import VehicleParams

__all__ = ["PIDGains", "PIDSchedule", "BacksteppingGains", "pid_from_poles", "default_pid"]

WATER_LATERAL_SCALE = 0.5

Vec3 = tuple[float, float, float]


def pid_from_poles(p1: float, p2: float, p3: float) -> tuple[float, float, float]:
    """(Kp, Ki, Kd) that place a double integrator's PID loop at -p1, -p2, -p3."""
    for name, v in (("p1", p1), ("p2", p2), ("p3", p3)):
        check_gain(name, v)
    return p1 * p2 + p1 * p3 + p2 * p3, p1 * p2 * p3, p1 + p2 + p3


def _triple(name: str, v: Vec3) -> Vec3:
    if len(v) != 3:
        raise ValueError(f"{name} must have 3 components, got {v!r}")
    return tuple(check_gain(f"{name}[{i}]", x) for i, x in enumerate(v))  # type: ignore[return-value]


@dataclass(frozen=True)
class PIDGains:
    """One medium's PID gains, in acceleration units (multiplied by m or I in the law).

    Position gains act on (x, y, z) errors in m; attitude gains on (alpha, beta, gamma) in rad.
    ``i_limit_*`` bounds each integrator's contribution (clamping anti-windup).
    """

    kp_pos: Vec3
    ki_pos: Vec3
    kd_pos: Vec3
    kp_att: Vec3
    ki_att: Vec3
    kd_att: Vec3
    i_limit_pos: float = 1.5  # m/s^2
    i_limit_att: float = 10.0  # rad/s^2

    def __post_init__(self) -> None:
        for name in ("kp_pos", "ki_pos", "kd_pos", "kp_att", "ki_att", "kd_att"):
            _triple(name, getattr(self, name))
        check_gain("i_limit_pos", self.i_limit_pos)
        check_gain("i_limit_att", self.i_limit_att)


@dataclass(frozen=True)
class PIDSchedule:
    """Eq. 6B: the air gains for z >= 0, the water gains for z < 0."""

    air: PIDGains
    water: PIDGains

    def select(self, z: float) -> PIDGains:
        return self.air if z >= 0.0 else self.water


@dataclass(frozen=True)
class BacksteppingGains:
    """k1, k2 (and k3 for the robust law) on position/altitude and on attitude.

    ``boundary_*`` is the width phi of the boundary layer that replaces sign(e2) by
    sat(e2 / phi) in the adaptive law (phi = 0 is the paper's pure sign). The search
    (``studies/search_boundary.py``: hover at +-2 m from a 0.36 m offset, 30 s, worst error
    over the last 10 s, with and without Lambda) over phi in {0, 0.02, 0.05, 0.1, 0.2} m/s
    found: the pure sign limit-cycles on x, y through the attitude lag (0.34 cm in air under
    Lambda, 22 cm underwater); phi = 0.02 holds 0.21 cm in both media under Lambda (0.00 cm
    without); wider layers trade accuracy linearly (0.53, 1.08, 2.2 cm), since the adaptive
    term then needs e2 = phi |Lambda'| / k3 to keep up with Lambda.

    ``lambda_max_*`` bounds the adaptive term |lambda| (projection anti-windup): four times the
    paper's peak |Lambda| = 0.22, so it never binds against the disturbance itself. It is a
    trade (``studies/search_fault_bound.py``, 200 campaign samples): against a weakened rotor
    lambda_max_pos = 2 or 4 lifts the takeoffs' success from 92 / 87 % to 100 / 99.5-100 %,
    but the water-to-air first-peak overshoot p90 grows from 0 to 13-28 cm; lambda_max_att does not
    matter. The default keeps the bound sized for the paper's Lambda.
    """

    k1_pos: float = 2.0
    k2_pos: float = 3.0
    k3_pos: float = 1.5
    k1_att: float = 15.0
    k2_att: float = 25.0
    k3_att: float = 1.5
    lambda_max_pos: float = 1.0
    lambda_max_att: float = 1.0
    boundary_pos: float = 0.02  # m/s
    boundary_att: float = 0.0  # rad/s (0: the pure sign of eq. 23)

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            check_gain(name, value)


def default_pid(
    params: VehicleParams | None = None, bs: BacksteppingGains | None = None
) -> PIDSchedule:
    """The PID schedule matched to the backstepping poles (see the module docstring)."""
    p = params or VehicleParams()
    bs = bs or BacksteppingGains()
    kp, ki, kd = pid_from_poles(bs.k1_pos, bs.k2_pos, 1.0)
    kpa, kia, kda = pid_from_poles(bs.k1_att, bs.k2_att, 5.0)
    air = PIDGains(
        kp_pos=(kp,) * 3,
        ki_pos=(ki,) * 3,
        kd_pos=(kd,) * 3,
        kp_att=(kpa,) * 3,
        ki_att=(kia,) * 3,
        kd_att=(kda,) * 3,
    )
    stiffness = p.rho_water * p.volume * p.gravity * p.cob_offset
    kp_water_att = (
        max(kpa - stiffness / p.inertia[0], 0.0),
        max(kpa - stiffness / p.inertia[1], 0.0),
        kpa,
    )
    water = PIDGains(
        kp_pos=(kp,) * 3,
        ki_pos=(ki,) * 3,
        kd_pos=(kd,) * 3,
        kp_att=kp_water_att,
        ki_att=(kia,) * 3,
        kd_att=(kda,) * 3,
    )
    return PIDSchedule(air=air, water=water)
