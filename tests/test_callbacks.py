"""Per-model callbacks (the Python fluid, control loops, users' own forces):
isolation, nesting, and errors that say what failed. The plugin fluid's isolation is in
tests/test_hydro_mechanics.py."""

import mujoco
import numpy as np
import pytest
from dm_control import suite

from huauv_mj.core.params import VehicleParams
from huauv_mj.physics import dispatch, python_fluid
from huauv_mj.physics.model import load_model
from huauv_mj.sim.simulation import Simulation, Start


def _cartpole_trajectory(env, vehicle=None, steps=300):
    ts = env.reset()
    out = [ts.observation["position"].copy()]
    for k in range(steps):
        ts = env.step(np.array([np.sin(0.05 * k)]))
        out.append(np.concatenate([ts.observation["position"], ts.observation["velocity"]]))
        if vehicle is not None:  # interleave: the vehicle steps between cartpole steps
            mujoco.mj_step(*vehicle, nstep=5)
    return out


def test_cartpole_is_untouched_by_a_registered_vehicle():
    env = suite.load("cartpole", "swingup", task_kwargs={"random": 3})
    alone = _cartpole_trajectory(env)
    env.close()
    env = suite.load("cartpole", "swingup", task_kwargs={"random": 3})
    m = load_model(params=VehicleParams(), plugin=False)
    d = mujoco.MjData(m)
    d.qpos[2] = -2.0
    try:
        with (
            python_fluid.install(m),
            dispatch.registered(
                m, dispatch.Phase.CONTROL, lambda m_, d_: None, label="idle_controller"
            ),
        ):
            assert dispatch.is_installed(dispatch.Phase.PASSIVE)
            shared = _cartpole_trajectory(env, vehicle=(m, d))
            with dispatch.suspended():  # building another domain inside a session
                env2 = suite.load("cartpole", "balance", task_kwargs={"random": 1})
            env2.reset()
            env2.step(np.zeros(1))
            env2.close()
    finally:
        env.close()
    # the vehicle really got fluid forces: it sinks slowly at near-terminal speed
    assert -0.36 < d.qvel[2] < -0.2
    for a, b in zip(alone, shared, strict=True):
        np.testing.assert_array_equal(a, b)


def test_two_simulations_with_different_parameters_stay_independent():
    heavy = VehicleParams(mass=1.8, terms=VehicleParams().terms.without("uncertainty"))
    light = VehicleParams(terms=VehicleParams().terms.without("uncertainty"))
    solo = Simulation(params=light, start=Start(pos=(0, 0, -1))).run(1.0, thrusts=np.zeros(8))
    a = Simulation(params=light, start=Start(pos=(0, 0, -1)))
    b = Simulation(params=heavy, start=Start(pos=(0, 0, -1)))
    with a.session(), b.session():
        for _ in range(1000):
            mujoco.mj_step(a.model, a.data)
            mujoco.mj_step(b.model, b.data)
    assert a.data.qpos[2] == pytest.approx(solo["pos"][-1, 2] + solo["vel"][-1, 2] * 0.01, abs=1e-3)
    np.testing.assert_allclose(a.data.time, 1.0)
    assert b.data.qpos[2] < a.data.qpos[2]  # the heavier one sinks faster
    solo_b = Simulation(params=heavy, start=Start(pos=(0, 0, -1)))
    with solo_b.session():
        mujoco.mj_step(solo_b.model, solo_b.data, nstep=1000)
    np.testing.assert_array_equal(solo_b.data.qpos, b.data.qpos)


def test_unregistered_model_gets_no_fluid_forces():
    registered_model = load_model(params=VehicleParams(), plugin=False)
    other = load_model(params=VehicleParams(), plugin=False)
    d = mujoco.MjData(other)
    d.qpos[2] = -2.0
    with python_fluid.install(registered_model):
        mujoco.mj_forward(other, d)
    np.testing.assert_array_equal(d.qfrc_passive, 0.0)


def test_install_nests_and_restores_the_previous_callback():
    seen = []

    def foreign(m, d):
        seen.append(m)

    m1, m2 = load_model(plugin=False), load_model(plugin=False)
    other = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    mujoco.set_mjcb_passive(foreign)
    try:
        with python_fluid.install(m1):
            with python_fluid.install(m2):
                assert dispatch.handlers_for(m2, dispatch.Phase.PASSIVE) == ["fluid"]
            assert dispatch.handlers_for(m2, dispatch.Phase.PASSIVE) == []
            assert dispatch.is_installed(dispatch.Phase.PASSIVE)
            mujoco.mj_forward(other, mujoco.MjData(other))  # passed on to the foreign callback
            assert seen == [other]
        assert mujoco.get_mjcb_passive() is foreign
    finally:
        mujoco.set_mjcb_passive(None)
    assert not dispatch.is_installed(dispatch.Phase.PASSIVE)


def test_exception_in_a_callback_comes_out_of_mj_step_with_context():
    m = load_model()
    d = mujoco.MjData(m)

    def broken(m_, d_):
        raise ZeroDivisionError("rotor table empty")

    with dispatch.registered(m, dispatch.Phase.CONTROL, broken, label="my_controller"):
        with pytest.raises(dispatch.CallbackError, match="my_controller.*rotor table empty"):
            mujoco.mj_step(m, d)
    assert mujoco.get_mjcb_control() is None
    mujoco.mj_step(m, d)  # and the slot is clean again


def test_the_python_reference_refuses_a_model_that_carries_the_plugin():
    with pytest.raises(ValueError, match="plugin=False"):
        with python_fluid.install(load_model()):
            pass


def test_registering_a_non_model_is_a_type_error():
    with pytest.raises(TypeError, match="MjModel"):
        with dispatch.registered("not a model", dispatch.Phase.PASSIVE, print, label="x"):
            pass
