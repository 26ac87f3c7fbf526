"""The MJCF against Table 1, and model invariants."""

import math

import mujoco
import numpy as np
import pytest

from huauv_mj.core.params import VehicleParams
from huauv_mj.core.vehicles import QUADROTOR, info
from huauv_mj.core.water import Water
from huauv_mj.physics import fluid_body, hydro
from huauv_mj.physics.model import SCENE_XML, VEHICLE_XML, fluid_config, load_model
from huauv_mj.physics.python_fluid import ROTOR_ACTUATORS
from huauv_mj.sim.simulation import Simulation, Start

P = VehicleParams()


@pytest.fixture(scope="module")
def raw():
    """The MJCF's own numbers, not overwritten from the parameters."""
    return load_model()


def _names(model, objtype, count):
    return [mujoco.mj_id2name(model, objtype, i) for i in range(count)]


def test_every_element_is_named(raw):
    m = raw
    groups = {
        "body": (mujoco.mjtObj.mjOBJ_BODY, m.nbody, 1),  # the world body is implicit
        "joint": (mujoco.mjtObj.mjOBJ_JOINT, m.njnt, 0),
        "geom": (mujoco.mjtObj.mjOBJ_GEOM, m.ngeom, 0),
        "site": (mujoco.mjtObj.mjOBJ_SITE, m.nsite, 0),
        "camera": (mujoco.mjtObj.mjOBJ_CAMERA, m.ncam, 0),
        "light": (mujoco.mjtObj.mjOBJ_LIGHT, m.nlight, 0),
        "actuator": (mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu, 0),
        "sensor": (mujoco.mjtObj.mjOBJ_SENSOR, m.nsensor, 0),
        "material": (mujoco.mjtObj.mjOBJ_MATERIAL, m.nmat, 0),
        "texture": (mujoco.mjtObj.mjOBJ_TEXTURE, m.ntex, 0),
        "key": (mujoco.mjtObj.mjOBJ_KEY, m.nkey, 0),
    }
    for kind, (objtype, count, skip) in groups.items():
        names = _names(m, objtype, count)[skip:]
        assert all(names), f"unnamed {kind}: {names}"
        assert len(set(names)) == len(names), f"duplicate {kind} names"
    assert m.ncam >= 2
    assert any(m.cam_mode[i] != mujoco.mjtCamLight.mjCAMLIGHT_FIXED for i in range(m.ncam))


def test_mass_and_inertia_equal_table1(raw):
    body = raw.body("huauv")
    assert body.mass[0] == pytest.approx(P.mass, rel=1e-9)
    np.testing.assert_allclose(body.inertia, P.inertia, rtol=1e-7)
    np.testing.assert_allclose(body.ipos, 0.0, atol=1e-12)
    assert raw.nbody == 2 and raw.njnt == 1
    assert raw.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE


