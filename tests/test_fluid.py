"""The paper's fluid against closed forms and against mj_applyFT, for both implementations:
the huauv.fluid plugin in blend immersion and the Python fluid in mjcb_passive."""

import contextlib
import math

import mujoco
import numpy as np
import pytest

from huauv_mj.core.params import ForceTerms, VehicleParams
from huauv_mj.physics import python_fluid
from huauv_mj.physics.model import load_model
from huauv_mj.sim.simulation import Simulation, Start

NONE = ForceTerms(False, False, False, False, False, False)
KINDS = ("plugin", "python")


@pytest.fixture(params=KINDS)
def kind(request):
    return request.param


def session(m, d, params, kind):
    """The fluid on (m, d): the model's plugin, or the Python fluid's callback."""
    if kind == "python":
        return python_fluid.install(m, params)
    return contextlib.nullcontext(python_fluid.PluginFluid(m, d))


def passive_wrench(params, qpos, qvel=(0,) * 6, ctrl=(0,) * 8, time=0.0, kind="plugin"):
    """qfrc_passive of the free joint after one mj_forward with the fluid installed."""
    m = load_model(params=params, plugin=kind == "plugin")
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    d.qvel[:] = qvel
    d.ctrl[:] = ctrl
    d.time = time
    with session(m, d, params, kind) as fm:
        mujoco.mj_forward(m, d)
    return m, d, fm, d.qfrc_passive[:6].copy()


def quat_about(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis])


@pytest.mark.parametrize("z, medium", [(-2.0, "water"), (3.0, "air")])
def test_buoyancy_closed_form(z, medium, kind):
    p = VehicleParams(terms=ForceTerms(True, False, False, False, False, False))
    rho = p.rho_water if medium == "water" else p.rho_air
    _, _, fm, q = passive_wrench(p, (0, 0, z, 1, 0, 0, 0), kind=kind)
    assert q[2] == pytest.approx(rho * p.volume * p.gravity, rel=1e-12)
    np.testing.assert_allclose(q[[0, 1, 3, 4, 5]], 0.0, atol=1e-15)
    assert fm.density == rho


def test_buoyancy_acts_at_the_centre_of_buoyancy_like_mj_applyFT(kind):
    """A second implementation: MuJoCo's own mj_applyFT with the force at the cob site."""
    p = VehicleParams(terms=ForceTerms(True, False, False, False, False, False))
    quat = quat_about((1, 2, 0.5), 0.6)
    m, d, fm, q = passive_wrench(p, (0.3, -0.2, -2.0, *quat), kind=kind)
    expected = np.zeros(m.nv)
    force = np.array([0, 0, p.rho_water * p.volume * p.gravity])
    mujoco.mj_applyFT(m, d, force, np.zeros(3), d.site("cob").xpos, m.body("huauv").id, expected)
    np.testing.assert_allclose(q, expected[:6], rtol=1e-10, atol=1e-12)
    # restoring: a roll to +x gives a negative roll torque
    _, _, _, q_roll = passive_wrench(p, (0, 0, -2.0, *quat_about((1, 0, 0), 0.3)), kind=kind)
    assert q_roll[3] == pytest.approx(-p.rho_water * p.volume * p.gravity * 0.02 * math.sin(0.3))


def test_drag_opposes_velocity_and_has_the_quadratic_magnitude(kind):
    p = VehicleParams(terms=ForceTerms(False, True, True, False, False, False))
    rng = np.random.default_rng(1)
    for _ in range(20):
        quat = quat_about(rng.normal(size=3), rng.uniform(0, math.pi))
        v = rng.normal(size=3) * 0.5
        w = rng.normal(size=3) * 0.5
        _, d, _, q = passive_wrench(p, (0, 0, -2.0, *quat), (*v, *w), kind=kind)
        assert q[:3] @ v < 0.0
        assert q[3:] @ w < 0.0
    # body-aligned, slow: F = -rho D |v| v / 2 to first order in k dt / m
    _, _, _, q = passive_wrench(p, (0, 0, -2.0, 1, 0, 0, 0), (0, 0, 0.05, 0, 0, 0), kind=kind)
    exact = -0.5 * p.rho_water * p.drag_linear[2] * 0.05 * 0.05
    assert q[2] == pytest.approx(exact, rel=1e-3)


