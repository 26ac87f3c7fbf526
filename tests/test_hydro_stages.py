"""The huauv.fluid plugin under MuJoCo's other entry points: skipped stages, finite-difference
derivatives, mj_copyData, every integrator, MjData made on threads, and the bad input that
only a model with actuators or flags can give."""

from concurrent.futures import ThreadPoolExecutor

import mujoco
import numpy as np
import pytest

from huauv_mj.core.params import ForceTerms, VehicleParams
from huauv_mj.core.water import Water, Wave
from huauv_mj.physics import hydro
from huauv_mj.physics.model import load_model

WAVY = VehicleParams(water=Water(immersion="geometric", waves=(Wave(0.2, 3.0, 0.4),)))
CASES = [VehicleParams(), WAVY]
IDS = ["blend", "geometric+waves"]
CTRL = np.array([3.0, 2.5, 3.5, 3.0, 1.0, -1.0, 0.5, 0.0])


def _at_the_surface(model):
    """The octorotor half in the water, tilted and moving, its rotors commanded: every force
    of both stages (rotor media, medium loss, added mass) is on."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("hover").id)
    data.qpos[:7] = (0.1, 0.0, 0.02, 0.98, 0.1, 0.15, 0.0)
    data.qpos[3:7] /= np.linalg.norm(data.qpos[3:7])
    data.qvel[:6] = (0.2, -0.1, 0.3, 0.5, -0.4, 0.2)
    data.ctrl[:] = CTRL
    return data


@pytest.mark.parametrize("params", CASES, ids=IDS)
@pytest.mark.parametrize("skip", ["mjSTAGE_POS", "mjSTAGE_VEL"])
def test_a_skipped_stage_recomputes_to_the_same_forces_however_often(params, skip):
    """mj_forwardSkip past the passive stage keeps the fluid's qfrc_passive from the last full
    pass; the actuator stage's share must replace itself, not pile up."""
    model = load_model(params=params)
    data = _at_the_surface(model)
    mujoco.mj_forward(model, data)
    passive, qacc = data.qfrc_passive.copy(), data.qacc.copy()
    assert np.abs(passive).max() > 1.0
    for _ in range(3):
        mujoco.mj_forwardSkip(model, data, getattr(mujoco.mjtStage, skip), 0)
        np.testing.assert_allclose(data.qfrc_passive, passive, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(data.qacc, qacc, rtol=1e-12, atol=1e-12)


def _quadruped_at_the_surface():
    """dm_control's quadruped (17 bodies, its added mass coupled through the joints) in the
    fluid as ``huauv fluid-check`` puts it, its CoM at the surface, moving and actuated; its
    constraints off (the added-mass solve takes the last pass's constraint force, which a pass
    without actuation makes otherwise)."""
    import os

    import dm_control

    from huauv_mj.experiments.fluid_check import in_the_water
    from huauv_mj.experiments.fluid_runs import place

    path = os.path.join(os.path.dirname(dm_control.__file__), "suite", "quadruped.xml")
    model, qadr = in_the_water(path, "torso")
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)

    def at_the_surface(model):
        data = mujoco.MjData(model)
        place(model, data, qadr, "com", 0.0)
        data.qvel[:] = np.linspace(-0.5, 0.5, model.nv)
        data.ctrl[:] = 0.5 * model.actuator_ctrlrange[:, 1]
        data.act[:] = data.ctrl[model.actuator_actadr >= 0]  # its actuators are filtered
        return data

    return model, at_the_surface


