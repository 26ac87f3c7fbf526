"""A wave-aware crossing: robust backstepping that measures the local surface.

The paper's laws switch medium on the CoM's height z against the calm surface z = 0, and
chase their lateral set point through the crossing, where the water's orbital motion and the
surface's slope push the vehicle about and their adaptive terms integrate a buoyancy the
nominal model does not have. This law reads what a real vehicle can measure: the CoM's
height above the local surface h = z - eta(x, y, t) (``State.surface``, from a downward
range finder in air or a pressure sensor in water, with its noise). It also estimates the
surface's rate d(eta)/dt = v_z - dh/dt (h differenced and low-passed over ``rate_filter``,
:attr:`WaveAware.surface_rate`), which the phases below do not use: with the buoyant
octorotor there is no crossing to time (last paragraph).

With them it splits the crossing into two phases of the *local* surface:

- **wet**, while h < ``clearance`` (under the water, in it, or within ``clearance`` above
  it): it holds level, taking its own horizontal position and velocity as the lateral set
  point (so e_1 = e_2 = 0 on x and y, and eq. 13 asks for no tilt beyond the drift's
  cancellation), and it holds the adaptive terms lambda of eq. 23 (lambda' = 0), which would
  otherwise integrate the crossing's buoyancy and waves and release them in air;
- **dry**, once h >= ``clearance``: robust backstepping as the paper writes it, with three
  changes. Its lateral set point comes back from where the crossing left it at
  ``lateral_speed`` at most; its altitude set point stays ``clearance`` above the highest
  surface it has measured under it since it left the water (the wake draining off a crest
  does not pull it back); and while it has a tilt error its thrust stays at least
  ``thrust_floor`` m g (the full floor from a summed roll and pitch error of ``tilt_scale``).
  The floor is what keeps it upright: the octorotor leaves the water at 3-4 m/s, so the
  altitude loop asks for almost no thrust, and its upward-only aerial rotors then cannot
  give the moments that level it after the waves tilted it (the allocator saturates one
  rotor, which both tilts and lifts it). Its cascade fades the tilt out below
  ``a_min`` = 3 m/s^2 (robust backstepping: 0.5), so the lateral loop does not divide by a
  vanishing vertical demand.

The defaults were chosen among five candidates (the floor 0.4-0.8 m g, a_min 0.5-5 m/s^2,
tilt_scale 0.2-0.5 rad) on the takeoffs of ``huauv seas``' campaign seed 1 (20 draws at Hs
0.1, 0.3 and 0.5 m); the benchmark runs seed 0. Every candidate with a_min = 3 succeeded in
all 60 draws.

Diving (a set point under water), once a ``clearance`` under the local surface it is past
the crossing: the lateral set point comes back at ``lateral_speed`` and lambda adapts again,
as in the air after a takeoff (without it, the wet phase would hold it level wherever the
entry left it, and the dive would not hold its set point). The entry is not timed to the
waves: on the geometric twin the dives that fail do so at depth, in the orbit (which moves
the vehicle by a e^{-kd}, more than the benchmark's 0.2 m band in the larger seas), not at
the surface (:mod:`huauv_mj.experiments.seas`; docs/results.md).
"""

from __future__ import annotations

import math

import numpy as np

from controllers.backstepping import (
    BACKSTEPPING_MEMORY,
    BACKSTEPPING_PARAMS,
    RobustBackstepping,
    backstepping_law,
)
from controllers.base import ControllerError, check_gain
from controllers.tuning import BacksteppingGains
from huauv_mj.core.jit import jitable
from huauv_mj.core.params import VehicleParams

__all__ = ["WAVE_MEMORY", "WAVE_PARAMS", "WaveAware", "wave_law"]


def _extend(base: np.dtype, extra: list[tuple]) -> np.dtype:
    """``base``'s fields followed by ``extra``: a record the base law reads as its own."""
    return np.dtype([(n, base.fields[n][0]) for n in base.names] + extra, align=True)


WAVE_PARAMS = _extend(
    BACKSTEPPING_PARAMS,
    [
        ("clearance", "f8"),
        ("rate_filter", "f8"),
        ("lateral_speed", "f8"),
        ("thrust_floor", "f8"),
        ("tilt_scale", "f8"),
    ],  # fmt: skip
)
WAVE_MEMORY = _extend(
    BACKSTEPPING_MEMORY,
    [
        ("h_prev", "f8"),
        ("h_rate", "f8"),  # dh/dt, low-passed
        ("eta_rate", "f8"),  # the surface's rate under the vehicle, v_z - dh/dt
        ("eta_peak", "f8"),  # the highest surface measured under it since it left the water
        ("wave_started", "i8"),
        ("dry", "i8"),  # 1 in the dry phase
        ("anchor", "f8", 2),  # the lateral set point on its way back to the reference's
        ("lam_held", "f8", 6),
    ],
)


