"""MuJoCo against the plain numpy ODE of eqs. 1-2 (huauv_mj.physics.ode)."""

import numpy as np
import pytest

from huauv_mj.core.params import VehicleParams
from huauv_mj.physics.ode import PaperODE
from huauv_mj.sim.simulation import Simulation, Start

# Tolerances over 5 s: MuJoCo's semi-implicit Euler at 1 ms against RK4.
POS_TOL = 0.02  # m
QUAT_TOL = 2e-3  # 1 - |q_mj . q_ref|

CASES = {
    # name: start position, start velocity, constant thrusts
    "air": ((0.0, 0.0, 6.0), (0.3, 0.0, 0.0), [3.75, 3.68, 3.70, 3.72, 0, 0, 0, 0]),
    "water": ((0.0, 0.0, -3.0), (0.2, 0.0, 0.0), [0, 0, 0, 0, 0.6, 0.3, 0.45, 0.4]),
    "across": ((0.0, 0.0, 0.6), (0.2, 0.0, 0.0), [2.6, 2.5, 2.55, 2.5, 0, 0, 0, 0]),
}


@pytest.mark.parametrize("name", list(CASES))
def test_mujoco_agrees_with_the_papers_ode(name):
    pos, vel, thrusts = CASES[name]
    p = VehicleParams()
    log = Simulation(params=p, start=Start(pos=pos, vel=vel)).run(5.0, thrusts=thrusts)
    y0 = np.concatenate([pos, vel, [1, 0, 0, 0], [0, 0, 0]])
    _, ys = PaperODE(p).simulate(y0, np.array(thrusts), 5.0, dt=1e-3)
    n = len(log)
    np.testing.assert_allclose(log["pos"], ys[:n, :3], atol=POS_TOL)
    dots = np.abs(np.sum(log["quat"] * ys[:n, 6:10], axis=1))
    assert np.all(1 - dots < QUAT_TOL)
    z = log["pos"][:, 2]
    if name == "across":
        assert z.min() < -0.2 < 0.2 < z.max()  # it really crosses the band
    moved = np.linalg.norm(log["pos"][-1] - log["pos"][0])
    assert moved > 0.3  # and really moves
