"""The controllers' own nominal model of the plant: the F(.) terms of eqs. 34A-F.

It is built from a :class:`~huauv_mj.core.params.VehicleParams` (Table 1 by default) and the
*measured* state only. It never reads the simulator, so a plant whose parameters differ from
the nominal ones is a genuine test of robustness.

Its numbers live in one record (:data:`NOMINAL`, filled by :class:`NominalModel`); the
functions below read it, and run as Python or compiled (:mod:`huauv_mj.core.jit`).
"""

from __future__ import annotations

import math

import numpy as np

from controllers.base import records
from huauv_mj.core.jit import jitable
from huauv_mj.core.params import VehicleParams, medium_blend
from huauv_mj.core.params import density as _density

__all__ = [
    "NOMINAL",
    "MAX_ROTORS",
    "NominalModel",
    "density",
    "layer_effectiveness",
    "rotational",
    "translational",
]

MAX_ROTORS = 8

NOMINAL = np.dtype(
    [
        ("mass", "f8"),  # kg
        ("inertia", "f8", 3),  # kg m^2, principal
        ("volume", "f8"),  # m^3
        ("gravity", "f8"),  # m/s^2
        ("cob_offset", "f8"),  # d_e: centre of buoyancy above the CoM [m]
        ("r_c", "f8"),  # eq. 5's half-width [m]
        ("rho_air", "f8"),
        ("rho_water", "f8"),  # kg/m^3
        ("drag_linear", "f8", 3),  # D_T [m^2]
        ("drag_angular", "f8", 3),  # D_zeta [m^5]
        ("reach", "f8"),  # beyond |z| > reach every rotor disc is in one medium [m]
        ("rotor_blend", "f8"),  # half-width of a disc's medium blend [m]
        ("n_rotors", "i8"),
        ("rotors", "f8", (MAX_ROTORS, 3)),  # body-frame disc centres [m]
        ("media", "f8", (MAX_ROTORS, 2)),  # thrust per unit command (in air, in water)
    ],
    align=True,
)


@jitable
def density(nm, z):  # a record and floats (see module docstring)
    """rho(z) of eq. 5 at the measured altitude."""
    return _density(z, nm.rho_air, nm.rho_water, nm.r_c)


@jitable
def translational(nm, z, vx, vy, vz):
    """F(p), F(q), F(r) (eqs. 34A-C): drag per world axis, weight less buoyancy on z, in
    m/s^2, with the drag evaluated at the velocity (vx, vy, vz) and rho at altitude z."""
    rho = density(nm, z)
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    c = rho * speed / (2.0 * nm.mass)
    dx, dy, dz = nm.drag_linear[0], nm.drag_linear[1], nm.drag_linear[2]
    f_z = -(nm.mass - rho * nm.volume) * nm.gravity / nm.mass - c * dz * vz
    return (-c * dx * vx, -c * dy * vy, f_z)


@jitable
def rotational(nm, z, alpha, beta, ad, bd, gd, rotor_momentum, wa, wb, wg):
    """F(alpha), F(beta), F(gamma) (eqs. 34D-F), with docs/paper-reading.md's corrections, in
    rad/s^2.

    (ad, bd, gd) are the measured Euler rates, (wa, wb, wg) the rates the drag is evaluated
    at. The restoring term is buoyancy at the centre of buoyancy, rho V g d_e sin(.)
    (correction 5), divided by I_q in the beta equation (correction 2). ``rotor_momentum``
    is the rotors' net angular momentum h along body z.
    """
    ip, iq, ir = nm.inertia[0], nm.inertia[1], nm.inertia[2]
    rho = density(nm, z)
    eta = math.sqrt(wa * wa + wb * wb + wg * wg)
    restoring = rho * nm.volume * nm.gravity * nm.cob_offset
    dza, dzb, dzg = nm.drag_angular[0], nm.drag_angular[1], nm.drag_angular[2]
    f_a = (
        bd * gd * (iq - ir) / ip
        - rotor_momentum * bd / ip
        - restoring * math.sin(alpha) / ip
        - rho * dza * eta * wa / (2.0 * ip)
    )
    f_b = (
        ad * gd * (ir - ip) / iq
        + rotor_momentum * ad / iq
        - restoring * math.sin(beta) / iq
        - rho * dzb * eta * wb / (2.0 * iq)
    )
    f_g = ad * bd * (ip - iq) / ir - rho * dzg * eta * wg / (2.0 * ir)
    return (f_a, f_b, f_g)