def test_sinking_from_rest_matches_the_closed_forms(kind):
    """Initial acceleration (m - rho_w V) g / m; terminal speed sqrt(2 net / (rho_w D_r))."""
    p = VehicleParams(
        terms=ForceTerms(
            buoyancy=True,
            linear_drag=True,
            angular_drag=True,
            gyroscopic=True,
            medium=True,
            uncertainty=False,
        )
    )
    sim = Simulation(params=p, start=Start(pos=(0, 0, -1.0)), plugin=kind == "plugin")
    log = sim.run(6.0, thrusts=np.zeros(8))
    net = (p.mass - p.rho_water * p.volume) * p.gravity
    a0 = (log["vel"][1, 2] - log["vel"][0, 2]) / (log["t"][1] - log["t"][0])
    assert a0 == pytest.approx(-net / p.mass, rel=0.02)
    terminal = math.sqrt(2 * net / (p.rho_water * p.drag_linear[2]))
    assert -log["vel"][-1, 2] == pytest.approx(terminal, rel=0.005)
    np.testing.assert_allclose(log["pos"][:, :2], 0.0, atol=1e-12)
    np.testing.assert_allclose(log["density"], p.rho_water)


def test_uncertainty_default_scale_and_switch(kind):
    p = VehicleParams(terms=ForceTerms(False, False, False, False, False, True))
    t = 1.3
    lam = 0.02 + 0.2 * math.sin(t)
    _, _, fm, q = passive_wrench(p, (0, 0, 2.0, 1, 0, 0, 0), time=t, kind=kind)
    np.testing.assert_allclose(q[:3], p.mass * lam, rtol=1e-12)
    np.testing.assert_allclose(q[3:], np.array(p.inertia) * lam, rtol=1e-12)
    assert fm.disturbance == (pytest.approx(lam),) * 6
    _, _, _, q2 = passive_wrench(
        p.replace(uncertainty_scale=2.5), (0, 0, 2, 1, 0, 0, 0), time=t, kind=kind
    )
    np.testing.assert_allclose(q2, 2.5 * q, rtol=1e-12)
    _, _, _, q0 = passive_wrench(p.replace(terms=NONE), (0, 0, 2, 1, 0, 0, 0), time=t, kind=kind)
    np.testing.assert_allclose(q0, 0.0)


def test_gyroscopic_torque_is_minus_eta_cross_h(kind):
    p = VehicleParams(terms=ForceTerms(False, False, False, True, False, False))
    ctrl = (4.0, 1.0, 4.0, 1.0, 0, 0, 0, 0)  # rotors 1, 3 spin clockwise (reaction +z)
    w = (0.7, -0.4, 0.2)
    _, _, _, q = passive_wrench(p, (0, 0, 2, 1, 0, 0, 0), (0, 0, 0, *w), ctrl, kind=kind)
    spin = np.sqrt(np.array(ctrl[:4]) / p.b_air) * np.array([-1, 1, -1, 1])
    h = p.rotor_inertia_air * spin.sum()
    np.testing.assert_allclose(q[3:], -np.cross(w, [0, 0, h]), rtol=1e-10, atol=1e-16)


def test_medium_effectiveness_per_rotor(kind):
    p = VehicleParams(terms=ForceTerms(False, False, False, False, True, False))
    ctrl = np.array([3.0] * 4 + [2.0] * 4)
    for z, expect in [
        (1.0, [3.0] * 4 + [0.0] * 4),
        (-1.0, [0.0] * 4 + [2.0] * 4),
        (0.0, [3.0] * 4 + [2.0] * 4),
    ]:
        m, d, fm, q = passive_wrench(p, (0, 0, z, 1, 0, 0, 0), ctrl=ctrl, kind=kind)
        np.testing.assert_allclose(fm.effective_thrust, expect, atol=1e-12)
        mujoco.mj_fwdAcceleration(m, d)
        total = d.qfrc_actuator[:6] + q
        assert total[2] == pytest.approx(sum(expect))
    # thrust never jumps: the effective thrust is continuous in altitude
    # (Lipschitz: at most the smoothstep's peak slope 1.5 / (2 w) times the command)
    m = load_model(params=p, plugin=kind == "plugin")
    d = mujoco.MjData(m)
    zs = np.linspace(-0.3, 0.3, 121)
    thrust = []
    with session(m, d, p, kind) as fm:
        for z in zs:
            d.qpos[:] = (0, 0, z, 1, 0, 0, 0)
            d.ctrl[:] = ctrl
            mujoco.mj_forward(m, d)
            thrust.append(list(fm.effective_thrust))
    bound = 1.5 / (2 * p.rotor_blend) * ctrl * (zs[1] - zs[0])
    assert np.all(np.abs(np.diff(np.array(thrust), axis=0)) <= bound * (1 + 1e-9))
