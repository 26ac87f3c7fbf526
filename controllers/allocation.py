"""Control allocation: a (thrust, roll, pitch, yaw) wrench becomes eight rotor thrusts.

Mixing (eqs. 4-A/4-B with READING.md's correction 3): for a layer with rotors at body
positions (x_i, y_i) and yaw ratios k_i (reaction torque per newton),

    T = sum f_i,  tau_roll = sum y_i f_i,  tau_pitch = -sum x_i f_i,  tau_yaw = sum k_i f_i.

In the X layout, y_i = +-l/sqrt(2) and x_i = +-l/sqrt(2): the real lever arms.

Layer choice. The aerial layer takes the share w(z) of the wrench and the screw layer 1 - w,
with w a smoothstep of the measured CoM altitude over +-(layer_height - rotor_blend)
= +-0.03 m, where both layers' discs are fully in their media; each rotor's command is then
divided by its expected medium effectiveness (from the measured pose, floored at
``min_effectiveness``), so that the delivered wrench is the requested one.

Saturation, per layer, in priority order: (1) roll and pitch are scaled down together until
their rotor spread fits the range; (2) yaw is scaled down until it fits beside them; (3) the
collective thrust is moved to the nearest value that keeps every rotor in range. Attitude
authority is thus never traded for thrust; thrust is what gives way.
"""

from __future__ import annotations

import numpy as np

from controllers.base import Wrench
from huauv_mj.params import VehicleParams

__all__ = ["Allocator"]


def _spread(v: list[float]) -> float:
    return max(v) - min(v)


def _unsaturated(
    req: tuple[float, float, float, float],
    inv: tuple[tuple[float, float, float, float], ...],
    unit: list[float],
    lo: list[float],
    hi: list[float],
    room: float,
) -> list[float] | None:
    """The common case, unrolled: nothing saturates, so no priority rule changes anything.

    Computes the same expressions in the same order as :meth:`Allocator._saturate` (so the
    bits agree) and returns None whenever any of its limits would act.
    """
    r0, r1, r2, r3 = req
    a, b, c, d = inv
    p0, p1, p2, p3 = (
        a[1] * r1 + a[2] * r2,
        b[1] * r1 + b[2] * r2,
        c[1] * r1 + c[2] * r2,
        d[1] * r1 + d[2] * r2,
    )
    if max(p0, p1, p2, p3) - min(p0, p1, p2, p3) > room:
        return None
    q0, q1, q2, q3 = p0 + a[3] * r3, p1 + b[3] * r3, p2 + c[3] * r3, p3 + d[3] * r3
    if max(q0, q1, q2, q3) - min(q0, q1, q2, q3) > room:
        return None
    u0, u1, u2, u3 = unit
    out = [q0 + r0 * u0, q1 + r0 * u1, q2 + r0 * u2, q3 + r0 * u3]
    for f, lw, h in zip(out, lo, hi):
        if f < lw or f > h:
            return None
    return out


