"""The paper's eqs. 1-2 as a plain numpy ODE, independent of MuJoCo (a second implementation).

State ``y = (p[3], v[3], q[4], eta[3])``: world position and velocity of the CoM, the
orientation quaternion (w, x, y, z) and the body angular velocity. With the rotor thrusts
``f`` (8 values, N) held constant:

    m v'   = R (0, 0, sum e_i f_i) - m g e_z + rho V g e_z - R (rho D_P |v| (R^T v) / 2) + m Lambda
    I eta' = sum r_i x (0, 0, e_i f_i) + sum k_i e_i f_i e_z + r_cob x R^T (rho V g e_z)
             - eta x (I eta) - eta x (h e_z) - rho D_zeta |eta| eta / 2 + I Lambda
    q'     = q (x) (0, eta) / 2

It is the rigid-body form of eqs. 1-2 with docs/paper-reading.md's corrections (buoyancy at the
centre of buoyancy, real lever arms, torques without the stray I), true quadratic drag and classic
RK4. The MuJoCo simulation must agree with it: ``tests/test_ode.py``.
"""

from __future__ import annotations

import numpy as np

from huauv_mj.core.params import VehicleParams, density, medium_blend

__all__ = ["PaperODE"]


def _rotation(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class PaperODE:
    """RK4 integration of the HUAUV's rigid-body equations with the fluid terms."""

    def __init__(self, params: VehicleParams | None = None) -> None:
        self.p = p = params or VehicleParams()
        self.inertia = np.array(p.inertia)
        self.rotors = np.array(p.rotor_positions())
        self.yaw = np.array(p.yaw_ratios())
        lo_hi = np.array(p.thrust_ranges())
        self.low, self.high = lo_hi[:, 0], lo_hi[:, 1]
        spin_inertia = np.array([p.rotor_inertia_air] * 4 + [p.rotor_inertia_water] * 4)
        b = np.array([p.b_air] * 4 + [p.b_water] * 4)
        self.gyro = -np.sign(self.yaw) * spin_inertia / np.sqrt(b)

    def effectiveness(self, pos: np.ndarray, rot: np.ndarray) -> np.ndarray:
        if not self.p.terms.medium:
            return np.ones(8)
        heights = pos[2] + self.rotors @ rot[2]
        air = np.array([medium_blend(float(h), self.p.rotor_blend) for h in heights])
        return np.concatenate([air[:4], 1.0 - air[4:]])

    def derivative(self, t: float, y: np.ndarray, thrusts: np.ndarray) -> np.ndarray:
        p, terms = self.p, self.p.terms
        pos, vel, q, eta = y[:3], y[3:6], y[6:10], y[10:13]
        rot = _rotation(q)
        rho = density(pos[2], p.rho_air, p.rho_water, p.r_c)
        f = np.clip(thrusts, self.low, self.high)
        f_eff = self.effectiveness(pos, rot) * f
        ez = np.array([0.0, 0.0, 1.0])

        force_body = np.array([0.0, 0.0, f_eff.sum()])
        torque = np.array(
            [self.rotors[:, 1] @ f_eff, -(self.rotors[:, 0] @ f_eff), self.yaw @ f_eff]
        )
        force_world = -p.mass * p.gravity * ez
        if terms.buoyancy:
            buoyancy = rho * p.volume * p.gravity * ez
            force_world = force_world + buoyancy
            torque = torque + np.cross([0.0, 0.0, p.cob_offset], rot.T @ buoyancy)
        if terms.linear_drag:
            v_body = rot.T @ vel
            force_body = (
                force_body - rho * np.array(p.drag_linear) * np.linalg.norm(vel) * v_body / 2
            )
        if terms.angular_drag:
            torque = torque - rho * np.array(p.drag_angular) * np.linalg.norm(eta) * eta / 2
        if terms.gyroscopic:
            h = self.gyro @ (np.sign(f) * np.sqrt(np.abs(f)))
            torque = torque - np.cross(eta, h * ez)
        lam = p.uncertainty(t)
        force_world = force_world + p.mass * lam
        torque = torque + self.inertia * lam

        acc = (rot @ force_body + force_world) / p.mass
        eta_dot = (torque - np.cross(eta, self.inertia * eta)) / self.inertia
        w, x, yq, z = q
        ox, oy, oz = eta
        q_dot = 0.5 * np.array(
            [
                -x * ox - yq * oy - z * oz,
                w * ox + yq * oz - z * oy,
                w * oy - x * oz + z * ox,
                w * oz + x * oy - yq * ox,
            ]
        )
        return np.concatenate([vel, acc, q_dot, eta_dot])

    def simulate(
        self,
        y0: np.ndarray,
        thrusts: np.ndarray,
        duration: float,
        dt: float = 1e-4,
        sample: float = 0.01,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Integrate from ``y0``; return (times, states) sampled every ``sample`` seconds."""
        y = np.asarray(y0, dtype=float).copy()
        f = np.asarray(thrusts, dtype=float)
        n = int(round(duration / dt))
        every = int(round(sample / dt))
        times, states = [0.0], [y.copy()]
        t = 0.0
        for k in range(1, n + 1):
            k1 = self.derivative(t, y, f)
            k2 = self.derivative(t + dt / 2, y + dt / 2 * k1, f)
            k3 = self.derivative(t + dt / 2, y + dt / 2 * k2, f)
            k4 = self.derivative(t + dt, y + dt * k3, f)
            y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            y[6:10] /= np.linalg.norm(y[6:10])
            t = k * dt
            if k % every == 0:
                times.append(t)
                states.append(y.copy())
        return np.array(times), np.array(states)
