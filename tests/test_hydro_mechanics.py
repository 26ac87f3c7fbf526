"""The huauv.fluid plugin as a MuJoCo engine plugin: loading, several MjData, mujoco.rollout and
mujoco.batch on threads, dm_control's Physics, the viewer, models nobody here wrote, and bad
input."""

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from huauv_mj.core.params import VehicleParams
from huauv_mj.core.water import Water, Wave
from huauv_mj.physics import hydro
from huauv_mj.physics.model import load_model

WAVY = VehicleParams(water=Water(immersion="geometric", waves=(Wave(0.2, 3.0, 0.4),)))


def test_load_plugin_is_idempotent_and_names_the_plugin():
    assert hydro.load_plugin() == "huauv.fluid"
    assert hydro.load_plugin() == "huauv.fluid"
    assert "immersion" in hydro.attributes() and len(set(hydro.attributes())) > 20


def _start(model, data, k=0):
    mujoco.mj_resetDataKeyframe(model, data, model.key("hover").id)
    data.qpos[:7] = (0.1 * k, 0.0, 0.05, 0.98, 0.1, 0.15, 0.0)
    data.qvel[:6] = (0.2, -0.1, 0.3, 0.5, -0.4, 0.2)
    data.ctrl[:] = (3.0, 2.5, 3.5, 3.0, 1.0, -1.0, 0.5, 0.0)
    data.qpos[:7] /= [1, 1, 1, *[np.linalg.norm(data.qpos[3:7])] * 4]


@pytest.mark.parametrize("params", [VehicleParams(), WAVY], ids=["blend", "geometric+waves"])
def test_several_mjdata_of_one_model_are_independent(params):
    model = load_model(params=params)
    alone = []
    for k in range(2):
        d = mujoco.MjData(model)
        _start(model, d, k)
        mujoco.mj_step(model, d, nstep=500)
        alone.append(d.qpos.copy())
    pair = [mujoco.MjData(model) for _ in range(2)]
    for k, d in enumerate(pair):
        _start(model, d, k)
    for _ in range(500):
        for d in pair:
            mujoco.mj_step(model, d)
    for d, ref in zip(pair, alone):
        np.testing.assert_array_equal(d.qpos, ref)
    assert not np.array_equal(alone[0], alone[1])


def _initial_states(model, n):
    data = mujoco.MjData(model)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    states = []
    for k in range(n):
        _start(model, data, k)
        mujoco.mj_forward(model, data)
        state = np.empty(mujoco.mj_stateSize(model, spec))
        mujoco.mj_getState(model, data, state, spec)
        states.append(state)
    return np.array(states), spec


def _serial(model, states, spec, nstep, ctrl):
    data = mujoco.MjData(model)
    out = []
    for state in states:
        mujoco.mj_setState(model, data, state, spec)
        data.ctrl[:] = ctrl
        traj = []
        for _ in range(nstep):
            mujoco.mj_step(model, data)
            traj.append(data.qpos.copy())
        out.append(traj)
    return np.array(out)


@pytest.mark.parametrize("params", [VehicleParams(), WAVY], ids=["blend", "geometric+waves"])
def test_rollout_on_two_threads_is_bit_identical_to_a_serial_loop(params):
    from mujoco import rollout

    model = load_model(params=params)
    states, spec = _initial_states(model, 6)
    ctrl = np.array([3.0, 2.5, 3.5, 3.0, 1.0, -1.0, 0.5, 0.0])
    serial = _serial(model, states, spec, 300, ctrl)
    datas = [mujoco.MjData(model) for _ in range(2)]
    state, _ = rollout.rollout(
        model, datas, states, np.tile(ctrl, (6, 300, 1)), initial_warmstart=None
    )
    qpos = state[:, :, 1 : 1 + model.nq]  # fullphysics: time, then qpos
    np.testing.assert_array_equal(qpos, serial)


@pytest.mark.parametrize("params", [VehicleParams(), WAVY], ids=["blend", "geometric+waves"])
def test_batch_on_two_threads_is_bit_identical_to_a_serial_loop(params):
    from mujoco import batch

    model = load_model(params=params)
    states, spec = _initial_states(model, 8)
    ctrl = np.array([3.0, 2.5, 3.5, 3.0, 1.0, -1.0, 0.5, 0.0])
    serial = _serial(model, states, spec, 200, ctrl)
    for threads in (1, 2):
        b = batch.Batch(model, 8, nthread=threads)
        qpos, qvel, plugin_state = b.bind("qpos"), b.bind("qvel"), b.bind("plugin_state")
        data = mujoco.MjData(model)
        for i, s in enumerate(states):
            mujoco.mj_setState(model, data, s, spec)
            qpos[i], qvel[i], plugin_state[i] = data.qpos, data.qvel, data.plugin_state
        b.time = 0.0
        b.ctrl = ctrl
        b.step(nstep=200)
        np.testing.assert_array_equal(b.bind("qpos"), serial[:, -1])
        assert np.all(plugin_state[:, 1] > 0)  # the plugin's density output, per simulation


