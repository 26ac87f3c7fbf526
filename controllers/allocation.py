"""Control allocation: a (thrust, roll, pitch, yaw) wrench becomes eight rotor thrusts.

Mixing (eqs. 4-A/4-B with docs/paper-reading.md's correction 3): for a layer with rotors at body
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

from controllers.base import Wrench, py_max, py_min, records
from controllers.nominal import MAX_ROTORS
from huauv_mj.core.jit import jitable
from huauv_mj.core.params import VehicleParams

__all__ = ["ALLOCATOR", "Allocator", "allocate"]

ALLOCATOR = np.dtype(
    [
        ("layers", "i8"),  # 2: the octorotor's aerial and screw layers; 1: one layer
        ("inv", "f8", (2, 4, 4)),  # per layer: the inverse of its 4x4 mixing matrix
        ("room", "f8", 2),  # per layer: the narrowest rotor range
        ("lo", "f8", MAX_ROTORS),
        ("hi", "f8", MAX_ROTORS),  # each rotor's command range
        ("handover", "f8"),  # w(z)'s half-width [m]
        ("min_effectiveness", "f8"),
    ],
    align=True,
)


YAW_BISECTION_STEPS = 30  # halvings of the yaw scale: 2^-30 of the yaw request


@jitable
def air_share(a, z):
    """w(z): the aerial layer's share of the wrench."""
    x = (z + a.handover) / (2.0 * a.handover)
    x = py_min(py_max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


@jitable
def _spread(v, n):
    """max - min of v[:n], as Python's max and min find them (the first of equals)."""
    hi, lo = v[0], v[0]
    for i in range(1, n):
        if v[i] > hi:
            hi = v[i]
        if v[i] < lo:
            lo = v[i]
    return hi - lo


@jitable
def _layer(a, layer, r0, r1, r2, r3, scale, out):
    """One layer's four thrusts into out[4 layer : 4 layer + 4] for the request (r0..r3),
    each rotor's command divided by its effectiveness (``scale`` its inverse)."""
    inv, base = a.inv[layer], 4 * layer
    full = True
    for i in range(4):
        full = full and scale[base + i] == 1.0
    if full and _unsaturated(a, layer, r0, r1, r2, r3, out):
        return
    f_thrust = np.empty(4)
    f_rp = np.empty(4)
    f_yaw = np.empty(4)
    f_att = np.empty(4)
    for i in range(4):
        k = scale[base + i]
        f_thrust[i] = inv[i, 0] * k
        f_rp[i] = (inv[i, 1] * r1 + inv[i, 2] * r2) * k
        f_yaw[i] = inv[i, 3] * r3 * k
    room = a.room[layer]
    spread = _spread(f_rp, 4)
    if spread > room:
        for i in range(4):
            f_rp[i] = room / spread * f_rp[i]
    for i in range(4):
        f_att[i] = f_rp[i] + f_yaw[i]
    if _spread(f_att, 4) > room:
        lo_s, hi_s = 0.0, 1.0  # bisection on the yaw scale; spread is convex in it
        for _ in range(YAW_BISECTION_STEPS):
            mid = 0.5 * (lo_s + hi_s)
            for i in range(4):
                f_att[i] = f_rp[i] + mid * f_yaw[i]
            if _spread(f_att, 4) <= room:
                lo_s = mid
            else:
                hi_s = mid
        for i in range(4):
            f_att[i] = f_rp[i] + lo_s * f_yaw[i]
    t_lo = (a.lo[base] - f_att[0]) / f_thrust[0]
    t_hi = (a.hi[base] - f_att[0]) / f_thrust[0]
    for i in range(1, 4):
        low = (a.lo[base + i] - f_att[i]) / f_thrust[i]
        high = (a.hi[base + i] - f_att[i]) / f_thrust[i]
        t_lo = low if low > t_lo else t_lo
        t_hi = high if high < t_hi else t_hi
    thrust = py_min(py_max(r0, t_lo), t_hi) if t_lo <= t_hi else 0.5 * (t_lo + t_hi)
    for i in range(4):
        out[base + i] = py_min(
            py_max(f_att[i] + thrust * f_thrust[i], a.lo[base + i]), a.hi[base + i]
        )


@jitable
def _unsaturated(a, layer, r0, r1, r2, r3, out):
    """The common case, at full effectiveness: where no limit acts, each thrust is the
    mixing inverse's f_rp + f_yaw + r0 f_thrust, written directly (True); False where any
    limit would act, for :func:`_layer`'s priority rules to decide."""
    inv, base, room = a.inv[layer], 4 * layer, a.room[layer]
    f = np.empty(4)
    for i in range(4):
        f[i] = inv[i, 1] * r1 + inv[i, 2] * r2
    if _spread(f, 4) > room:
        return False
    for i in range(4):
        f[i] = f[i] + inv[i, 3] * r3
    if _spread(f, 4) > room:
        return False
    for i in range(4):
        f[i] = f[i] + r0 * inv[i, 0]
        if f[i] < a.lo[base + i] or f[i] > a.hi[base + i]:
            return False
    for i in range(4):
        out[base + i] = f[i]
    return True


@jitable
def allocate(a, thrust, m0, m1, m2, z, eff, out):
    """Rotor commands into out[:4 layers] for the wrench (thrust, m0, m1, m2) at altitude
    ``z``, with each rotor's expected effectiveness ``eff`` (floored at
    ``min_effectiveness``); see the module docstring for the layers and the saturation."""
    n = 4 * a.layers
    floor = a.min_effectiveness
    scale = np.empty(MAX_ROTORS)
    for i in range(n):
        e = eff[i]
        scale[i] = 1.0 / (e if e > floor else floor)
        out[i] = 0.0
    if a.layers == 1:  # one layer, in every medium
        _layer(a, 0, thrust, m0, m1, m2, scale, out)
        return
    w = air_share(a, z)
    for layer in range(2):
        share = w if layer == 0 else 1.0 - w
        if share > 0.0:
            _layer(a, layer, share * thrust, share * m0, share * m1, share * m2, scale, out)


class Allocator:
    """Wrench to rotor commands: the two-layer octorotor's, or a quadrotor's single layer
    (its four propellers take the whole wrench in both media; their effectiveness, the
    thrust per unit of throttle, is the medium's). Its numbers are one :data:`ALLOCATOR`
    record (``record``); :func:`allocate` does the work, in Python or compiled."""

    def __init__(
        self, params: VehicleParams | None = None, min_effectiveness: float = 0.25
    ) -> None:
        self.params = p = params or VehicleParams()
        pos = np.array(p.rotor_positions())
        yaw = np.array(p.yaw_ratios())
        # rows: thrust, roll, pitch, yaw; columns: the rotors
        self.mix_matrix = np.vstack([np.ones(len(pos)), pos[:, 1], -pos[:, 0], yaw])
        self._n = p.n_rotors
        layers = 1 if p.layout == "quadrotor" else 2
        ranges = p.thrust_ranges()
        self.low = np.array([r[0] for r in ranges])
        self.high = np.array([r[1] for r in ranges])
        self.handover = max(p.layer_height - p.rotor_blend, 0.01)
        self.min_effectiveness = min_effectiveness
        self.records = records(ALLOCATOR)
        r = self.record = self.records[0]
        r.layers, r.handover, r.min_effectiveness = layers, self.handover, min_effectiveness
        r.lo[: self._n], r.hi[: self._n] = self.low, self.high
        for layer in range(layers):
            s = slice(4 * layer, 4 * layer + 4)
            r.inv[layer] = np.linalg.inv(self.mix_matrix[:, s])
            r.room[layer] = min(h - lw for h, lw in zip(self.high[s], self.low[s]))

    def air_share(self, z: float) -> float:
        """w(z): the aerial layer's share of the wrench."""
        return float(air_share(self.record, z))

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
        eff = np.ones(MAX_ROTORS)
        if effectiveness is not None:
            eff[: self._n] = effectiveness
        out = np.zeros(MAX_ROTORS)
        m = wrench.moments
        allocate(self.record, wrench.thrust, m[0], m[1], m[2], z, eff, out)
        return out[: self._n]

    def allocate_list(
        self, wrench: Wrench, z: float, effectiveness: list[float] | None = None
    ) -> list[float]:
        """:meth:`allocate` as a plain list."""
        return self.allocate(wrench, z, effectiveness).tolist()