@pytest.mark.parametrize("vehicle", ["octorotor", "quadruped"])
def test_a_pass_without_actuation_leaves_no_added_mass_behind(vehicle):
    """dm_control's reset forwards with actuation disabled: the passive stage then solves the
    added mass itself. The steps after it must equal those after a plain forward: the
    actuator stage takes that solve back and does its own. On our vehicle (a lone free
    body: the closed-form solve) and on dm_control's quadruped (the joint-space solve). (In
    the paper's blend mode the passive stage has the rotors' gyroscopic torque and medium
    loss, from the commands it sees, and none while actuation is disabled, as the Python
    fluid has them.)"""
    model, start = (load_model(params=WAVY), _at_the_surface)
    if vehicle == "quadruped":
        model, start = _quadruped_at_the_surface()
    plain, quiet = start(model), start(model)
    mujoco.mj_forward(model, plain)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ACTUATION)
    mujoco.mj_forward(model, quiet)
    model.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_ACTUATION)
    assert np.abs(quiet.qacc - plain.qacc).max() > 1e-3  # the actuators were off in that pass
    for data in (plain, quiet):
        for _ in range(3):  # mj_step2 first: the passive stage is not run again
            mujoco.mj_step2(model, data)
            mujoco.mj_step1(model, data)
    # to rounding: the solve is added and taken back (1.8e-5 m apart after 10 ms without)
    for name in ("qpos", "qvel", "qfrc_passive"):
        got, want = getattr(quiet, name), getattr(plain, name)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=name)
    # with the fluid off in between (springs and dampers disabled: MuJoCo zeroes qfrc_passive
    # and skips the plugin's passive stage), nothing is taken back from the zeros
    dsbl = mujoco.mjtDisableBit
    model.opt.disableflags |= int(dsbl.mjDSBL_ACTUATION)
    mujoco.mj_forward(model, quiet)
    model.opt.disableflags &= ~int(dsbl.mjDSBL_ACTUATION)
    model.opt.disableflags |= int(dsbl.mjDSBL_SPRING) | int(dsbl.mjDSBL_DAMPER)
    mujoco.mj_forward(model, quiet)
    np.testing.assert_array_equal(quiet.qfrc_passive, 0.0)


def _state(model, data):
    return np.concatenate([data.qpos, data.qvel])


def _tangent(model, before, after):
    """(after - before) in MuJoCo's tangent space: qpos through mj_differentiatePos."""
    dq = np.empty(model.nv)
    mujoco.mj_differentiatePos(model, dq, 1.0, before[: model.nq], after[: model.nq])
    return np.concatenate([dq, after[model.nq :] - before[model.nq :]])


# the blend mode keeps the Python fluid's gyroscopic torque, from the command seen at
# the passive stage (docs/limitations.md): its B lacks that torque's derivative
FD_CASES = [VehicleParams(terms=ForceTerms().without("gyroscopic")), WAVY]


