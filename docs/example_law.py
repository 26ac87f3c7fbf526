"""An example control law in the documented style (controllers.law): a PD cascade.

Written like the built-in laws, it is compiled with the control loop and runs at their speed
(``tests/test_laws.py`` measures it against the built-in PID in one run)::

    from huauv_mj.sim.simulation import Simulation
    sim = Simulation(controller=PDCascade(), reference=lambda t: Reference((0, 0, 2.0)))
    log = sim.run(10.0)
"""

from __future__ import annotations

import numpy as np

from controllers.base import euler_rates, wrap
from controllers.cascade import A_MIN, thrust_and_tilt
from controllers.law import LawController, jitable
from controllers.nominal import density

PD_PARAMS = np.dtype(
    [("kp_pos", "f8"), ("kd_pos", "f8"), ("kp_att", "f8"), ("kd_att", "f8"), ("max_tilt", "f8")]
)
PD_MEMORY = np.dtype([("updates", "i8")])


@jitable
def pd_law(p, mem, nm, s, ref, t, out):
    """a = x''_d - Kp (x - x_d) - Kd (x' - x'_d), plus (m - rho(z) V) g / m on z; the cascade
    gives the thrust and the tilt; tau_j = I_j (-Kp,att e_j - Kd,att e_j')."""
    mem.updates += 1
    ax = ref.acc[0] - p.kp_pos * (s.pos[0] - ref.pos[0]) - p.kd_pos * (s.vel[0] - ref.vel[0])
    ay = ref.acc[1] - p.kp_pos * (s.pos[1] - ref.pos[1]) - p.kd_pos * (s.vel[1] - ref.vel[1])
    az = ref.acc[2] - p.kp_pos * (s.pos[2] - ref.pos[2]) - p.kd_pos * (s.vel[2] - ref.vel[2])
    z = s.pos[2]
    az += (nm.mass - density(nm, z) * nm.volume) * nm.gravity / nm.mass
    thrust, a_ref, b_ref = thrust_and_tilt(
        ax, ay, az, ref.yaw, s.euler[0], s.euler[1], nm.mass, p.max_tilt, A_MIN
    )
    out.thrust = thrust
    out.attitude_ref[0], out.attitude_ref[1], out.attitude_ref[2] = a_ref, b_ref, ref.yaw
    rates = euler_rates(s.euler[0], s.euler[1], s.omega[0], s.omega[1], s.omega[2])
    for j in range(3):
        e = wrap(s.euler[j] - out.attitude_ref[j])
        out.moments[j] = nm.inertia[j] * (-p.kp_att * e - p.kd_att * rates[j])


class PDCascade(LawController):
    """The PD cascade with poles -2, -3 on position and -15, -25 on attitude."""

    name = "pd"
    law = staticmethod(pd_law)
    PARAMS, MEMORY = PD_PARAMS, PD_MEMORY

    def __init__(self, params=None) -> None:
        super().__init__(params)
        self.configure()

    def fill(self, p) -> None:
        p.kp_pos, p.kd_pos = 2.0 * 3.0, 2.0 + 3.0
        p.kp_att, p.kd_att = 15.0 * 25.0, 15.0 + 25.0
        p.max_tilt = 0.35
