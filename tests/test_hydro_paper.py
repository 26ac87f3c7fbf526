"""The huauv.fluid plugin in the blend mode against the Python fluid, and the contact
gate."""

import contextlib
import math

import mujoco
import numpy as np
import pytest
from conftest import requires

from controllers import Reference
from huauv_mj.core.params import ForceTerms, VehicleParams
from huauv_mj.physics import dispatch, native, python_fluid
from huauv_mj.physics.model import load_model
from huauv_mj.sim.simulation import Simulation, Start


def _open_loop(plugin: bool, params: VehicleParams, model=None) -> np.ndarray:
    """Random rotor commands while tumbling through the surface: every term is exercised."""
    model = model or load_model(params=params, plugin=plugin)
    data = mujoco.MjData(model)
    data.qpos[:7] = (0.0, 0.0, 0.3, 0.9, 0.3, -0.2, 0.1)
    data.qvel[:6] = (0.5, -0.3, -2.0, 3.0, -2.0, 1.0)
    rng = np.random.default_rng(7)
    out = []
    ctx = contextlib.nullcontext(python_fluid.PluginFluid(model, data)) if plugin else None
    with ctx or python_fluid.install(model, params) as fm:
        for k in range(3000):
            if k % 10 == 0:
                data.ctrl[:4] = rng.uniform(0.0, 7.8, 4)
                data.ctrl[4:] = rng.uniform(-6.3, 6.3, 4)
            mujoco.mj_step(model, data)
            out.append([*data.qpos, *data.qvel, *fm.effective_thrust, fm.density])
    return np.array(out)


@pytest.mark.parametrize(
    "terms", [ForceTerms(), ForceTerms(medium=False, gyroscopic=False), ForceTerms(buoyancy=False)]
)
def test_the_plugin_matches_the_python_fluid(terms):
    params = VehicleParams(terms=terms)
    python = _open_loop(False, params)
    compiled = _open_loop(True, params)
    assert python[:, 2].min() < -0.1  # through the density band, from 0.3 m above it
    np.testing.assert_array_equal(compiled, python)  # hydro_paper.c: the same arithmetic


@pytest.mark.parametrize("name", ["pid", "backstepping", "robust"])
def test_closed_loop_dive_and_takeoff_agree_bit_for_bit(name):
    """The plugin evaluates the paper's body in the Python fluid's arithmetic (hydro_paper.c), so
    even robust backstepping, whose saturated allocation amplifies any rounding difference by
    about 10x a control period, gives the same logs."""
    logs = []
    for plugin in (False, True):
        sim = Simulation(
            controller=name,
            plugin=plugin,
            reference=lambda t: Reference((0.0, 0.0, -1.0 if t < 6.0 else 1.0)),
        )
        logs.append(sim.run(12.0))
    for key in ("pos", "euler", "ctrl", "rotor_thrust", "density", "disturbance", "wrench"):
        np.testing.assert_array_equal(logs[1][key], logs[0][key], err_msg=key)


def _generic(params: VehicleParams) -> mujoco.MjModel:
    """The same vehicle with its inertial frame turned by 180 degrees about z: physically
    identical (the axes flip sign), but no longer the paper's kind of body, so the plugin
    takes its general path (mj_applyFT-style wrenches, the medium in the actuator stage)."""
    from huauv_mj.physics import hydro
    from huauv_mj.physics import model as model_mod

    hydro.load_plugin()
    spec = mujoco.MjSpec.from_file(str(model_mod.SCENE_XML))
    model_mod._spec_params(spec, params)
    body = spec.body("huauv")
    body.explicitinertial = True
    body.iquat = [0.0, 0.0, 0.0, 1.0]
    m = spec.compile()
    model_mod.apply_params(m, params)
    return m


def test_the_general_path_agrees_with_the_paper_path():
    # without Lambda: its torque I_j Lambda acts about the inertial axes, which the turn flips
    params = VehicleParams(terms=ForceTerms(uncertainty=False))
    models = (load_model(params=params), _generic(params))
    assert not np.array_equal(models[1].body_iquat[1], models[0].body_iquat[1])
    out = [_open_loop(True, params, model) for model in models]
    assert out[0][:, 2].min() < -0.1
    np.testing.assert_allclose(out[1], out[0], rtol=0, atol=1e-10)


@requires(native.available(), "the compiled rate divider is off")
def test_the_divider_calls_the_loop_only_on_its_steps():
    sim = Simulation(
        controller="pid",
        reference=lambda t: Reference((0.0, 0.0, 2.0)),
        rate=50,
        fast=False,  # the Python loop behind the C divider
    )
    calls = []
    inner = sim.loop.control
    sim.loop.control = lambda m, d: (calls.append(round(d.time / 0.001)), inner(m, d))
    sim.run(1.0)
    assert calls == list(range(0, 1000, 20))


def test_a_python_handler_beside_the_plugin_still_runs():
    model = load_model()
    data = mujoco.MjData(model)
    seen = []
    with dispatch.registered(
        model, dispatch.Phase.PASSIVE, lambda m, d: seen.append(d.time), label="probe"
    ):
        mujoco.mj_step(model, data, nstep=5)
    assert len(seen) == 5
    assert not dispatch.is_installed(dispatch.Phase.PASSIVE)