def test_a_dm_control_cartpole_in_the_same_process_gets_nothing():
    from dm_control import suite

    densities = []

    def trajectory(vehicle):
        env = suite.load("cartpole", "swingup", task_kwargs={"random": 3})
        ts, out = env.reset(), []
        for k in range(200):
            ts = env.step(np.array([math.sin(0.05 * k)]))
            out.append(ts.observation["position"].copy())
            if vehicle is not None:
                mujoco.mj_step(*vehicle, nstep=5)
                densities.append(float(vehicle[1].plugin_state[1]))
        assert env.physics.model.nplugin == 0
        return np.array(out)

    alone = trajectory(None)
    model = load_model(params=WAVY)
    data = mujoco.MjData(model)
    _start(model, data)
    shared = trajectory((model, data))
    np.testing.assert_array_equal(shared, alone)
    assert max(densities) > 1.5  # the vehicle itself did get its fluid (it was in the water)


def test_dm_control_physics_copy_and_reload_keep_the_fluid():
    from dm_control import mujoco as dm_mujoco

    from huauv_mj.physics.model import SCENE_XML

    physics = dm_mujoco.Physics.from_xml_path(str(SCENE_XML))
    with physics.reset_context():  # dm_control's legacy step needs the forward pass done
        physics.data.qpos[2] = -2.0
    copy = physics.copy(share_model=True)
    for p in (physics, copy):
        p.step(nstep=200) if hasattr(
            p.step, "__code__"
        ) and "nstep" in p.step.__code__.co_varnames else [p.step() for _ in range(200)]
    np.testing.assert_array_equal(copy.data.qpos, physics.data.qpos)
    sinking = physics.data.qvel[2]
    assert -0.4 < sinking < -0.05  # buoyancy and drag: far slower than a free fall (-1.96)
    physics.reload_from_xml_path(str(SCENE_XML))
    assert physics.model.nplugin == 1
    with physics.reset_context():
        physics.data.qpos[2] = -2.0
    for _ in range(200):
        physics.step()
    assert physics.data.qvel[2] == pytest.approx(sinking, rel=1e-12)


def test_the_passive_viewer_steps_the_model_with_its_fluid(tmp_path):
    """mujoco.viewer.launch_passive on a virtual display (Xvfb): the same trajectory as
    headless stepping, so the viewer's own data carries the fluid too."""
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb not installed (scripts/setup.sh installs it)")
    from xvfb import display  # a free display number, and the server up before it is used

    code = (
        "import mujoco, mujoco.viewer, numpy as np\n"
        "from huauv_mj.physics.model import load_model\n"
        "m = load_model(); d = mujoco.MjData(m); d.qpos[2] = -2.0\n"
        "with mujoco.viewer.launch_passive(m, d, show_left_ui=False) as v:\n"
        "    for _ in range(100):\n"
        "        mujoco.mj_step(m, d, nstep=5); v.sync()\n"
        "h = mujoco.MjData(m); h.qpos[2] = -2.0; mujoco.mj_step(m, h, nstep=500)\n"
        "print(np.array_equal(h.qpos, d.qpos), d.qvel[2], flush=True)\n"
        "import os; os._exit(0)  # the viewer's GLFW teardown segfaults on Xvfb, fluid or not\n"
    )
    with display(tmp_path) as (name, _):
        env = dict(os.environ, DISPLAY=name, MUJOCO_GL="glfw")
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
        )
    assert out.returncode == 0, out.stderr[-2000:]
    same, vz = out.stdout.split()
    assert same == "True" and -0.4 < float(vz) < -0.05


def _volume(model, g):
    t, s = model.geom_type[g], model.geom_size[g]
    if t == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        return 4 / 3 * math.pi * s[0] * s[1] * s[2]
    if t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return math.pi * s[0] ** 2 * (2 * s[1] + 4 / 3 * s[0])
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        return 8 * s[0] * s[1] * s[2]
    raise AssertionError(f"unexpected geom type {t}")


