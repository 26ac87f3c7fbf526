"""Backstepping (eqs. 7-16) and robust backstepping (eqs. 17-34) on all six channels."""

from __future__ import annotations

import numpy as np

from controllers.base import ControllerError, euler_rates, wrap
from controllers.cascade import A_MIN, MAX_TILT_AIR, MAX_TILT_WATER, thrust_and_tilt
from controllers.law import LawController, elapsed
from controllers.nominal import rotational, translational
from controllers.tuning import BacksteppingGains
from huauv_mj.core.jit import jitable
from huauv_mj.core.params import VehicleParams

__all__ = [
    "BACKSTEPPING_MEMORY",
    "BACKSTEPPING_PARAMS",
    "Backstepping",
    "RobustBackstepping",
    "backstepping_law",
]

BACKSTEPPING_PARAMS = np.dtype(
    [
        ("chan", "f8", (6, 5)),  # per channel x y z alpha beta gamma: k1 k2 k3 |lambda| phi
        ("robust", "i8"),  # the adaptive term of eq. 23 on (robust backstepping)
        ("drag_measured", "i8"),  # F(.)'s drag at the measured rates, not the reference's
        ("ref_rate_filter", "f8"),  # s
        ("max_tilt", "f8", 2),  # [air, water] rad
        ("a_min", "f8"),
        ("anti_windup", "i8"),  # conditional adaptation on x, y (an extension; 0: the paper's)
    ],
    align=True,
)
BACKSTEPPING_MEMORY = np.dtype(
    [
        ("lam", "f8", 6),  # the adaptive terms lambda (robust law only)
        ("e2", "f8", 6),
        ("t_prev", "f8"),
        ("started", "i8"),
        ("att_ref_prev", "f8", 3),
        ("has_att_prev", "i8"),
        ("att_rate_ref", "f8", 3),
        ("tilt_limited", "i8"),  # the last period's tilt reference was at its limit
    ],
    align=True,
)


@jitable
def _channel(p, mem, i, e1, de1, f, acc_d, dt, frozen=False):
    """One channel's input u (eq. 13, plus lambda of eq. 23 for the robust law; lambda held
    where ``frozen``)."""
    k1, k2, k3, bound, phi = p.chan[i, 0], p.chan[i, 1], p.chan[i, 2], p.chan[i, 3], p.chan[i, 4]
    e2 = de1 + k1 * e1
    mem.e2[i] = e2
    u = -f + acc_d - k2 * e2 - k1 * de1
    if p.robust and frozen:
        u += mem.lam[i]
    elif p.robust:
        if phi <= 0.0:
            drive = 1.0 if e2 > 0.0 else (-1.0 if e2 < 0.0 else 0.0)
        else:  # sat(e2 / phi)
            drive = e2 / phi
            drive = 1.0 if drive > 1.0 else (-1.0 if drive < -1.0 else drive)
        lam = mem.lam[i] - k3 * drive * dt
        lam = bound if lam > bound else (-bound if lam < -bound else lam)  # projection
        mem.lam[i] = lam
        u += lam
    return u


