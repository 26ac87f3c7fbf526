"""The controllers' own nominal model of the plant: the F(.) terms of eqs. 34A-F.

It is built from a :class:`~huauv_mj.params.VehicleParams` (Table 1 by default) and the
*measured* state only. It never reads the simulator, so a plant whose parameters differ from
the nominal ones is a genuine test of robustness.
"""

from __future__ import annotations

import math

from controllers.base import State
from huauv_mj.params import VehicleParams, medium_blend

__all__ = ["NominalModel"]


class NominalModel:
    """Nominal drift terms F(.) in acceleration units (m/s^2, rad/s^2)."""

    def __init__(self, params: VehicleParams | None = None) -> None:
        self.params = params or VehicleParams()
        self._rotors = self.params.rotor_positions()
        self._reach = self.params.medium_reach
        self._media = self.params.rotor_media()  # (in air, in water) per unit of command
        self._air = [a for a, _ in self._media]
        self._water = [w for _, w in self._media]

    def density(self, z: float) -> float:
        """rho(z) of eq. 5 at the measured altitude."""
        return self.params.density(z)

    def translational(
        self, state: State, vel: tuple[float, float, float] | None = None
    ) -> tuple[float, float, float]:
        """F(p), F(q), F(r) (eqs. 34A-C): drag per world axis, weight less buoyancy on z.

        The drag is evaluated at ``vel`` (default: the measured velocity).
        """
        p = self.params
        rho = self.density(state.pos[2])
        vx, vy, vz = state.vel if vel is None else vel
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        c = rho * speed / (2.0 * p.mass)
        dx, dy, dz = p.drag_linear
        f_z = -(p.mass - rho * p.volume) * p.gravity / p.mass - c * dz * vz
        return (-c * dx * vx, -c * dy * vy, f_z)

    def rotational(
        self,
        state: State,
        rates: tuple[float, float, float],
        rotor_momentum: float = 0.0,
        drag_rates: tuple[float, float, float] | None = None,
    ) -> tuple[float, float, float]:
        """F(alpha), F(beta), F(gamma) (eqs. 34D-F), with READING.md's corrections.

        The restoring term is buoyancy at the centre of buoyancy, rho V g d_e sin(.)
        (correction 5), divided by I_q in the beta equation (correction 2).
        ``rotor_momentum`` is the rotors' net angular momentum h along body z. The drag is
        evaluated at ``drag_rates`` (default: the measured rates).
        """
        p = self.params
        ip, iq, ir = p.inertia
        rho = self.density(state.pos[2])
        ad, bd, gd = rates
        a, b, _ = state.euler
        if drag_rates is None:
            drag_rates = rates
        wa, wb, wg = drag_rates
        eta = math.sqrt(wa * wa + wb * wb + wg * wg)  # no sum(): its rounding varies by version
        restoring = rho * p.volume * p.gravity * p.cob_offset
        dza, dzb, dzg = p.drag_angular
        f_a = (
            bd * gd * (iq - ir) / ip
            - rotor_momentum * bd / ip
            - restoring * math.sin(a) / ip
            - rho * dza * eta * drag_rates[0] / (2.0 * ip)
        )
        f_b = (
            ad * gd * (ir - ip) / iq
            + rotor_momentum * ad / iq
            - restoring * math.sin(b) / iq
            - rho * dzb * eta * drag_rates[1] / (2.0 * iq)
        )
        f_g = ad * bd * (ip - iq) / ir - rho * dzg * eta * drag_rates[2] / (2.0 * ir)
        return (f_a, f_b, f_g)

    def layer_effectiveness(self, z: float, euler: tuple[float, float, float]) -> list[float]:
        """Expected thrust per unit of command of each rotor at the measured pose: a rotor a
        fraction ``air`` in air delivers ``air g_air + (1 - air) g_water`` (octorotor: its
        aerial rotors (1, 0), its screws (0, 1); quadrotor: each medium's largest thrust)."""
        p = self.params
        if z > self._reach:
            return list(self._air)
        if z < -self._reach:
            return list(self._water)
        a, b, _ = euler
        # third row of R (body to world) for Z-Y-X angles: (-sin b, sin a cos b, cos a cos b)
        r20, r21, r22 = -math.sin(b), math.sin(a) * math.cos(b), math.cos(a) * math.cos(b)
        out = []
        for (x, y, zb), (ga, gw) in zip(self._rotors, self._media):
            air = medium_blend(z + r20 * x + r21 * y + r22 * zb, p.rotor_blend)
            out.append(air * ga + (1.0 - air) * gw)
        return out
