"""The wave-aware crossing (controllers.wave) and the surface sensor it reads (State.surface):
the sensor against the plugin's own surface, the law against robust backstepping."""

import math

import numpy as np
import pytest

from controllers import Reference, RobustBackstepping, State, WaveAware, Wrench
from controllers.base import ControllerError
from controllers.cascade import A_MIN
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.vehicles import info
from huauv_mj.core.water import Sea, Water
from huauv_mj.experiments import scenarios
from huauv_mj.physics import hydro
from huauv_mj.sim.sensing import SensorNoise
from huauv_mj.sim.simulation import Simulation

DT = 0.01
LEVEL = (0.0, 0.0, 0.0)


class _Recorder:
    """A Python controller that logs what it measures and asks for a fixed wrench."""

    name = "recorder"

    def __init__(self) -> None:
        self.rows: list[tuple[float, ...]] = []

    def update(self, state, ref, t):
        self.rows.append((t, *state.pos, state.surface))
        return Wrench(14.0, LEVEL)


def _record(noise=None, start=(0.3, 0.2, -0.1)):
    water = Water(waves=Sea(0.3, 2.7, 1.0, 0.0, 0.0, 16, 3).waves())
    params = VehicleParams(water=water)
    rec = _Recorder()
    sim = Simulation(controller=rec, params=params, noise=noise, seed=5,
                     reference=scenarios.get("water-to-air").reference(),
                     start=scenarios.Start(pos=start))  # fmt: skip
    sim.run(1.0)
    rows = np.array(rec.rows)
    eta = np.array([hydro.surface(sim.model, sim.data, info(params).body, r[None, 1:3], r[0])[0][0]
                    for r in rows])  # fmt: skip
    return rows, eta


def test_the_surface_sensor_reads_the_height_above_the_plugins_waves():
    """State.surface is z - eta(x, y, t), eta the plugin's own surface at the update's time
    (hydro.surface), exactly: the sensor and the physics share one formula."""
    rows, eta = _record()
    assert np.ptp(eta) > 0.01  # the sea moves under the vehicle
    np.testing.assert_array_equal(rows[:, 4], rows[:, 3] - eta)


def test_surface_noise_has_its_sigma_and_leaves_the_other_readings_alone():
    """SensorNoise(surface=s) adds N(0, s^2) to State.surface only: the positions, and so the
    run, are those of the noiseless sensor."""
    clean, _ = _record()
    noisy, _ = _record(SensorNoise(surface=0.05))
    np.testing.assert_array_equal(noisy[:, :4], clean[:, :4])
    err = noisy[:, 4] - clean[:, 4]
    assert err.std() == pytest.approx(0.05, rel=0.2) and abs(err.mean()) < 0.02


def test_no_water_surface_reads_nan():
    assert math.isnan(State(LEVEL, LEVEL, LEVEL, LEVEL).surface)


def _drive(law, state, ref, steps=40):
    outs = []
    for k in range(steps):
        w = law.update(state, ref, k * DT)
        outs.append((w.thrust, *w.moments, *law.last_attitude_ref, *law.lam))
    return np.array(outs)


def test_dry_and_far_from_the_surface_it_is_robust_backstepping_bit_for_bit():
    """2 m above a calm surface, the set point laterally where the law starts, climbing
    demand well above a_min and no tilt error beyond the floor's reach: eq. 23's law exactly."""
    state = State((0.1, -0.2, 1.8), (0.05, 0.0, 0.1), (0.02, -0.01, 0.3), (0.1, 0.0, 0.0), 1.8)
    ref = Reference((0.1, -0.2, 2.0), yaw=0.3)
    np.testing.assert_array_equal(_drive(WaveAware(), state, ref),
                                  _drive(RobustBackstepping(), state, ref))  # fmt: skip


def test_wet_it_holds_level_and_holds_lambda():
    """Under the surface with 1 m of lateral error: no tilt is asked for (the lateral set point
    is where the vehicle is) and every lambda stays where it was; robust backstepping on the
    same reference with x, y replaced by the state's gives the same wrench."""
    state = State((1.0, -0.5, -1.0), LEVEL, LEVEL, LEVEL, -1.0)
    ref = Reference((0.0, 0.0, 2.0))
    wave = _drive(WaveAware(a_min=A_MIN), state, ref)
    np.testing.assert_array_equal(wave[:, 4:6], 0.0)  # level
    np.testing.assert_array_equal(wave[:, 7:], 0.0)  # lambda held
    robust = RobustBackstepping()
    held = Reference((1.0, -0.5, 2.0))
    for k in range(wave.shape[0]):
        w = robust.update(state, held, k * DT)
        robust.memory[0].lam[:] = 0.0
        np.testing.assert_array_equal(wave[k, :4], (w.thrust, *w.moments))