@jitable
def wave_law(p, mem, nm, s, ref, t, out):
    r"""The wave-aware crossing (module docstring): robust backstepping (eqs. 17-34,
    :func:`~controllers.backstepping.backstepping_law`) on a reference and adaptation
    shaped by the measured height above the local surface h:

    .. math::
        \text{wet } (h < h_c):\ x_{1d} = x,\ \dot x_{1d} = \dot x\ \text{(x, y)},\quad
        \dot\lambda = 0;\qquad
        \text{dry}:\ z_{d} \leftarrow \max(z_d,\ \hat\eta_{max} + h_c),\quad
        T \leftarrow \max\!\big(T,\ \min(1, (|e_\alpha| + |e_\beta|) / e_s)\, f m g\big)

    with :math:`\hat\eta = z - h` the surface measured under the vehicle. ``ref`` is the
    loop's scratch record: the law overwrites it.
    """
    dt = 0.0
    if mem.started:
        dt = t - mem.t_prev
        dt = 0.0 if 0.0 > dt else dt
    h = s.surface
    if h != h:  # no surface sensor: the calm surface z = 0
        h = s.pos[2]
    eta = s.pos[2] - h
    if mem.wave_started == 0:  # the first update: the set point and the surface as they are
        mem.anchor[0] = ref.pos[0]
        mem.anchor[1] = ref.pos[1]
        mem.eta_peak = eta
    elif dt > 0.0:
        blend = dt / (dt + p.rate_filter)
        mem.h_rate += blend * ((h - mem.h_prev) / dt - mem.h_rate)
    mem.h_prev = h
    mem.wave_started = 1
    mem.eta_rate = s.vel[2] - mem.h_rate
    # diving, once a clearance under the local surface: the dive's own "dry" side
    deep = ref.pos[2] < 0.0 and h < -p.clearance
    wet = h < p.clearance and not deep
    if wet:
        mem.dry = 0
        mem.eta_peak = eta
        for i in range(2):
            ref.pos[i], ref.vel[i], ref.acc[i] = s.pos[i], s.vel[i], 0.0
            mem.anchor[i] = s.pos[i]
        for i in range(6):
            mem.lam_held[i] = mem.lam[i]
    else:
        mem.dry = 1
        if not deep:
            mem.eta_peak = eta if eta > mem.eta_peak else mem.eta_peak
        ex, ey = ref.pos[0] - mem.anchor[0], ref.pos[1] - mem.anchor[1]
        dist = math.sqrt(ex * ex + ey * ey)
        step = p.lateral_speed * dt
        if dist > step and dist > 0.0:  # still on its way back: a ramp at lateral_speed
            ux, uy = ex / dist, ey / dist
            mem.anchor[0] += step * ux
            mem.anchor[1] += step * uy
            for i, u in ((0, ux), (1, uy)):
                ref.pos[i], ref.vel[i], ref.acc[i] = mem.anchor[i], p.lateral_speed * u, 0.0
        else:
            mem.anchor[0] = ref.pos[0]
            mem.anchor[1] = ref.pos[1]
        floor = mem.eta_peak + p.clearance
        if not deep and ref.pos[2] > 0.0 and ref.pos[2] < floor:
            ref.pos[2], ref.vel[2], ref.acc[2] = floor, 0.0, 0.0
    backstepping_law(p, mem, nm, s, ref, t, out)
    if not wet and ref.pos[2] > 0.0:  # keep the rotors' authority over a tilt error
        err = abs(s.euler[0] - out.attitude_ref[0]) + abs(s.euler[1] - out.attitude_ref[1])
        share = err / p.tilt_scale
        share = 1.0 if share > 1.0 else share
        least = share * p.thrust_floor * nm.mass * nm.gravity
        out.thrust = least if out.thrust < least else out.thrust
    if wet:
        for i in range(6):
            mem.lam[i] = mem.lam_held[i]


class WaveAware(RobustBackstepping):
    """The wave-aware crossing (:func:`wave_law`): robust backstepping's gains, and its
    surface phases. An extension, not the paper's law."""

    name = "wave"
    law = staticmethod(wave_law)
    PARAMS, MEMORY = WAVE_PARAMS, WAVE_MEMORY

    def __init__(
        self,
        params: VehicleParams | None = None,
        gains: BacksteppingGains | None = None,
        clearance: float = 0.3,
        rate_filter: float = 0.05,
        lateral_speed: float = 0.5,
        thrust_floor: float = 0.6,
        tilt_scale: float = 0.2,
        a_min: float = 3.0,
        **kwargs: object,
    ) -> None:
        positive = {"clearance": clearance, "rate_filter": rate_filter,
                    "lateral_speed": lateral_speed, "tilt_scale": tilt_scale}  # fmt: skip
        for label, value in positive.items():
            check_gain(label, value)
            if value <= 0:
                raise ControllerError(f"{label} must be > 0, got {value!r}")
        check_gain("thrust_floor", thrust_floor)
        check_gain("a_min", a_min)
        self.clearance, self.rate_filter, self.lateral_speed = clearance, rate_filter, lateral_speed
        self.thrust_floor, self.tilt_scale, self.a_min = thrust_floor, tilt_scale, a_min
        super().__init__(params, gains, **kwargs)  # type: ignore[arg-type]

    def fill(self, p) -> None:
        super().fill(p)
        p.clearance, p.rate_filter = self.clearance, self.rate_filter
        p.lateral_speed, p.thrust_floor = self.lateral_speed, self.thrust_floor
        p.tilt_scale = self.tilt_scale
        p.a_min = self.a_min

    @property
    def surface_rate(self) -> float:
        """The surface's rate under the vehicle at the last update [m/s]."""
        return float(self.memory[0].eta_rate)
