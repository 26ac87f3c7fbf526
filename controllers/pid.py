"""Gain-scheduled cascade PID with gravity and buoyancy compensation (eqs. 6A/6B)."""

from __future__ import annotations

import math

from controllers.base import Reference, State, Wrench, euler_rates
from controllers.cascade import thrust_and_tilt
from controllers.nominal import NominalModel
from controllers.tuning import PIDSchedule, default_pid
from huauv_mj.params import VehicleParams

__all__ = ["PID"]


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class PID:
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

    name = "pid"

    def __init__(
        self,
        params: VehicleParams | None = None,
        gains: PIDSchedule | None = None,
        max_tilt: float = math.radians(35.0),
        max_tilt_water: float = math.radians(20.0),
    ) -> None:
        self.model = NominalModel(params)
        self.gains = gains or default_pid(self.model.params)
        self.max_tilt = max_tilt
        self.max_tilt_water = max_tilt_water
        self.reset()

    def reset(self) -> None:
        self._int_pos = [0.0, 0.0, 0.0]
        self._int_att = [0.0, 0.0, 0.0]
        self._t_prev: float | None = None
        self.last_attitude_ref = (0.0, 0.0, 0.0)

    @staticmethod
    def _integrate(
        store: list[float], i: int, e: float, dt: float, ki: float, limit: float
    ) -> float:
        if ki <= 0.0:
            store[i] = 0.0
            return 0.0
        bound = limit / ki
        x = store[i] + e * dt
        store[i] = x = bound if x > bound else (-bound if x < -bound else x)
        return ki * x

    def update(self, state: State, ref: Reference, t: float) -> Wrench:
        p = self.model.params
        dt = 0.0 if self._t_prev is None else max(t - self._t_prev, 0.0)
        self._t_prev = t
        z = state.pos[2]
        g = self.gains.select(z)

        acc = [0.0, 0.0, 0.0]
        for i in range(3):
            e = state.pos[i] - ref.pos[i]
            de = state.vel[i] - ref.vel[i]
            e_int = e if abs(e) < 10.0 * g.i_limit_pos / max(g.kp_pos[i], 1e-9) else 0.0
            integ = self._integrate(self._int_pos, i, e_int, dt, g.ki_pos[i], g.i_limit_pos)
            acc[i] = ref.acc[i] - g.kp_pos[i] * e - g.kd_pos[i] * de - integ
        acc[2] += p.hover_thrust(z) / p.mass
        thrust, a_ref, b_ref = thrust_and_tilt(
            (acc[0], acc[1], acc[2]),
            ref.yaw,
            state.euler,
            p.mass,
            self.max_tilt if z >= 0.0 else self.max_tilt_water,
        )
        self.last_attitude_ref = (a_ref, b_ref, ref.yaw)

        rates = euler_rates(state.euler, state.omega)
        moments = [0.0, 0.0, 0.0]
        for j in range(3):
            e = state.euler[j] - self.last_attitude_ref[j]
            if j == 2:
                e = _wrap(e)
            e_int = e if abs(e) < 10.0 * g.i_limit_att / max(g.kp_att[j], 1e-9) else 0.0
            integ = self._integrate(self._int_att, j, e_int, dt, g.ki_att[j], g.i_limit_att)
            u = -g.kp_att[j] * e - g.kd_att[j] * rates[j] - integ
            moments[j] = p.inertia[j] * u
        return Wrench(thrust, (moments[0], moments[1], moments[2]))