def test_contact_gate_keeps_the_seabed_solid():
    """Sinking from -8 m with the rotors off, the vehicle comes to rest on the seabed."""
    sim = Simulation(start=Start(pos=(0.0, 0.0, -8.0)))
    assert sim.contact_gate.active and sim.contact_gate.floor == -10.0
    log = sim.run(15.0, thrusts=[0.0] * 8)
    bottom = log["pos"][-1, 2]
    assert -10.0 < bottom < -9.8 and abs(log["vel"][-1, 2]) < 1e-3
    assert not sim.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


def test_contact_gate_changes_nothing_far_from_the_floor():
    ref = lambda t: Reference((0.0, 0.0, -2.0))  # noqa: E731
    gated = Simulation(controller="robust", reference=ref).run(5.0)
    plain = Simulation(controller="robust", reference=ref)
    plain.contact_gate.floor = None  # never gate
    ungated = plain.run(5.0)
    np.testing.assert_array_equal(gated["pos"], ungated["pos"])


def test_contact_gate_stays_open_for_other_scenes():
    model = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><geom type='box' size='1 1 1' pos='0 0 -5'/>"
        "<body name='huauv'><freejoint/><geom size='0.1'/></body></worldbody></mujoco>"
    )
    from huauv_mj.sim.contact_gate import ContactGate

    gate = ContactGate(model, "huauv")
    assert not gate.active
    gate.update(100.0, 0.0, 0.01)
    assert model.opt.disableflags == 0
    assert math.isfinite(gate.radius)


def test_without_a_compiler_the_error_says_how_to_build_the_library(tmp_path):
    import os
    import subprocess
    import sys

    code = (
        "from huauv_mj.physics import hydro\n"
        "try:\n    hydro.load_plugin()\n"
        "except OSError as exc:\n    print(type(exc).__name__, exc)\n"
    )
    env = dict(os.environ, HUAUV_NATIVE_CACHE=str(tmp_path), CC="/bin/false")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("BuildError")
    assert "apt-get install gcc" in out.stdout and "load_plugin()" in out.stdout
    assert not list(tmp_path.glob("*.so"))  # nothing half-built left behind


def test_with_huauv_native_0_the_control_loop_runs_in_python():
    import os
    import subprocess
    import sys

    code = (
        "from huauv_mj.physics import native; from huauv_mj.sim.simulation import Simulation\n"
        "print(native.available())\n"
        "print(Simulation().run(0.1, thrusts=[3.67]*4+[0]*4)['pos'][-1, 2] > 1.9)\n"
    )
    env = dict(os.environ, HUAUV_NATIVE="0")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "True"]


def test_a_weakened_rotor_agrees_between_the_fluids_and_delivers_k_times_u():
    params = VehicleParams(rotor_gain=(0.5, 1, 1, 1, 1, 1, 0.7, 1))
    np.testing.assert_allclose(
        _open_loop(True, params), _open_loop(False, params), rtol=0, atol=1e-10
    )
    model = load_model(params=params)
    data = mujoco.MjData(model)
    data.qpos[2] = 3.0
    data.ctrl[:] = 2.0
    fm = python_fluid.PluginFluid(model, data)
    mujoco.mj_step(model, data)
    assert data.actuator_force[0] == pytest.approx(1.0) and data.actuator_force[1] == 2.0
    assert fm.effective_thrust[0] == pytest.approx(1.0)


def test_rotor_lag_is_a_first_order_filter_and_both_fluids_agree():
    params = VehicleParams(rotor_lag_air=0.0125, rotor_lag_water=0.05)
    np.testing.assert_allclose(
        _open_loop(True, params), _open_loop(False, params), rtol=0, atol=1e-10
    )
    model = load_model(params=params)
    assert model.na == 8
    data = mujoco.MjData(model)
    data.qpos[2] = 3.0
    data.ctrl[:4] = 4.0
    fm = python_fluid.PluginFluid(model, data)
    for k in range(1, 21):
        mujoco.mj_step(model, data)
        # Euler-integrated filter: act_k = U (1 - (1 - dt/tau)^k); force uses act_{k-1}
        expected = 4.0 * (1.0 - (1.0 - 0.001 / 0.0125) ** (k - 1))
        assert data.actuator_force[0] == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert fm.effective_thrust[0] == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_a_lagged_closed_loop_agrees_between_the_fluids():
    params = VehicleParams(rotor_lag_air=0.025, rotor_lag_water=0.1)
    logs = []
    for plugin in (False, True):
        sim = Simulation(
            params=params,
            controller="pid",
            plugin=plugin,
            reference=lambda t: Reference((0.0, 0.0, -1.0 if t < 4.0 else 1.0)),
        )
        logs.append(sim.run(8.0))
    np.testing.assert_allclose(logs[1]["pos"], logs[0]["pos"], rtol=0, atol=1e-10)
    assert logs[0]["pos"][-1, 2] > 0.5  # it still flies out of the water


@pytest.mark.parametrize("plugin", [False, True])
def test_lambda_has_a_phase(plugin):
    """Lambda(t) = s (b + a sin(f t + phase)), in the plugin and in the Python fluid alike;
    phase 0 is the paper's (the other tests' bit-for-bit logs)."""
    params = VehicleParams(uncertainty_phase=0.9, uncertainty_amplitude=0.3)
    sim = Simulation(params=params, plugin=plugin)  # open loop: Lambda is logged alike
    log = sim.run(3.0, thrusts=(2.0,) * 8)
    t = log["t"]
    np.testing.assert_allclose(
        log["disturbance"][:, 2], 0.02 + 0.3 * np.sin(t + 0.9), rtol=0, atol=1e-12
    )