@pytest.mark.parametrize("params", FD_CASES, ids=["paper-no-gyroscopic", "geometric+waves"])
def test_transition_fd_agrees_with_finite_differences_of_whole_steps(params):
    """mjd_transitionFD perturbs the controls and velocities with skipped stages; its B and
    its velocity columns of A must equal central differences of full mj_step calls."""
    model = load_model(params=params)
    data = _at_the_surface(model)
    mujoco.mj_forward(model, data)
    nv, nu, eps = model.nv, model.nu, 1e-6
    a = np.zeros((2 * nv, 2 * nv))
    b = np.zeros((2 * nv, nu))
    mujoco.mjd_transitionFD(model, data, eps, True, a, b, None, None)

    base = mujoco.MjData(model)

    def step(dqvel=None, dctrl=None):
        mujoco.mj_copyData(base, model, data)
        if dqvel is not None:
            base.qvel[:] += dqvel
        if dctrl is not None:
            base.ctrl[:] += dctrl
        start = _state(model, data)
        mujoco.mj_step(model, base)
        return _tangent(model, start, _state(model, base))

    for j in range(nu):
        e = np.eye(nu)[j] * eps
        column = (step(dctrl=e) - step(dctrl=-e)) / (2 * eps)
        np.testing.assert_allclose(b[:, j], column, rtol=1e-5, atol=1e-6)
    assert np.abs(b[nv:]).max() > 1e-3
    for j in range(6):
        e = np.eye(nv)[j] * eps
        column = (step(dqvel=e) - step(dqvel=-e)) / (2 * eps)
        np.testing.assert_allclose(a[:, nv + j], column, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("params", CASES, ids=IDS)
def test_a_copied_mjdata_continues_exactly_as_its_source(params):
    """mj_copyData mid-run (plugin copy callback), then a skipped-stage pass and 200 steps."""
    model = load_model(params=params)
    source = _at_the_surface(model)
    mujoco.mj_step(model, source, nstep=100)
    copy = mujoco.MjData(model)
    mujoco.mj_copyData(copy, model, source)
    for d in (source, copy):
        mujoco.mj_forwardSkip(model, d, mujoco.mjtStage.mjSTAGE_VEL, 0)
        mujoco.mj_step(model, d, nstep=200)
    np.testing.assert_array_equal(copy.qpos, source.qpos)
    np.testing.assert_array_equal(copy.plugin_state, source.plugin_state)


def _ellipsoid(integrator):
    hydro.load_plugin()
    xml = """<mujoco><option timestep="0.001"/><worldbody><body name="b" pos="0 0 -3">
      <freejoint/><geom type="ellipsoid" size="0.3 0.1 0.05" density="1000"/></body>
      </worldbody></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "b", terms="buoyancy added_mass")
    model = spec.compile()
    model.opt.integrator = getattr(mujoco.mjtIntegrator, integrator)
    return model


@pytest.mark.parametrize(
    "integrator, bound",
    [("mjINT_EULER", 2e-3), ("mjINT_RK4", 1e-6), ("mjINT_IMPLICITFAST", 2e-2)],
)
def test_every_integrator_keeps_the_kirchhoff_energy(integrator, bound):
    """A neutral ellipsoid tumbling with its added mass, 5 s: the added-mass forces do no
    work. RK4 keeps the energy to its own order; Euler to the midpoint predictor's 0.1 %;
    the implicit integrators correct with MuJoCo's rigid-body mass matrix, which has no added
    mass in it, and drift to about 1.2 % (docs/limitations.md)."""
    model = _ellipsoid(integrator)
    data = mujoco.MjData(model)
    data.qvel[:] = (0.4, -0.2, 0.1, 0.5, 1.0, -0.7)
    mujoco.mj_forward(model, data)
    coef = hydro.coefficients(model, data, "b")
    mass = model.body_mass[1] + np.asarray(coef["added_mass"])
    inertia = model.body_inertia[1] + np.asarray(coef["added_inertia"])

    def energy():
        rot = data.ximat[1].reshape(3, 3)
        v = rot.T @ data.qvel[:3]
        w = rot.T @ (data.xmat[1].reshape(3, 3) @ data.qvel[3:])
        return 0.5 * (mass @ v**2 + inertia @ w**2)

    e0 = energy()
    drift = []
    for _ in range(20):
        mujoco.mj_step(model, data, nstep=250)
        drift.append(abs(energy() / e0 - 1))
    assert max(drift) < bound


def test_mjdata_made_on_many_threads_parse_the_same_instance():
    """The configuration is parsed per MjData (reentrant tokenizer, no globals): many made at
    once give the same outputs as one made alone."""
    params = VehicleParams(water=Water(immersion="geometric", waves=(Wave(0.2, 3.0, 0.4),) * 3))
    model = load_model(params=params)

    def outputs(_):
        data = _at_the_surface(model)
        mujoco.mj_step(model, data, nstep=20)
        return data.plugin_state.copy(), data.qpos.copy()

    reference = outputs(0)
    with ThreadPoolExecutor(4) as pool:
        for state, qpos in pool.map(outputs, range(32)):
            np.testing.assert_array_equal(state, reference[0])
            np.testing.assert_array_equal(qpos, reference[1])


ROTOR_BODY = """<mujoco><worldbody><body name="hull"><freejoint/>
  <geom name="hull" type="box" size="0.1 0.1 0.1"/><site name="disc" pos="0 0 0.1"/></body>
  </worldbody>
  <actuator><motor name="up" site="disc" gear="0 0 1 0 0 0"/>
  <motor name="up2" site="disc" gear="0 0 1 0 0 0"/></actuator></mujoco>"""


@pytest.mark.parametrize(
    "config, words",
    [
        ({"rotors": "up up"}, ["hull", "rotors", "'up' is listed twice"]),
        ({"rotors": "down"}, ["hull", "rotors", "no actuator named 'down'"]),
        ({"rotor_water": "0.5"}, ["hull", "rotor_water", "no rotors"]),
        ({"rotors": "up up2", "rotor_water": "1 2 3"}, ["hull", "rotor_water", "2 numbers"]),
        ({"geoms": "hull keel"}, ["hull", "geoms", "no geom 'keel'"]),
        ({"waves": "1 1 0 0"}, ["hull", "waves", "steeper", "0.44"]),
    ],
)
def test_a_bad_rotor_geom_or_wave_fails_the_compile_naming_it(config, words, compile_error):
    message = compile_error(ROTOR_BODY, config)
    for word in words:
        assert word in message, message


def test_a_sleeping_model_is_refused_when_its_data_is_made(capfd, caplog):
    """MuJoCo's compiler makes its trial MjData before it sets the model's flags, so the
    sleep flag is seen, and refused with its reason, when the MjData is made."""
    hydro.load_plugin()
    spec = mujoco.MjSpec.from_string(ROTOR_BODY)
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
    hydro.attach(spec, "hull")
    model = spec.compile()
    with pytest.raises(mujoco.FatalError, match="plugin->init failed"):
        mujoco.MjData(model)
    out = "".join(capfd.readouterr()) + caplog.text  # printed, or logged where absl is in
    assert "body 'hull'" in out and "sleep flag" in out, out