@jitable
def backstepping_law(p, mem, nm, s, ref, t, out):
    r"""Backstepping on x, y, z (eqs. 7-16) and alpha, beta, gamma (same construction), and
    with ``p.robust`` the robust law (:class:`RobustBackstepping`).

    For each channel ``x1' = x2``, ``x2' = F(x) + u`` with the nominal drift F of eqs. 34A-F:

    .. math::
        e_1 = x_1 - x_{1d},\quad e_2 = x_2 - \dot x_{1d} + k_1 e_1 \quad \text{(eq. 11)}

        u = -F(x) + \ddot x_{1d} - k_2 e_2 - k_1 \dot e_1 \quad \text{(eq. 13)}

    so that ``e2' = -k2 e2`` (eq. 14) and ``V = e1^2/2 + e2^2/2`` decreases (eqs. 15-16).
    F(.) is eqs. 34A-F without the rotor-momentum (gyroscopic) terms of 34D-E: the law passes
    ``rotor_momentum = 0``, since the rotor speeds follow from the allocation after the law
    (the plant keeps the gyroscopic torque; the README's deviations table gives the measured
    effect). Drag: the drag inside F(.) is evaluated at the *reference* velocity and the
    reference attitude rate (``drag="reference"``, the default): the law feeds forward the
    drag that the reference motion needs and leaves the measured drag alone, as the
    dissipative term it is. For a step the reference velocity is zero, so the translational
    drag is not fed forward at all. Underwater the feed-forward matters: turning at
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

    dt = elapsed(mem, t)
    z = s.pos[2]
    measured = p.drag_measured != 0
    vx, vy, vz = (
        (s.vel[0], s.vel[1], s.vel[2]) if measured else (ref.vel[0], ref.vel[1], ref.vel[2])
    )
    fx, fy, fz = translational(nm, z, vx, vy, vz)
    az = _channel(p, mem, 2, s.pos[2] - ref.pos[2], s.vel[2] - ref.vel[2], fz, ref.acc[2], dt)
    # conditional adaptation: x and y hold lambda while the cascade fades their loop out
    # (a_z < a_min) or while it held the tilt at its limit in the last period
    lateral_frozen = p.anti_windup != 0 and (az < p.a_min or mem.tilt_limited != 0)
    ax = _channel(
        p, mem, 0, s.pos[0] - ref.pos[0], s.vel[0] - ref.vel[0], fx, ref.acc[0], dt, lateral_frozen
    )
    ay = _channel(
        p, mem, 1, s.pos[1] - ref.pos[1], s.vel[1] - ref.vel[1], fy, ref.acc[1], dt, lateral_frozen
    )
    alpha, beta = s.euler[0], s.euler[1]
    max_tilt = p.max_tilt[0 if z >= 0.0 else 1]
    thrust, a_ref, b_ref = thrust_and_tilt(
        ax, ay, az, ref.yaw, alpha, beta, nm.mass, max_tilt, p.a_min
    )
    mem.tilt_limited = 1 if abs(a_ref) >= max_tilt or abs(b_ref) >= max_tilt else 0
    att = out.attitude_ref
    att[0], att[1], att[2] = a_ref, b_ref, ref.yaw
    rate_ref, prev = mem.att_rate_ref, mem.att_ref_prev
    if mem.has_att_prev and dt > 0.0 and p.ref_rate_filter > 0.0:
        # alpha_1d' by a filtered finite difference of the cascade's reference
        blend = dt / (dt + p.ref_rate_filter)
        for j in range(3):
            raw = wrap(att[j] - prev[j]) / dt
            rate_ref[j] += blend * (raw - rate_ref[j])
    prev[0], prev[1], prev[2] = att[0], att[1], att[2]
    mem.has_att_prev = 1
    ad, bd, gd = euler_rates(alpha, beta, s.omega[0], s.omega[1], s.omega[2])
    wa, wb, wg = (ad, bd, gd) if measured else (rate_ref[0], rate_ref[1], rate_ref[2])
    f_att = rotational(nm, z, alpha, beta, ad, bd, gd, 0.0, wa, wb, wg)
    rates = (ad, bd, gd)
    out.thrust = thrust
    for j in range(3):
        e1 = s.euler[j] - att[j]
        if j == 2:
            e1 = wrap(e1)
        u = _channel(p, mem, 3 + j, e1, rates[j] - rate_ref[j], f_att[j], 0.0, dt)
        out.moments[j] = nm.inertia[j] * u


class Backstepping(LawController):
    """Backstepping (:func:`backstepping_law`), gains from
    :class:`~controllers.tuning.BacksteppingGains`."""

    name = "backstepping"
    robust = False
    law = staticmethod(backstepping_law)
    PARAMS, MEMORY = BACKSTEPPING_PARAMS, BACKSTEPPING_MEMORY

    def __init__(
        self,
        params: VehicleParams | None = None,
        gains: BacksteppingGains | None = None,
        max_tilt: float = MAX_TILT_AIR,
        max_tilt_water: float = MAX_TILT_WATER,
        drag: str = "reference",
        ref_rate_filter: float = 0.02,
        anti_windup: bool = False,
    ) -> None:
        if drag not in ("reference", "measured"):
            raise ControllerError(f"drag must be 'reference' or 'measured', got {drag!r}")
        if not isinstance(anti_windup, bool):
            raise ControllerError(f"anti_windup must be True or False, got {anti_windup!r}")
        self.anti_windup = anti_windup
        super().__init__(params)
        self.gains = gains or BacksteppingGains()
        self.max_tilt = max_tilt
        self.max_tilt_water = max_tilt_water
        self.drag = drag
        self.ref_rate_filter = ref_rate_filter
        self.configure()
        self.reset()

    def fill(self, p) -> None:
        g = self.gains
        pos = (g.k1_pos, g.k2_pos, g.k3_pos, g.lambda_max_pos, g.boundary_pos)
        att = (g.k1_att, g.k2_att, g.k3_att, g.lambda_max_att, g.boundary_att)
        p.chan[:] = (pos,) * 3 + (att,) * 3
        p.robust = int(self.robust)
        p.drag_measured = int(self.drag == "measured")
        p.ref_rate_filter = self.ref_rate_filter
        p.max_tilt[:] = (self.max_tilt, self.max_tilt_water)
        p.a_min = A_MIN
        p.anti_windup = int(self.anti_windup)

    @property
    def lam(self) -> np.ndarray:
        """The adaptive terms lambda, per channel x y z alpha beta gamma."""
        return self.memory[0].lam

    @property
    def e2(self) -> np.ndarray:
        """The second error e2 of each channel at the last update (eq. 11)."""
        return self.memory[0].e2


class RobustBackstepping(Backstepping):
    r"""Robust backstepping (eqs. 17-34): backstepping plus a sign-driven adaptive term.

    With a matched uncertainty, ``x2' = F(x) + u + Lambda`` (eq. 17B), and

    .. math::
        u = -F(x) + \ddot x_{1d} - k_2 e_2 - k_1 \dot e_1 + \lambda,\qquad
        \dot\lambda = -k_3\,\mathrm{sign}(e_2) \quad \text{(eq. 23, docs/paper-reading.md corr. 8)}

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


class RobustAntiWindup(RobustBackstepping):
    """Robust backstepping with conditional adaptation: an extension, not the paper's law.

    lambda_x and lambda_y are held (lambda' = 0) while their loop is faded out by the cascade
    (the vertical demand a_z below ``a_min``, so the tilt reference is scaled towards zero) or
    while the tilt reference sat at its limit in the last period: the adaptive term then
    integrates an error that the loop cannot act on, and winds up to lambda_max. The altitude
    and attitude channels adapt as in eq. 23: their actuation limits act downstream, in the
    allocator, which does not report back to the law. ``anti_windup=False`` (every other
    controller) is eq. 23 exactly.
    """

    name = "robust-aw"

    def __init__(self, params: VehicleParams | None = None, **kwargs: object) -> None:
        kwargs.setdefault("anti_windup", True)
        super().__init__(params, **kwargs)  # type: ignore[arg-type]