class Allocator:
    """Wrench to rotor commands: the two-layer octorotor's, or a quadrotor's single layer
    (its four propellers take the whole wrench in both media; their effectiveness, the
    thrust per unit of throttle, is the medium's)."""

    def __init__(
        self, params: VehicleParams | None = None, min_effectiveness: float = 0.25
    ) -> None:
        self.params = p = params or VehicleParams()
        pos = np.array(p.rotor_positions())
        yaw = np.array(p.yaw_ratios())
        # rows: thrust, roll, pitch, yaw; columns: rotors 1-8
        self.mix_matrix = np.vstack([np.ones(len(pos)), pos[:, 1], -pos[:, 0], yaw])
        self._slices = (slice(0, 4),) if p.layout == "quadrotor" else (slice(0, 4), slice(4, 8))
        self._n = p.n_rotors
        self._inv = [np.linalg.inv(self.mix_matrix[:, s]) for s in self._slices]
        ranges = p.thrust_ranges()
        self.low = np.array([r[0] for r in ranges])
        self.high = np.array([r[1] for r in ranges])
        self._inv_rows = [tuple(tuple(map(float, row)) for row in inv) for inv in self._inv]
        self._low, self._high = self.low.tolist(), self.high.tolist()
        # per newton of collective thrust, for a layer at full effectiveness (the usual case)
        self._unit = [[row[0] for row in inv] for inv in self._inv_rows]
        self._room = [
            min(h - lw for h, lw in zip(self._high[s], self._low[s])) for s in self._slices
        ]
        self.handover = max(p.layer_height - p.rotor_blend, 0.01)
        self.min_effectiveness = min_effectiveness

    def air_share(self, z: float) -> float:
        """w(z): the aerial layer's share of the wrench."""
        x = (z + self.handover) / (2.0 * self.handover)
        x = min(max(x, 0.0), 1.0)
        return x * x * (3.0 - 2.0 * x)

    def mix(self, thrusts: np.ndarray, effectiveness: np.ndarray | None = None) -> np.ndarray:
        """The wrench (T, roll, pitch, yaw) that rotor thrusts deliver."""
        f = np.asarray(thrusts, dtype=float)
        if effectiveness is not None:
            f = f * np.asarray(effectiveness, dtype=float)
        return self.mix_matrix @ f

    def allocate(
        self, wrench: Wrench, z: float, effectiveness: list[float] | None = None
    ) -> np.ndarray:
        """Rotor commands (octorotor: thrusts 1-8 [N]) for ``wrench`` at altitude ``z``."""
        return np.array(self.allocate_list(wrench, z, effectiveness))

    def allocate_list(
        self, wrench: Wrench, z: float, effectiveness: list[float] | None = None
    ) -> list[float]:
        """:meth:`allocate` as a plain list (the control loop's hot path)."""
        floor = self.min_effectiveness
        eff = [1.0] * self._n if effectiveness is None else effectiveness
        scale = [1.0 / (e if e > floor else floor) for e in eff]
        out = [0.0] * self._n
        moments = wrench.moments
        if self._n == 4:  # one layer, in every medium
            layers: tuple[tuple[int, float], ...] = ((0, 1.0),)
        else:
            w = self.air_share(z)
            layers = ((0, w), (1, 1.0 - w))
        for layer, share in layers:
            if share <= 0.0:
                continue
            s = slice(4 * layer, 4 * layer + 4)
            request = (
                share * wrench.thrust,
                share * moments[0],
                share * moments[1],
                share * moments[2],
            )
            k = scale[s]
            unit = self._unit[layer] if k == [1.0, 1.0, 1.0, 1.0] else None
            out[s] = self._saturate(
                request,
                self._inv_rows[layer],
                k,
                self._low[s],
                self._high[s],
                unit,
                self._room[layer],
            )
        return out

    @staticmethod
    def _saturate(
        req: tuple[float, float, float, float],
        inv: tuple[tuple[float, float, float, float], ...],
        scale: list[float],
        lo: list[float],
        hi: list[float],
        unit: list[float] | None = None,
        room: float | None = None,
    ) -> list[float]:
        """One layer's four thrusts; plain floats, since it runs at every control update."""
        r0, r1, r2, r3 = req
        if unit is not None and room is not None:
            fast = _unsaturated(req, inv, unit, lo, hi, room)
            if fast is not None:
                return fast
        if unit is None:  # per newton of collective thrust
            f_thrust = [row[0] * k for row, k in zip(inv, scale)]
            f_rp = [(row[1] * r1 + row[2] * r2) * k for row, k in zip(inv, scale)]
            f_yaw = [row[3] * r3 * k for row, k in zip(inv, scale)]
        else:  # all four at full effectiveness: scale is 1
            f_thrust = unit
            f_rp = [row[1] * r1 + row[2] * r2 for row in inv]
            f_yaw = [row[3] * r3 for row in inv]
        if room is None:
            room = min([h - lw for h, lw in zip(hi, lo)])
        spread = _spread(f_rp)
        if spread > room:
            f_rp = [room / spread * f for f in f_rp]
        if _spread([a + b for a, b in zip(f_rp, f_yaw)]) > room:
            a, b = 0.0, 1.0  # bisection on the yaw scale; spread is convex in it
            for _ in range(30):
                mid = 0.5 * (a + b)
                fits = _spread([x + mid * y for x, y in zip(f_rp, f_yaw)]) <= room
                a, b = (mid, b) if fits else (a, mid)
            f_att = [x + a * y for x, y in zip(f_rp, f_yaw)]
        else:
            f_att = [x + y for x, y in zip(f_rp, f_yaw)]
        t_lo = max([(lw - f) / ft for lw, f, ft in zip(lo, f_att, f_thrust)])
        t_hi = min([(h - f) / ft for h, f, ft in zip(hi, f_att, f_thrust)])
        thrust = min(max(r0, t_lo), t_hi) if t_lo <= t_hi else 0.5 * (t_lo + t_hi)
        return [min(max(f + thrust * ft, lw), h) for f, ft, lw, h in zip(f_att, f_thrust, lo, hi)]