def test_rotors_sites_ranges_and_yaw_ratios_equal_the_parameters(raw):
    positions, ranges, yaw = P.rotor_positions(), P.thrust_ranges(), P.yaw_ratios()
    for i, name in enumerate(ROTOR_ACTUATORS):
        act = raw.actuator(name)
        np.testing.assert_allclose(raw.site(name).pos, positions[i], atol=1e-8)
        np.testing.assert_allclose(act.ctrlrange, ranges[i], rtol=1e-9)
        np.testing.assert_allclose(act.gear, [0, 0, 1, 0, 0, yaw[i]], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(raw.site("cob").pos, [0, 0, P.cob_offset])
    assert math.hypot(*positions[0][:2]) == pytest.approx(P.arm_length)
    assert raw.opt.timestep == P.timestep
    np.testing.assert_allclose(raw.opt.gravity, [0, 0, -P.gravity])
    assert raw.opt.density == 0.0 and raw.opt.viscosity == 0.0


def test_spin_directions_follow_eq4(raw):
    """Unit thrust on each rotor gives the moment sign pattern of eqs. 4-A/4-B."""
    raw = load_model(plugin=False)  # the actuators alone, without the rotors' media
    d = mujoco.MjData(raw)
    roll, pitch, yaw = [], [], []
    for i in range(8):
        mujoco.mj_resetData(raw, d)
        d.ctrl[:] = 0.0
        d.ctrl[i] = 1.0 if i < 4 else 1.0
        mujoco.mj_forward(raw, d)
        roll.append(np.sign(d.qfrc_actuator[3]))
        pitch.append(np.sign(d.qfrc_actuator[4]))
        yaw.append(np.sign(d.qfrc_actuator[5]))
    assert roll == [1, 1, -1, -1] * 2
    assert pitch == [-1, 1, 1, -1] * 2
    assert yaw == [1, -1, 1, -1, -1, 1, -1, 1]


def test_the_mjcf_declares_the_paper_fluid_with_the_parameters_numbers():
    """models/octorotor/octorotor.xml's huauv.fluid attributes are fluid_config(VehicleParams()):
    the same numbers, compared as numbers."""
    hydro.load_plugin()
    spec = mujoco.MjSpec.from_file(str(VEHICLE_XML))
    body = spec.body("huauv")
    assert body.plugin.name == "huauv" and body.plugin.active
    declared = next(p for p in spec.plugins if p.name == "huauv").config
    expected = fluid_config(P)
    assert set(declared) == set(expected) - {"current", "current_shear", "wind"}  # zero: default
    for key in declared:
        mine, theirs = declared[key], expected[key]
        try:
            np.testing.assert_allclose(
                [float(x) for x in mine.split()], [float(x) for x in theirs.split()], rtol=1e-12
            )
        except ValueError:
            assert mine == theirs, key


def test_hover_keyframes_match_their_derivation(raw):
    air = raw.key("hover")
    water = raw.key("hover_water")
    np.testing.assert_allclose(air.ctrl[:4].sum(), P.hover_thrust(air.qpos[2]), rtol=1e-6)
    np.testing.assert_allclose(water.ctrl[4:].sum(), P.hover_thrust(water.qpos[2]), rtol=1e-6)


@pytest.mark.parametrize("key", ["hover", "hover_water"])
def test_hover_keyframe_holds_with_the_fluid(raw, key):
    k = raw.key(key)
    sim = Simulation(
        params=P.replace(terms=P.terms.without("uncertainty")), start=Start(pos=tuple(k.qpos[:3]))
    )
    log = sim.run(2.0, thrusts=k.ctrl.copy())
    np.testing.assert_allclose(log["pos"][-1], k.qpos[:3], atol=1e-6)


def test_scene_includes_the_vehicle_and_a_deep_floor(raw):
    assert "octorotor.xml" in SCENE_XML.read_text()
    assert VEHICLE_XML.is_file()
    assert raw.geom("seabed").pos[2] <= -5.0
    surface = raw.geom("water_surface")
    assert surface.contype[0] == 0 and surface.conaffinity[0] == 0
    assert 0 < raw.mat_rgba[surface.matid[0]][3] < 1


def test_missing_model_path_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="model file not found"):
        load_model(tmp_path / "nope.xml")


def test_quasi_random_commands_across_the_surface_raise_no_warning():
    rng = np.random.default_rng(7)
    ranges = np.array(P.thrust_ranges())
    sim = Simulation(start=Start(pos=(0.0, 0.0, 0.05)))
    commands = rng.uniform(ranges[:, 0], ranges[:, 1], size=(100, 8))
    log = sim.run(1.0, thrusts=lambda t: commands[min(int(t * 100), 99)])
    assert np.all(np.isfinite(log["pos"]))
    assert np.all(sim.data.warning.number == 0), sim.data.warning.number


TWINS = [
    ("octorotor", P),
    ("quadrotor", QUADROTOR),
    # re-solved by load_model for parameters the MJCF does not hold
    ("octorotor, perturbed", P.replace(volume=1.5e-3, cob_offset=0.03)),
    ("quadrotor, perturbed", QUADROTOR.replace(volume=1.0e-3, cob_offset=0.0)),
]


