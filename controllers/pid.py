"""Gain-scheduled cascade PID with gravity and buoyancy compensation (eqs. 6A/6B)."""

from __future__ import annotations

import numpy as np

from controllers.base import euler_rates, wrap
from controllers.cascade import A_MIN, MAX_TILT_AIR, MAX_TILT_WATER, thrust_and_tilt
from controllers.law import LawController, elapsed
from controllers.nominal import density
from controllers.tuning import PIDSchedule, default_pid
from huauv_mj.core.jit import jitable
from huauv_mj.core.params import VehicleParams

__all__ = ["PID", "PID_MEMORY", "PID_PARAMS", "pid_law"]

# per medium, [0] air (z >= 0) and [1] water (z < 0) (eq. 6B)
PID_PARAMS = np.dtype(
    [
        ("kp_pos", "f8", (2, 3)),
        ("ki_pos", "f8", (2, 3)),
        ("kd_pos", "f8", (2, 3)),
        ("kp_att", "f8", (2, 3)),
        ("ki_att", "f8", (2, 3)),
        ("kd_att", "f8", (2, 3)),
        ("i_limit_pos", "f8", 2),
        ("i_limit_att", "f8", 2),
        ("max_tilt", "f8", 2),  # [air, water] rad
        ("a_min", "f8"),
    ],
    align=True,
)
INTEGRATOR_BAND = 10.0  # an integrator runs while |e| < this x its limit / Kp
KP_FLOOR = 1e-9  # the Kp the band is divided by, at least

PID_MEMORY = np.dtype(
    [("int_pos", "f8", 3), ("int_att", "f8", 3), ("t_prev", "f8"), ("started", "i8")],
    align=True,
)


@jitable
def _integrate(store, i, e, dt, ki, limit):
    """Clamping anti-windup: store[i] += e dt, within +-limit / ki; returns ki store[i]."""
    if ki <= 0.0:
        store[i] = 0.0
        return 0.0
    bound = limit / ki
    x = store[i] + e * dt
    x = bound if x > bound else (-bound if x < -bound else x)
    store[i] = x
    return ki * x


@jitable
def _position(p, mem, s, ref, w, i, dt):
    e = s.pos[i] - ref.pos[i]
    de = s.vel[i] - ref.vel[i]
    kp, limit = p.kp_pos[w, i], p.i_limit_pos[w]
    e_int = e if abs(e) < INTEGRATOR_BAND * limit / (KP_FLOOR if KP_FLOOR > kp else kp) else 0.0
    integ = _integrate(mem.int_pos, i, e_int, dt, p.ki_pos[w, i], limit)
    return ref.acc[i] - kp * e - p.kd_pos[w, i] * de - integ


@jitable
def _attitude(p, mem, e, rate, w, j, dt):
    kp, limit = p.kp_att[w, j], p.i_limit_att[w]
    e_int = e if abs(e) < INTEGRATOR_BAND * limit / (KP_FLOOR if KP_FLOOR > kp else kp) else 0.0
    integ = _integrate(mem.int_att, j, e_int, dt, p.ki_att[w, j], limit)
    return -kp * e - p.kd_att[w, j] * rate - integ


@jitable
def pid_law(p, mem, nm, s, ref, t, out):
    r"""Cascade PID, eq. 6A with the gain schedule of eq. 6B.

    Outer loop, per position axis i (x, y, z), with e = measured - reference:

    .. math:: a_i = \ddot x_{d,i} - K_{P,i} e_i - K_{D,i} \dot e_i - K_{I,i} \int e_i\,dt

    plus the gravity and buoyancy feed-forward (m - rho(z) V) g / m on z. The cascade
    (:func:`~controllers.cascade.thrust_and_tilt`) turns (a_x, a_y, a_z) into the thrust T
    and the references alpha_ref, beta_ref. Inner loop, per attitude angle:

    .. math:: \tau_j = I_j (-K_{P,j} e_j - K_{D,j} \dot e_j - K_{I,j} \int e_j\,dt)

    [P], [D], [I] are the water gains for z < 0 and the air gains for z >= 0 (eq. 6B).
    Anti-windup: each integrator is clamped so that its term stays within ``i_limit``, and it
    integrates only while its error is inside a band (10x the limit over Kp), so large steps
    do not charge it.
    """
    dt = elapsed(mem, t)
    z = s.pos[2]
    w = 0 if z >= 0.0 else 1
    ax = _position(p, mem, s, ref, w, 0, dt)
    ay = _position(p, mem, s, ref, w, 1, dt)
    az = _position(p, mem, s, ref, w, 2, dt)
    az += (nm.mass - density(nm, z) * nm.volume) * nm.gravity / nm.mass
    alpha, beta = s.euler[0], s.euler[1]
    thrust, a_ref, b_ref = thrust_and_tilt(
        ax, ay, az, ref.yaw, alpha, beta, nm.mass, p.max_tilt[w], p.a_min
    )
    out.attitude_ref[0], out.attitude_ref[1], out.attitude_ref[2] = a_ref, b_ref, ref.yaw
    rates = euler_rates(alpha, beta, s.omega[0], s.omega[1], s.omega[2])
    out.thrust = thrust
    for j in range(3):
        e = s.euler[j] - out.attitude_ref[j]
        if j == 2:
            e = wrap(e)
        out.moments[j] = nm.inertia[j] * _attitude(p, mem, e, rates[j], w, j, dt)


class PID(LawController):
    """Cascade PID (:func:`pid_law`), with the matched-pole gains of
    :func:`~controllers.tuning.default_pid` unless ``gains`` are given."""

    name = "pid"
    law = staticmethod(pid_law)
    PARAMS, MEMORY = PID_PARAMS, PID_MEMORY

    def __init__(
        self,
        params: VehicleParams | None = None,
        gains: PIDSchedule | None = None,
        max_tilt: float = MAX_TILT_AIR,
        max_tilt_water: float = MAX_TILT_WATER,
    ) -> None:
        super().__init__(params)
        self.gains = gains or default_pid(self.model.params)
        self.max_tilt = max_tilt
        self.max_tilt_water = max_tilt_water
        self.configure()
        self.reset()

    def fill(self, p) -> None:
        for w, g in enumerate((self.gains.air, self.gains.water)):
            p.kp_pos[w], p.ki_pos[w], p.kd_pos[w] = g.kp_pos, g.ki_pos, g.kd_pos
            p.kp_att[w], p.ki_att[w], p.kd_att[w] = g.kp_att, g.ki_att, g.kd_att
            p.i_limit_pos[w], p.i_limit_att[w] = g.i_limit_pos, g.i_limit_att
        p.max_tilt[:] = (self.max_tilt, self.max_tilt_water)
        p.a_min = A_MIN
