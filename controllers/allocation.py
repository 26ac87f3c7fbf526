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


def _spread(v: np.ndarray) -> float:
    return float(v.max() - v.min())


class Allocator:
    """Wrench to rotor thrusts for the two-layer octorotor."""

    def __init__(
        self, params: VehicleParams | None = None, min_effectiveness: float = 0.25
    ) -> None:
        self.params = p = params or VehicleParams()
        pos = np.array(p.rotor_positions())
        yaw = np.array(p.yaw_ratios())
        # rows: thrust, roll, pitch, yaw; columns: rotors 1-8
        self.mix_matrix = np.vstack([np.ones(8), pos[:, 1], -pos[:, 0], yaw])
        self._inv = [np.linalg.inv(self.mix_matrix[:, s]) for s in (slice(0, 4), slice(4, 8))]
        ranges = p.thrust_ranges()
        self.low = np.array([r[0] for r in ranges])
        self.high = np.array([r[1] for r in ranges])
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
        """Rotor thrusts 1-8 [N] for ``wrench`` at altitude ``z``."""
        w = self.air_share(z)
        eff = np.ones(8) if effectiveness is None else np.asarray(effectiveness, dtype=float)
        scale = 1.0 / np.maximum(eff, self.min_effectiveness)
        out = np.zeros(8)
        request = np.array([wrench.thrust, *wrench.moments])
        for layer, share in ((0, w), (1, 1.0 - w)):
            if share <= 0.0:
                continue
            s = slice(4 * layer, 4 * layer + 4)
            out[s] = self._saturate(
                share * request, self._inv[layer], scale[s], self.low[s], self.high[s]
            )
        return out

    @staticmethod
    def _saturate(
        req: np.ndarray, inv: np.ndarray, scale: np.ndarray, lo: np.ndarray, hi: np.ndarray
    ) -> np.ndarray:
        f_thrust = inv[:, 0] * scale  # per newton of collective thrust
        f_rp = (inv[:, 1] * req[1] + inv[:, 2] * req[2]) * scale
        f_yaw = inv[:, 3] * req[3] * scale
        room = float(np.min(hi - lo))
        k_rp = 1.0
        if _spread(f_rp) > room:
            k_rp = room / _spread(f_rp)
        f_att = k_rp * f_rp
        if _spread(f_att + f_yaw) > room:
            a, b = 0.0, 1.0  # bisection on the yaw scale; spread is convex in it
            for _ in range(30):
                mid = 0.5 * (a + b)
                a, b = (mid, b) if _spread(f_att + mid * f_yaw) <= room else (a, mid)
            f_att = f_att + a * f_yaw
        else:
            f_att = f_att + f_yaw
        t_lo = float(np.max((lo - f_att) / f_thrust))
        t_hi = float(np.min((hi - f_att) / f_thrust))
        thrust = min(max(req[0], t_lo), t_hi) if t_lo <= t_hi else 0.5 * (t_lo + t_hi)
        return np.clip(f_att + thrust * f_thrust, lo, hi)