def test_dry_the_lateral_set_point_comes_back_at_lateral_speed():
    """Wet at (2, 0), then dry: the law's lateral reference moves from (2, 0) towards the set
    point (0, 0) at lateral_speed, then rests on it."""
    law = WaveAware(lateral_speed=0.5)
    ref = Reference((0.0, 0.0, 2.0))
    law.update(State((2.0, 0.0, -0.5), LEVEL, LEVEL, LEVEL, -0.5), ref, 0.0)
    dry = State((2.0, 0.0, 1.0), LEVEL, LEVEL, LEVEL, 1.0)
    xs = []
    for k in range(1, 501):
        law.update(dry, ref, k * DT)
        xs.append(float(law._ref[0].pos[0]))
    assert xs[0] == pytest.approx(2.0 - 0.5 * DT, abs=1e-12)
    assert xs[199] == pytest.approx(2.0 - 0.5 * 200 * DT, abs=1e-9)  # 1 m in 2 s
    assert xs[-1] == 0.0


def test_diving_deep_under_the_surface_it_comes_back_to_the_set_point_and_adapts():
    """A dive (set point under water): wet at (2, 0) just under the surface, then a
    clearance deeper: the lateral reference moves towards the set point at lateral_speed, and
    lambda adapts again (robust backstepping's, on that reference). In the band of the
    surface it still holds level and lambda."""
    law = WaveAware(lateral_speed=0.5, clearance=0.3)
    ref = Reference((0.0, 0.0, -2.0))
    law.update(State((2.0, 0.0, -0.2), LEVEL, LEVEL, LEVEL, -0.2), ref, 0.0)  # the band
    assert float(law._ref[0].pos[0]) == 2.0 and np.all(law.lam == 0.0)
    deep = State((2.0, 0.0, -1.5), LEVEL, LEVEL, LEVEL, -1.5)
    xs = []
    for k in range(1, 201):
        law.update(deep, ref, k * DT)
        xs.append(float(law._ref[0].pos[0]))
    assert xs[0] == pytest.approx(2.0 - 0.5 * DT, abs=1e-12)
    assert xs[-1] == pytest.approx(2.0 - 0.5 * 200 * DT, abs=1e-9)
    assert np.any(law.lam != 0.0)  # adapting
    takeoff = WaveAware(clearance=0.3)  # the same depth, the set point in air: wet
    takeoff.update(deep, Reference((0.0, 0.0, 2.0)), 0.0)
    assert float(takeoff._ref[0].pos[0]) == 2.0 and np.all(takeoff.lam == 0.0)


def test_dry_a_tilt_error_keeps_the_thrust_floor():
    """Dry, 1.5 m above its set point and falling-free demand: with a 0.3 rad tilt error the
    thrust stays at thrust_floor m g (the rotors keep their authority over the attitude);
    level, it is robust backstepping's demand."""
    law = WaveAware(thrust_floor=0.6, tilt_scale=0.2)
    mg = float(law.model.record.mass * law.model.record.gravity)
    ref = Reference((0.0, 0.0, 2.0))
    tilted = State((0.0, 0.0, 3.5), (0.0, 0.0, 2.0), (0.3, 0.0, 0.0), LEVEL, 3.5)
    assert law.update(tilted, ref, 0.0).thrust == pytest.approx(0.6 * mg, rel=1e-12)
    level = State((0.0, 0.0, 3.5), (0.0, 0.0, 2.0), LEVEL, LEVEL, 3.5)
    free = WaveAware().update(level, ref, 0.0).thrust
    assert free < 0.6 * mg


def test_dry_the_altitude_set_point_stays_clear_of_the_highest_surface():
    """After a crest 0.4 m high passed under it, a set point 0.5 m up is raised to
    eta_max + clearance = 0.7 m."""
    law = WaveAware(clearance=0.3)
    ref = Reference((0.0, 0.0, 0.5))
    law.update(State((0.0, 0.0, 0.9), LEVEL, LEVEL, LEVEL, 0.5), ref, 0.0)  # eta 0.4
    law.update(State((0.0, 0.0, 0.9), LEVEL, LEVEL, LEVEL, 0.9), ref, DT)  # eta 0
    assert float(law._ref[0].pos[2]) == pytest.approx(0.7, abs=1e-12)


@pytest.mark.parametrize("field", ["clearance", "rate_filter", "lateral_speed", "tilt_scale"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan])
def test_bad_parameters_are_refused_by_name(field, value):
    with pytest.raises(ControllerError, match=field):
        WaveAware(**{field: value})


def test_the_controllers_page_states_the_laws_defaults():
    """docs/controllers.md quotes WaveAware's defaults: checked against its signature."""
    import inspect
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "controllers.md").read_text()
    d = {k: v.default for k, v in inspect.signature(WaveAware.__init__).parameters.items()}
    assert f"`clearance` = {d['clearance']:g} m" in text
    assert f"`lateral_speed` = {d['lateral_speed']:g} m/s" in text
    assert f"`thrust_floor` = {d['thrust_floor']:g} mg" in text
    assert f"from {d['tilt_scale']:g} rad" in text
    assert f"`a_min` = {d['a_min']:g} m/s²" in text
