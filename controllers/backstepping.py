"""Backstepping (eqs. 7-16) and robust backstepping (eqs. 17-34) on all six channels."""

from __future__ import annotations

import math

from controllers.base import ControllerError, Reference, State, Wrench, euler_rates
from controllers.cascade import thrust_and_tilt
from controllers.nominal import NominalModel
from controllers.tuning import BacksteppingGains
from huauv_mj.params import VehicleParams

__all__ = ["Backstepping", "RobustBackstepping"]


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class Backstepping:
    r"""Backstepping on x, y, z (eqs. 7-16) and alpha, beta, gamma (same construction).

    For each channel ``x1' = x2``, ``x2' = F(x) + u`` with the nominal drift F of eqs. 34A-F:

    .. math::
        e_1 = x_1 - x_{1d},\quad e_2 = x_2 - \dot x_{1d} + k_1 e_1 \quad \text{(eq. 11)}

        u = -F(x) + \ddot x_{1d} - k_2 e_2 - k_1 \dot e_1 \quad \text{(eq. 13)}

    so that ``e2' = -k2 e2`` (eq. 14) and ``V = e1^2/2 + e2^2/2`` decreases (eqs. 15-16).
    Drag. F(.) keeps every term of eqs. 34A-F, but the drag inside it is evaluated at the
    *reference* velocity and the reference attitude rate (``drag="reference"``, the default):
    the law feeds forward the drag that the reference motion needs and leaves the measured
    drag alone, as the dissipative term it is. Underwater the feed-forward matters: turning at
    0.3 rad/s costs about 15 rad/s^2 against water's angular drag.
    Cancelling the measured drag (``drag="measured"``, the paper's literal reading)
    destabilises the sampled loop underwater: water's angular drag decays a 1 rad/s rotation
    in about 6 ms, faster than the 10 ms control period, so its cancellation arrives a period
    late and acts as negative damping.

    The position laws give the accelerations (T_p, T_q, T_r) that the cascade turns into the
    thrust and alpha_ref, beta_ref; the attitude laws give angular accelerations, and the
    moments are I u. Gains: k1 = 2, k2 = 3 on position and altitude (section 5); k1 = 15,
    k2 = 25 on attitude (faster, see :mod:`controllers.tuning`). The attitude reference's
    rate alpha_1d' is the cascade reference differenced and low-passed (``ref_rate_filter``
    = 20 ms); its second derivative is taken as 0.
    """

    name = "backstepping"
    robust = False

    def __init__(
        self,
        params: VehicleParams | None = None,
        gains: BacksteppingGains | None = None,
        max_tilt: float = math.radians(35.0),
        max_tilt_water: float = math.radians(20.0),
        drag: str = "reference",
        ref_rate_filter: float = 0.02,
    ) -> None:
        if drag not in ("reference", "measured"):
            raise ControllerError(f"drag must be 'reference' or 'measured', got {drag!r}")
        self.model = NominalModel(params)
        self.gains = gains or BacksteppingGains()
        self.max_tilt = max_tilt
        self.max_tilt_water = max_tilt_water
        self.drag = drag
        self.ref_rate_filter = ref_rate_filter
        g = self.gains
        pos = (g.k1_pos, g.k2_pos, g.k3_pos, g.lambda_max_pos, g.boundary_pos)
        att = (g.k1_att, g.k2_att, g.k3_att, g.lambda_max_att, g.boundary_att)
        self._chan = (pos,) * 3 + (att,) * 3  # per channel: k1, k2, k3, |lambda| bound, phi
        self.reset()

    def reset(self) -> None:
        self.lam = [0.0] * 6  # adaptive terms lambda (robust law only)
        self.e2 = [0.0] * 6
        self._t_prev: float | None = None
        self.last_attitude_ref = (0.0, 0.0, 0.0)
        self._att_ref_prev: tuple[float, float, float] | None = None
        self._att_rate_ref = [0.0, 0.0, 0.0]

    def _channel(self, i: int, e1: float, de1: float, f: float, acc_d: float, dt: float) -> float:
        k1, k2, k3, bound, phi = self._chan[i]
        e2 = de1 + k1 * e1
        self.e2[i] = e2
        u = -f + acc_d - k2 * e2 - k1 * de1
        if self.robust:
            if phi <= 0.0:
                drive = 1.0 if e2 > 0.0 else (-1.0 if e2 < 0.0 else 0.0)
            else:  # sat(e2 / phi)
                drive = e2 / phi
                drive = 1.0 if drive > 1.0 else (-1.0 if drive < -1.0 else drive)
            lam = self.lam[i] - k3 * drive * dt
            lam = bound if lam > bound else (-bound if lam < -bound else lam)  # projection
            self.lam[i] = lam
            u += lam
        return u

    def update(self, state: State, ref: Reference, t: float) -> Wrench:
        p = self.model.params
        dt = 0.0 if self._t_prev is None else max(t - self._t_prev, 0.0)
        self._t_prev = t
        measured = self.drag == "measured"
        f_pos = self.model.translational(state, None if measured else ref.vel)
        acc = [
            self._channel(
                i,
                state.pos[i] - ref.pos[i],
                state.vel[i] - ref.vel[i],
                f_pos[i],
                ref.acc[i],
                dt,
            )
            for i in range(3)
        ]
        thrust, a_ref, b_ref = thrust_and_tilt(
            (acc[0], acc[1], acc[2]),
            ref.yaw,
            state.euler,
            p.mass,
            self.max_tilt if state.pos[2] >= 0.0 else self.max_tilt_water,
        )
        self.last_attitude_ref = att_ref = (a_ref, b_ref, ref.yaw)
        if self._att_ref_prev is not None and dt > 0.0 and self.ref_rate_filter > 0.0:
            # alpha_1d' by a filtered finite difference of the cascade's reference
            blend = dt / (dt + self.ref_rate_filter)
            for j in range(3):
                raw = _wrap(att_ref[j] - self._att_ref_prev[j]) / dt
                self._att_rate_ref[j] += blend * (raw - self._att_rate_ref[j])
        self._att_ref_prev = att_ref
        rates = euler_rates(state.euler, state.omega)
        f_att = self.model.rotational(
            state, rates, drag_rates=None if measured else tuple(self._att_rate_ref)
        )
        moments = []
        for j in range(3):
            e1 = state.euler[j] - self.last_attitude_ref[j]
            if j == 2:
                e1 = _wrap(e1)
            de1 = rates[j] - self._att_rate_ref[j]
            u = self._channel(3 + j, e1, de1, f_att[j], 0.0, dt)
            moments.append(p.inertia[j] * u)
        return Wrench(thrust, (moments[0], moments[1], moments[2]))


