"""The second vehicle: models/quadrotor against its parameters and its model card's
derivations, its propellers in both media, and the controllers and scenarios on it."""

import math

import mujoco
import numpy as np
import pytest

from huauv_mj.core.vehicles import QUADROTOR, VEHICLES
from huauv_mj.experiments import runs
from huauv_mj.physics import hydro
from huauv_mj.physics.model import fluid_config
from huauv_mj.sim.simulation import Simulation, Start

Q = QUADROTOR
INFO = VEHICLES["quadrotor"]


@pytest.fixture(scope="module")
def raw():
    """The MJCF's own numbers."""
    hydro.load_plugin()
    return mujoco.MjModel.from_xml_path(str(INFO.scene))


def test_the_mjcf_equals_the_parameters(raw):
    body = raw.body(INFO.body)
    assert body.mass[0] == pytest.approx(Q.mass, rel=1e-12)
    np.testing.assert_allclose(body.inertia, Q.inertia, rtol=1e-6)
    np.testing.assert_allclose(body.ipos, 0.0, atol=1e-12)
    positions, yaw, ranges = Q.rotor_positions(), Q.yaw_ratios(), Q.thrust_ranges()
    for i, name in enumerate(INFO.rotors):
        np.testing.assert_allclose(raw.site(name).pos, positions[i], atol=1e-9)
        np.testing.assert_allclose(raw.actuator(name).gear, [0, 0, 1, 0, 0, yaw[i]], rtol=1e-7)
        np.testing.assert_allclose(raw.actuator(name).ctrlrange, ranges[i])
    spec = mujoco.MjSpec.from_file(str(INFO.vehicle))
    declared = spec.plugins[0].config
    expected = fluid_config(Q)
    assert set(declared) <= set(expected)
    words = ("rotors", "immersion", "geoms", "terms")
    for key, value in declared.items():
        mine = [float(x) for x in value.split()] if key not in words else value
        theirs = expected[key] if key in words else [float(x) for x in expected[key].split()]
        if isinstance(mine, list) and len(mine) == 1 and len(theirs) == 4:
            mine = mine * 4  # one value for all four propellers
        assert mine == pytest.approx(theirs) if isinstance(mine, list) else mine == theirs, key


def test_the_parameters_are_the_geometry_s(raw):
    """volume, centre of buoyancy, C_d A: from the collision geoms, by closed forms here,
    and (volume, centroid) as the plugin finds them fully submerged."""
    geoms = [g for g in range(raw.ngeom) if raw.geom_bodyid[g] == raw.body(INFO.body).id
             and raw.geom_contype[g]]  # fmt: skip

    def volume(g):
        s = raw.geom_size[g]
        if raw.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            return 8 * s[0] * s[1] * s[2]
        return math.pi * s[0] ** 2 * 2 * s[1]

    def area(g, axis):
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, raw.geom_quat[g])
        u, s = mat.reshape(3, 3).T @ np.eye(3)[axis], raw.geom_size[g]
        if raw.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            return 4 * (s[1] * s[2] * abs(u[0]) + s[0] * s[2] * abs(u[1]) + s[0] * s[1] * abs(u[2]))
        return math.pi * s[0] ** 2 * abs(u[2]) + 4 * s[0] * s[1] * math.sqrt(1 - u[2] ** 2)

    vol = sum(volume(g) for g in geoms)
    centroid = sum(volume(g) * raw.geom_pos[g][2] for g in geoms) / vol
    assert vol == pytest.approx(Q.volume, rel=1e-6)
    assert centroid == pytest.approx(Q.cob_offset, abs=1e-6)
    for axis in range(3):
        assert sum(area(g, axis) for g in geoms) == pytest.approx(Q.drag_linear[axis], rel=1e-4)
    data = mujoco.MjData(raw)
    data.qpos[2] = -3.0
    mujoco.mj_forward(raw, data)
    out = hydro.Readout(raw).body(data, INFO.body)
    # the fluid geoms: the collision shapes with the hull solved to the stated V and d_e
    assert out.volume == pytest.approx(Q.volume, rel=1e-9)
    assert out.buoyancy_centre[2] + 3.0 == pytest.approx(Q.cob_offset, rel=1e-9)
    assert out.volume == pytest.approx(vol, rel=1e-6)
    assert Q.mass * 9.81 > 1000 * 9.81 * vol > 0.9 * Q.mass * 9.81  # sinks, slowly


@pytest.mark.parametrize("z, per_unit", [(2.0, 7.825), (-2.0, 6.375)])
def test_the_same_propellers_thrust_by_the_medium_they_are_in(raw, z, per_unit):
    data = mujoco.MjData(raw)
    data.qpos[2] = z
    data.ctrl[:] = (0.5, -0.25, 0.0, 1.0)
    mujoco.mj_forward(raw, data)
    readout = hydro.Readout(raw)
    for i, u in enumerate(data.ctrl):
        eff, thrust = readout.rotor(data, raw.actuator(INFO.rotors[i]).id)
        assert eff == pytest.approx(per_unit) and thrust == pytest.approx(per_unit * u)
    assert per_unit == pytest.approx(Q.rotor_media()[0][0 if z > 0 else 1])


@pytest.mark.parametrize("key", ["hover", "hover_water"])
def test_the_hover_keyframes_hold_with_the_fluid(raw, key):
    k = raw.key(key)
    params = Q.replace(terms=Q.terms.without("uncertainty"))
    sim = Simulation(params=params, start=Start(pos=tuple(k.qpos[:3])))
    log = sim.run(2.0, thrusts=k.ctrl.copy())
    np.testing.assert_allclose(log["pos"][-1], k.qpos[:3], atol=1e-5)
    assert log["ctrl"].shape == (200, 4) and log["rotor_thrust"].shape == (200, 4)


MANOEUVRES = ["air-to-water", "water-to-air", "air-to-surface", "surface-to-water",
              "water-to-surface", "surface-to-air"]  # fmt: skip


@pytest.mark.parametrize("controller", ["pid", "backstepping", "robust"])
def test_every_controller_flies_every_manoeuvre_on_the_quadrotor(controller):
    """Under the paper's uncertainty Lambda(t): no divergence, no tilt past 45 deg, and the
    final altitude within 15 cm of the set point (PID keeps a Lambda residual in water)."""
    for name in MANOEUVRES:
        result = runs.run(name, controller, duration=25.0, vehicle="quadrotor")
        log = result.log
        assert log.meta["vehicle"] == "quadrotor" and log.meta["immersion"] == "geometric"
        tilt = np.degrees(np.abs(log["euler"][:, :2]).max())
        final = abs(log["pos"][-1, 2] - log["ref_pos"][-1, 2])
        assert np.all(np.isfinite(log["pos"])) and tilt < 45 and final < 0.15, (name, tilt, final)
