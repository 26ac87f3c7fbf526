"""Controllers: independence from MuJoCo, allocation, the fixed rate, hover, step, uncertainty."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import controllers
from controllers import Allocator, ControllerError, Reference, Wrench
from controllers.tuning import BacksteppingGains, PIDGains, pid_from_poles
from huauv_mj.core.params import ForceTerms, VehicleParams
from huauv_mj.sim.control_loop import steps_per_period
from huauv_mj.sim.simulation import Simulation, Start

CALM = VehicleParams(terms=ForceTerms(uncertainty=False))
PAPER = VehicleParams()


def test_controllers_do_not_import_mujoco():
    code = "import sys, controllers; controllers.make('robust'); print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    for path in Path(controllers.__file__).parent.glob("*.py"):
        assert "import mujoco" not in path.read_text(), path


def test_pid_from_poles_is_the_closed_form():
    kp, ki, kd = pid_from_poles(2, 3, 1)
    assert (kp, ki, kd) == (11, 6, 6)  # (s+1)(s+2)(s+3) = s^3 + 6 s^2 + 11 s + 6


@pytest.mark.parametrize("z", [3.0, -3.0, 0.0, 0.02, -0.02])
def test_allocation_then_mixing_gives_the_wrench_back(z):
    alloc = Allocator(PAPER)
    rng = np.random.default_rng(2)
    eff = np.array(controllers.nominal.NominalModel(PAPER).layer_effectiveness(z, (0, 0, 0)))
    share = alloc.air_share(z)
    active = np.array([share > 0] * 4 + [share < 1] * 4)
    checked = 0
    for _ in range(200):
        w = Wrench(rng.uniform(0.5, 12.0), tuple(rng.uniform(-0.3, 0.3, 3) * (1, 1, 0.1)))
        f = alloc.allocate(w, z, list(eff))
        at_bound = np.isclose(f, alloc.low) | np.isclose(f, alloc.high)
        if np.any(at_bound & active):
            continue  # a saturated rotor: the wrench may legitimately differ
        np.testing.assert_allclose(alloc.mix(f, eff), [w.thrust, *w.moments], atol=1e-9)
        checked += 1
    assert checked > 100


def test_saturation_keeps_roll_and_pitch_and_gives_up_yaw_then_thrust():
    alloc = Allocator(PAPER)
    f = alloc.allocate(Wrench(30.0, (0.5, 0.0, 0.5)), 3.0)
    assert np.all(f >= alloc.low - 1e-12) and np.all(f <= alloc.high + 1e-12)
    t, roll, pitch, yaw = alloc.mix(f)
    assert roll == pytest.approx(0.5, rel=1e-9)
    assert pitch == pytest.approx(0.0, abs=1e-9)
    assert t < 30.0 and abs(yaw) < 0.5


@pytest.mark.parametrize("rate, n", [(100, 10), (500, 2), (1000, 1), (50, 20)])
def test_steps_per_period(rate, n):
    assert steps_per_period(rate, 0.001) == n


@pytest.mark.parametrize("rate", [300, 0, -100, math.nan, 3000, True])
def test_a_rate_that_does_not_divide_the_timestep_is_an_error(rate):
    with pytest.raises(ControllerError, match="rate"):
        steps_per_period(rate, 0.001)


def test_bad_controller_names_and_gains_are_named():
    with pytest.raises(ControllerError, match="'lqr'.*pid, backstepping, robust"):
        controllers.make("lqr")
    with pytest.raises(ControllerError, match="k2_pos"):
        BacksteppingGains(k2_pos=-3.0)
    with pytest.raises(ControllerError, match="k1_att"):
        BacksteppingGains(k1_att=math.nan)
    with pytest.raises(ControllerError, match=r"kd_pos\[1\]"):
        PIDGains((1, 1, 1), (1, 1, 1), (1, -1, 1), (1, 1, 1), (1, 1, 1), (1, 1, 1))


@pytest.mark.parametrize("name", ["pid", "backstepping", "robust"])
def test_the_rate_is_exact(name):
    sim = Simulation(
        params=CALM, controller=name, rate=50, reference=lambda t: Reference((0.0, 0.0, 2.0))
    )
    sim.run(3.0)
    assert sim.loop.calls == 3.0 * 50
    sim = Simulation(params=CALM, controller=name, reference=lambda t: Reference((0, 0, 2.0)))
    sim.run(2.5)
    assert sim.loop.calls == 2.5 * 100


def _hover(name, params, z, seconds=30.0):
    sim = Simulation(
        params=params,
        controller=name,
        start=Start(pos=(0.3, -0.2, z + 0.5)),
        reference=lambda t: Reference((0.0, 0.0, z)),
    )
    log = sim.run(seconds)
    tail = slice(-1000, None)  # the last 10 s
    err = np.linalg.norm(log["pos"][tail] - (0, 0, z), axis=1).max()
    tilt = np.degrees(np.abs(log["euler"][tail, :2]).max())
    return err, tilt, sim


@pytest.mark.parametrize("z", [2.0, -2.0])
@pytest.mark.parametrize("name", ["pid", "backstepping", "robust"])
def test_hover_without_uncertainty(name, z):
    err, tilt, _ = _hover(name, CALM, z)
    assert err < 0.01 and tilt < 0.5


@pytest.mark.parametrize("z", [2.0, -2.0])
def test_robust_hover_under_the_papers_uncertainty(z):
    err, _, _ = _hover("robust", PAPER, z)
    assert err < 0.01


def test_pure_sign_law_is_available():
    gains = BacksteppingGains(boundary_pos=0.0)
    sim = Simulation(
        params=PAPER,
        start=Start(pos=(0, 0, 2.5)),
        controller=controllers.RobustBackstepping(PAPER, gains),
        reference=lambda t: Reference((0.0, 0.0, 2.0)),
    )
    log = sim.run(20.0)
    assert np.abs(log["pos"][-500:, 2] - 2.0).max() < 0.005  # altitude has no cascade lag


def test_uncertainty_robust_cancels_lambda_plain_backstepping_does_not():
    """On the altitude channel: lambda(t) ends near -Lambda(t); plain backstepping keeps e."""
    _, _, robust = _hover("robust", PAPER, 2.0)
    _, _, plain = _hover("backstepping", PAPER, 2.0)
    t = robust.data.time
    lam_true = 0.02 + 0.2 * math.sin(t)
    assert robust.loop.controller.lam[2] == pytest.approx(-lam_true, abs=0.05)
    assert abs(robust.loop.controller.e2[2]) < 0.02
    # plain backstepping: e2' = -k2 e2 + Lambda leaves |e2| ~ |Lambda| / k2
    assert abs(plain.loop.controller.e2[2]) > 0.01


@pytest.mark.parametrize("name", ["pid", "backstepping", "robust"])
def test_one_metre_altitude_step_in_air_settles_in_the_2_percent_band(name):
    sim = Simulation(
        params=CALM,
        controller=name,
        start=Start(pos=(0, 0, 2.0)),
        reference=lambda t: Reference((0.0, 0.0, 3.0)),
    )
    log = sim.run(15.0)
    z = log["pos"][:, 2]
    outside = np.flatnonzero(np.abs(z - 3.0) > 0.02)
    settle = log["t"][outside[-1] + 1]
    assert settle < 10.0


def test_sensor_noise_is_seeded():
    from huauv_mj.sim.sensing import SensorNoise

    def run(seed):
        sim = Simulation(
            params=CALM,
            controller="pid",
            seed=seed,
            noise=SensorNoise(pos=0.002, vel=0.01, euler=0.001, omega=0.01),
            reference=lambda t: Reference((0.0, 0.0, 2.0)),
        )
        return sim.run(1.0)["pos"]

    np.testing.assert_array_equal(run(4), run(4))
    assert not np.array_equal(run(4), run(5))


@pytest.mark.filterwarnings("ignore:the control loop runs in Python")
def test_a_one_period_delay_applies_the_previous_command():
    class Ramp:
        name = "ramp"

        def reset(self):
            pass

        def update(self, state, ref, t):
            return Wrench(10.0 + 10.0 * t, (0.0, 0.0, 0.0))

    logs = {}
    for delay in (0, 1):
        sim = Simulation(
            params=CALM, controller=Ramp(), reference=lambda t: Reference((0, 0, 2)), delay=delay
        )
        logs[delay] = sim.run(0.1)["ctrl"]
    np.testing.assert_allclose(logs[1][1:], logs[0][:-1], rtol=1e-12)
    assert np.all(logs[1][0] == 0.0)  # nothing had been commanded yet
    with pytest.raises(ControllerError, match="delay"):
        Simulation(controller="pid", reference=lambda t: Reference((0, 0, 2)), delay=-1)