class RobustBackstepping(Backstepping):
    r"""Robust backstepping (eqs. 17-34): backstepping plus a sign-driven adaptive term.

    With a matched uncertainty, ``x2' = F(x) + u + Lambda`` (eq. 17B), and

    .. math::
        u = -F(x) + \ddot x_{1d} - k_2 e_2 - k_1 \dot e_1 + \lambda,\qquad
        \dot\lambda = -k_3\,\mathrm{sign}(e_2) \quad \text{(eq. 23, READING.md corr. 8)}

    so ``e2' = -k2 e2 + mu`` with ``mu = Lambda + lambda`` and ``mu' = -k3 sign(e2) +
    Lambda'`` (eq. 25): for ``k3 >= |Lambda'|`` lambda converges to -Lambda and the
    uncertainty is cancelled. Paper gains k1 = 2, k2 = 3, k3 = 1.5 on position and altitude;
    on attitude k3 = 1.5 (>= |Lambda'| = 0.2). |lambda| is projected onto ``lambda_max``.
    On position, sign(e2) is smoothed to sat(e2 / phi) with a thin boundary layer phi =
    0.02 m/s (:class:`~controllers.tuning.BacksteppingGains` gives the search); phi = 0
    recovers eq. 23 exactly.
    """

    name = "robust"
    robust = True