@pytest.mark.parametrize("name, params", TWINS)
def test_the_geometric_twin_is_the_vehicle_of_its_parameters(name, params):
    """Fully submerged in geometric immersion, each vehicle's fluid geoms (group 4) displace
    its V with their centroid d_e above the CoM (Table 1 for the octorotor), to 1e-9; their
    heave added mass is at most 3 rho V; the drag is the vehicle's D_P and D_zeta."""
    p = params.replace(water=Water(immersion="geometric"))
    body = info(p).body
    model = load_model(params=p)
    data = mujoco.MjData(model)
    data.qpos[2] = -3.0
    mujoco.mj_forward(model, data)
    coef = hydro.coefficients(model, data, body)
    out = hydro.Readout(model).body(data, body)
    assert out.fraction == 1.0
    assert coef["volume"] == pytest.approx(p.volume, rel=1e-9)
    assert out.volume == pytest.approx(p.volume, rel=1e-9)
    np.testing.assert_allclose(
        coef["centre_of_buoyancy"], (0, 0, p.cob_offset), rtol=1e-9, atol=1e-15
    )
    assert out.buoyancy_centre[2] - data.xipos[model.body(body).id][2] == pytest.approx(
        p.cob_offset, rel=1e-9
    )
    assert coef["added_mass"][2] <= 3 * p.rho_water * p.volume
    assert not coef["geom_drag"]
    np.testing.assert_allclose(coef["drag_water"], p.drag_linear, rtol=1e-12)
    np.testing.assert_allclose(coef["drag_air"], p.drag_linear, rtol=1e-12)
    np.testing.assert_allclose(coef["angular_drag_water"], p.drag_angular, rtol=1e-12)
    fluid = [g for g in range(model.ngeom) if model.geom_group[g] == fluid_body.FLUID_GROUP]
    assert fluid and all(model.geom_contype[g] == model.geom_conaffinity[g] == 0 for g in fluid)
    assert all(model.geom_bodyid[g] == model.body(body).id for g in fluid)


def test_the_octorotors_fluid_geoms_are_solved_in_its_mjcf_and_overlap_nowhere():
    """The MJCF holds the solve for Table 1 (12 digits), and no two fluid geoms share a
    point: each geom's volume sampled on a grid is inside no other."""
    spec = mujoco.MjSpec.from_file(str(VEHICLE_XML))
    sol = fluid_body.solve(spec, "huauv", P.volume, P.cob_offset)
    hull, dome = spec.geom(fluid_body.HULL), spec.geom(fluid_body.DOME)
    assert hull.size[1] == pytest.approx(sol.half_height, rel=1e-11)
    assert hull.pos[2] == pytest.approx(sol.z, rel=1e-11)
    assert dome.pos[2] == pytest.approx(sol.dome_z, rel=1e-11)
    model = load_model(VEHICLE_XML)
    fluid = [g for g in range(model.ngeom) if model.geom_group[g] == fluid_body.FLUID_GROUP]
    rng = np.random.default_rng(0)

    def inside(g, pts):  # points (world = body frame at the model's origin) inside geom g
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, model.geom_quat[g])
        local = (pts - model.geom_pos[g]) @ mat.reshape(3, 3)
        r, h = model.geom_size[g][:2]
        return (local[:, 0] ** 2 + local[:, 1] ** 2 < r**2) & (np.abs(local[:, 2]) < h)

    for g in fluid:
        assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, model.geom_quat[g])
        r, h = model.geom_size[g][:2]
        u = rng.uniform(-1, 1, (20000, 3)) * (r, r, h)
        pts = u @ mat.reshape(3, 3).T + model.geom_pos[g]
        pts = pts[inside(g, pts)]
        for other in fluid:
            if other != g:
                assert not inside(other, pts).any(), (model.geom(g).name, model.geom(other).name)
