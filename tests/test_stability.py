"""Stiff underwater drag stays stable at the default timestep."""

import mujoco
import numpy as np
import pytest

from huauv_mj.core.params import ForceTerms, VehicleParams
from huauv_mj.sim.simulation import Simulation, Start

DRAG_ONLY = ForceTerms(False, True, True, False, False, False)


@pytest.mark.parametrize("omega", [(10, 0, 0), (0, 0, 10), (6, -6, 5.5)])
@pytest.mark.parametrize("vel", [(5, 0, 0), (0, 0, -5), (3, 3, -2.6)])
def test_drag_never_reverses_a_velocity_in_one_step(vel, omega):
    p = VehicleParams(terms=DRAG_ONLY)
    sim = Simulation(params=p, start=Start(pos=(0, 0, -3), vel=vel, omega=omega))
    sim.model.opt.gravity[:] = 0.0
    before = sim.data.qvel.copy()
    with sim.session():
        mujoco.mj_step(sim.model, sim.data)
    after = sim.data.qvel
    # translational drag along body axes = world axes here (no rotation yet)
    assert np.all(after[:3] * before[:3] >= 0.0)
    assert np.linalg.norm(after[:3]) < np.linalg.norm(before[:3])
    assert np.linalg.norm(after[3:]) < np.linalg.norm(before[3:])


def test_full_model_underwater_at_10_rad_s_and_5_m_s_does_not_blow_up():
    p = VehicleParams()
    sim = Simulation(params=p, start=Start(pos=(0, 0, -4), vel=(5, 0, 0), omega=(10, -10, 10)))
    rng = np.random.default_rng(0)
    ranges = np.array(p.thrust_ranges())
    cmds = rng.uniform(ranges[:, 0], ranges[:, 1], size=(300, 8))
    log = sim.run(3.0, thrusts=lambda t: cmds[min(int(t * 100), 299)])
    speed = np.linalg.norm(log["vel"], axis=1)
    rate = np.linalg.norm(log["omega"], axis=1)
    assert np.all(np.isfinite(speed)) and np.all(np.isfinite(rate))
    assert speed.max() <= 5.0 + 1e-9 and rate.max() <= np.linalg.norm([10, 10, 10]) + 1e-9
    assert rate[-1] < 2.0 and speed[-1] < 1.0  # water damps both quickly