@jitable
def layer_effectiveness(nm, z, alpha, beta, out):
    """Expected thrust per unit of command of each rotor at the measured pose, into out[:n]:
    a rotor a fraction ``air`` in air delivers ``air g_air + (1 - air) g_water``
    (octorotor: its aerial rotors (1, 0), its screws (0, 1); quadrotor: each medium's
    largest thrust)."""
    n = nm.n_rotors
    if z > nm.reach:
        for i in range(n):
            out[i] = nm.media[i, 0]
        return
    if z < -nm.reach:
        for i in range(n):
            out[i] = nm.media[i, 1]
        return
    # third row of R (body to world) for Z-Y-X angles: (-sin b, sin a cos b, cos a cos b)
    r20 = -math.sin(beta)
    r21 = math.sin(alpha) * math.cos(beta)
    r22 = math.cos(alpha) * math.cos(beta)
    for i in range(n):
        x, y, zb = nm.rotors[i, 0], nm.rotors[i, 1], nm.rotors[i, 2]
        air = medium_blend(z + r20 * x + r21 * y + r22 * zb, nm.rotor_blend)
        out[i] = air * nm.media[i, 0] + (1.0 - air) * nm.media[i, 1]


class NominalModel:
    """The nominal model's record (``record``, one :data:`NOMINAL`) from ``params``, and the
    functions above as methods, for Python callers."""

    def __init__(self, params: VehicleParams | None = None) -> None:
        self.params = p = params or VehicleParams()
        self.records = records(NOMINAL)
        r = self.record = self.records[0]
        r.mass, r.inertia[:], r.volume, r.gravity = p.mass, p.inertia, p.volume, p.gravity
        r.cob_offset, r.r_c, r.rho_air, r.rho_water = p.cob_offset, p.r_c, p.rho_air, p.rho_water
        r.drag_linear[:], r.drag_angular[:] = p.drag_linear, p.drag_angular
        r.reach, r.rotor_blend, r.n_rotors = p.medium_reach, p.rotor_blend, p.n_rotors
        r.rotors[: p.n_rotors] = p.rotor_positions()
        r.media[: p.n_rotors] = p.rotor_media()

    def density(self, z: float) -> float:
        return float(density(self.record, z))

    def translational(
        self, state, vel: tuple[float, float, float] | None = None
    ) -> tuple[float, float, float]:
        """F(p), F(q), F(r) for a :class:`~controllers.base.State`, the drag at ``vel``
        (default: the measured velocity)."""
        vx, vy, vz = state.vel if vel is None else vel
        return tuple(float(f) for f in translational(self.record, state.pos[2], vx, vy, vz))  # type: ignore[return-value]

    def rotational(
        self,
        state,
        rates: tuple[float, float, float],
        rotor_momentum: float = 0.0,
        drag_rates: tuple[float, float, float] | None = None,
    ) -> tuple[float, float, float]:
        """F(alpha), F(beta), F(gamma) for a State and its Euler ``rates``, the drag at
        ``drag_rates`` (default: the measured rates)."""
        wa, wb, wg = rates if drag_rates is None else drag_rates
        a, b, _ = state.euler
        f = rotational(self.record, state.pos[2], a, b, *rates, rotor_momentum, wa, wb, wg)
        return tuple(float(x) for x in f)  # type: ignore[return-value]

    def layer_effectiveness(self, z: float, euler: tuple[float, float, float]) -> list[float]:
        out = np.zeros(self.params.n_rotors)
        layer_effectiveness(self.record, z, euler[0], euler[1], out)
        return out.tolist()