def test_dm_control_s_fish_is_buoyed_by_the_sum_of_its_geoms_volumes():
    """dm_control's own fish.xml, from the installed package, put in water with attach (its
    whole tree, its own built-in fluid turned off, gravity on): fully submerged, the upward
    force on its root is rho g times the sum of its geoms' volumes (overlaps count twice)."""
    import dm_control

    hydro.load_plugin()
    path = Path(dm_control.__file__).parent / "suite" / "fish.xml"
    spec = mujoco.MjSpec.from_file(str(path))
    spec.option.density = 0.0
    spec.option.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
    hydro.attach(spec, "torso", subtree=True, terms="buoyancy", rho_air=0.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[2] = -1.0
    mujoco.mj_forward(model, data)
    readout = hydro.Readout(model)
    fish = [model.body(n).id for n in ("torso", "tail1", "tail2", "finright", "finleft")]
    assert sorted(readout.bodies()) == sorted(fish)
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in fish]
    volume = sum(_volume(model, g) for g in geoms)
    assert sum(readout.body(data, b).volume for b in fish) == pytest.approx(volume, rel=1e-12)
    root_z = model.jnt_dofadr[model.joint("root").id] + 2
    assert data.qfrc_passive[root_z] == pytest.approx(1000.0 * 9.81 * volume, rel=1e-9)
    assert all(readout.body(data, b).fraction == 1.0 for b in fish)


def _hull(geom='type="box" size="0.1 0.1 0.1"'):
    body = f'<body name="hull"><freejoint/><geom {geom}/></body>'
    return f"<mujoco><worldbody>{body}</worldbody></mujoco>"


@pytest.mark.parametrize(
    "config, words",
    [
        ({"drag_water": "-1 0 0"}, ["hull", "drag_water", ">= 0", "-1"]),
        ({"added_mass": "nan 1 1"}, ["hull", "added_mass", "finite"]),
        ({"rho_water": "0"}, ["hull", "rho_water", "> 0"]),
        ({"waves": "0.1 0 0 0"}, ["hull", "waves", "period"]),
        ({"immersion": "sponge"}, ["hull", "immersion", "sponge", "geometric, blend"]),
        ({"terms": "buoyancy lift"}, ["hull", "terms", "lift"]),
        ({"rotors": "nope"}, ["hull", "rotors", "nope"]),
        ({"volume": "0.001"}, ["hull", "volume", "blend"]),
        ({"drag_air": "1 2"}, ["hull", "drag_air", "3 numbers"]),
    ],
)
def test_a_bad_value_fails_the_compile_naming_the_body_and_the_attribute(
    config, words, compile_error
):
    message = compile_error(_hull(), config)
    for word in words:
        assert word in message, message


def test_an_unknown_key_fails_naming_the_body_and_the_attribute():
    hydro.load_plugin()
    body = '<body name="hull"><freejoint/><geom size="0.1"/></body>'
    spec = mujoco.MjSpec.from_string(f"<mujoco><worldbody>{body}</worldbody></mujoco>")
    with pytest.raises(ValueError, match="hull.*'buoyancy_factor'"):
        hydro.attach(spec, "hull", buoyancy_factor=2)
    hydro.attach(spec, "hull")
    spec.plugins[0].config = {"buoyancy_factor": "2"}  # the compiler's own check, for MJCF
    with pytest.raises(ValueError, match="buoyancy_factor.*\\n.*hull"):
        spec.compile()


def test_a_body_with_no_geoms_to_immerse_is_an_error(compile_error):
    message = compile_error(_hull('size="0.1" contype="0" conaffinity="0"'), {})
    assert "hull" in message and "geoms" in message and "no geoms to immerse" in message
    message = compile_error(_hull(), {"geoms": "nothing_here"})
    assert "hull" in message and "none of the named geoms" in message


def test_coefficients_report_the_defaults_the_geometry_gave():
    """A sphere's defaults: its volume, C_d pi r^2, and Lamb's rho V / 2 on every axis."""
    r = 0.1
    hydro.load_plugin()
    body = f'<body name="s"><freejoint/><geom size="{r}"/></body>'
    spec = mujoco.MjSpec.from_string(f"<mujoco><worldbody>{body}</worldbody></mujoco>")
    hydro.attach(spec, "s", drag_coefficient=0.47, drag_air=(1.0, 2.0, 3.0))
    model = spec.compile()
    c = hydro.coefficients(model, mujoco.MjData(model), "s")
    vol = 4 / 3 * math.pi * r**3
    assert c["volume"] == pytest.approx(vol, rel=1e-12)
    assert c["drag_water"] == pytest.approx((0.47 * math.pi * r * r,) * 3, rel=1e-12)
    assert c["drag_air"] == (1.0, 2.0, 3.0)
    assert c["added_mass"] == pytest.approx((500.0 * vol,) * 3, rel=1e-9)
    assert c["added_inertia"] == (0.0, 0.0, 0.0)


def test_the_plugins_readme_documents_every_attribute_the_plugin_has():
    """The plugin's own attribute list (from the library) is the one source; the table of
    the README beside its C sources must have a row for each, and no row for a key that does
    not exist."""
    readme = (Path(hydro.__file__).parent / "native" / "README.md").read_text()
    table = readme.split("## Attributes", 1)[1].split("\n## ", 1)[0]
    rows = {
        line.split("|")[1].strip().strip("`")
        for line in table.splitlines()
        if line.startswith("| `")
    }
    assert rows == set(hydro.attributes())
