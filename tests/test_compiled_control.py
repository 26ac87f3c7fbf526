"""The compiled control loop against the Python reference: the same logs, bit for bit."""

import ctypes

import mujoco
import numpy as np
import pytest

from controllers import PID, Reference
from huauv_mj import native, scenarios
from huauv_mj.compiled_control import CompiledControlError, unsupported
from huauv_mj.params import ParameterError, VehicleParams
from huauv_mj.sensing import SensorNoise
from huauv_mj.simulation import Simulation, SimulationDiverged

pytestmark = pytest.mark.skipif(
    not native.available(), reason="compiled callbacks unavailable (no compiler or HUAUV_NATIVE=0)"
)

CONTROLLERS = ("pid", "backstepping", "robust")
UNCERTAIN = VehicleParams().replace(uncertainty_scale=1.0)


def _pair(scenario, controller, duration, log_rate=None, smooth=False, **kwargs):
    """(Python log, C log, Python sim, C sim) for the same run."""
    sc = scenarios.get(scenario)
    out = []
    for compiled in (False, True):
        sim = Simulation(
            controller=controller,
            reference=sc.reference(smooth=smooth),
            start=sc.start,
            compiled_control=compiled,
            **kwargs,
        )
        out.append((sim.run(duration, log_rate=log_rate), sim))
    return out[0][0], out[1][0], out[0][1], out[1][1]


def _assert_same(a, b):
    assert a.arrays.keys() == b.arrays.keys()
    for key in a.arrays:
        np.testing.assert_array_equal(b[key], a[key], err_msg=key)


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize(
    ("scenario", "duration"), [("water-to-air", 12.0), ("air-to-water", 12.0), ("figure8", 6.0)]
)
def test_thecompiled_loop_gives_the_python_loops_log_bit_for_bit(controller, scenario, duration):
    a, b, py, c = _pair(scenario, controller, duration, params=UNCERTAIN)
    _assert_same(a, b)
    assert c.compiled_loop is None and py.loop.calls == c.loop.calls == 100 * duration
    assert np.isfinite(b["wrench"]).all()


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_thinned_logs_and_smooth_references_agree(controller):
    a, b, _, _ = _pair("surface-to-water", controller, 10.0, log_rate=20.0, smooth=True)
    assert len(a["t"]) == 200
    _assert_same(a, b)


@pytest.mark.parametrize("controller", ("pid", "robust"))
def test_faults_agree_noise_delay_weak_rotor_and_lag(controller):
    plant = UNCERTAIN.replace(
        mass=1.6,
        rotor_gain=(1.0, 0.7, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
        rotor_lag_air=0.03,
        rotor_lag_water=0.05,
    )
    noise = SensorNoise(pos=0.005, vel=0.01, euler=0.003, omega=0.01)
    a, b, py, c = _pair(
        "water-to-air", controller, 10.0, params=plant, noise=noise, seed=4, delay=2
    )
    _assert_same(a, b)
    assert py.loop.rng.random() == c.loop.rng.random()  # the same draws were taken


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_state_goes_back_to_python_and_a_second_run_continues_it(controller):
    runs = []
    for compiled in (False, True):
        sim = Simulation(
            controller=controller,
            params=UNCERTAIN,
            reference=lambda t: Reference((0.3, -0.2, 1.0 if t < 3.0 else -1.0)),
            compiled_control=compiled,
            delay=1,
        )
        first = sim.run(4.0)
        second = sim.run(4.0)
        runs.append((first, second, sim.loop))
    (a1, a2, pa), (b1, b2, pb) = runs
    _assert_same(a1, b1)
    _assert_same(a2, b2)
    for name in ("_int_pos", "_int_att", "lam", "e2", "_t_prev", "last_attitude_ref"):
        assert getattr(pb.controller, name, None) == getattr(pa.controller, name, None), name
    assert pb._pending == pa._pending and pb.last_command == pa.last_command
    assert pb.last_wrench == pa.last_wrench and pb.last_reference == pa.last_reference
    if controller == "robust":
        assert any(abs(x) > 1e-3 for x in pb.controller.lam)  # the adaptive terms moved


def test_a_diverging_run_stops_at_the_same_row_with_the_same_cause():
    wild = VehicleParams().replace(uncertainty_scale=400.0)
    outcomes = []
    for compiled in (False, True):
        sim = Simulation(
            controller="pid",
            params=wild,
            reference=lambda t: Reference((0.0, 0.0, 2.0)),
            compiled_control=compiled,
        )
        with pytest.raises(SimulationDiverged) as err:
            sim.run(20.0, log_rate=20.0)
        outcomes.append((err.value.cause, err.value.time))
    assert outcomes[0] == outcomes[1]
    assert 0.0 < outcomes[0][1] < 20.0


def test_who_runs_in_c_and_who_does_not():
    class Custom(PID):
        pass

    ref = lambda t: Reference((0.0, 0.0, 2.0))  # noqa: E731
    sim = Simulation(controller=Custom(), reference=ref)
    with sim.session(compiled_loop=True):
        assert sim.compiled_loop is None  # a subclass may change the law: Python runs it
    with pytest.raises(ParameterError, match="no C port"):
        with Simulation(controller=Custom(), reference=ref, compiled_control=True).session(
            compiled_loop=True
        ):
            pass
    with pytest.raises(ParameterError, match="fluid is evaluated in Python"):
        with Simulation(
            controller="pid", reference=ref, compiled=False, compiled_control=True
        ).session(compiled_loop=True):
            pass
    stock = Simulation(controller="pid", reference=ref)
    with stock.session(compiled_loop=True):
        assert stock.compiled_loop is not None  # the default where C is available
    assert stock.compiled_loop is None  # and only for the session
    with stock.session():  # stepping by hand: the Python loop, which needs no table
        mujoco.mj_step(stock.model, stock.data, nstep=100)
        assert stock.compiled_loop is None and stock.loop.calls == 10


def test_an_update_without_a_prepared_reference_fails_loudly():
    sim = Simulation(controller="robust", reference=lambda t: Reference((0.0, 0.0, 2.0)))
    with sim.session(compiled_loop=True):
        cl = sim.compiled_loop
        mujoco.mj_step(sim.model, sim.data, nstep=5)  # nothing prepared
        with pytest.raises(CompiledControlError, match="no reference"):
            cl.check(sim.data.time)


def test_another_model_steps_untouched_inside_a_compiled_session():
    xml = '<mujoco><worldbody><body><joint name="hinge" type="hinge" axis="0 1 0"/><geom type="capsule" size="0.1" fromto="0 0 0 0 0 -1"/></body></worldbody><actuator><motor joint="hinge"/></actuator></mujoco>'  # noqa: E501
    other = mujoco.MjModel.from_xml_string(xml)

    def swing():
        d = mujoco.MjData(other)
        d.qpos[0], d.ctrl[0] = 0.5, 0.1
        mujoco.mj_step(other, d, nstep=500)
        return d.qpos.copy(), d.ctrl.copy()

    alone = swing()
    sim = Simulation(controller="pid", reference=lambda t: Reference((0.0, 0.0, 2.0)))
    with sim.session(compiled_loop=True):
        inside = swing()
        assert sim.loop.calls == 0
    np.testing.assert_array_equal(inside[0], alone[0])
    np.testing.assert_array_equal(inside[1], alone[1])


def _clock() -> int | None:
    lay = native.layer()
    return ctypes.c_void_p.in_dll(lay._mujoco, "mjcb_time").value


def test_the_profiler_clock_is_out_only_while_a_run_is_active_and_physics_is_unchanged():
    before = _clock()
    assert before is not None  # the bindings install it
    with native.profiler_suspended():
        with native.profiler_suspended():
            assert _clock() is None
        assert _clock() is None
    assert _clock() == before
    logs = []
    for profiler in (False, True):
        sim = Simulation(
            controller="robust", reference=lambda t: Reference((0, 0, 1.0)), profiler=profiler
        )
        logs.append(sim.run(2.0))
        assert _clock() == before
    _assert_same(logs[0], logs[1])


def test_sensors_are_evaluated_only_on_request_and_do_not_change_the_physics():
    logs, data = [], []
    for sensors in (False, True):
        sim = Simulation(
            controller="pid", reference=lambda t: Reference((0, 0, 1.0)), sensors=sensors
        )
        logs.append(sim.run(2.0))
        data.append(sim.data.sensordata.copy())
    _assert_same(logs[0], logs[1])
    assert not data[0].any()
    imu_pos = data[1][-3:]  # framepos of the imu site: the vehicle's position
    assert abs(imu_pos[2] - logs[1]["pos"][-1][2]) < 0.05


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_saturating_commands_agree_including_the_yaw_bisection(controller, monkeypatch):
    from controllers import allocation

    counts = {"saturated": 0, "spreads": 0}
    fast, spread = allocation._unsaturated, allocation._spread

    def counted_fast(*args):
        out = fast(*args)
        counts["saturated"] += out is None
        return out

    def counted_spread(v):
        counts["spreads"] += 1
        return spread(v)

    monkeypatch.setattr(allocation, "_unsaturated", counted_fast)
    monkeypatch.setattr(allocation, "_spread", counted_spread)

    def violent(t):  # a far set point and a half-turn of yaw: every limit acts
        return Reference((6.0, -6.0, 9.0) if t > 0.5 else (0.0, 0.0, 2.0), yaw=3.0 * (t > 1.0))

    logs = []
    for compiled in (False, True):
        sim = Simulation(controller=controller, reference=violent, compiled_control=compiled)
        logs.append(sim.run(4.0))
        if not compiled:
            assert counts["saturated"] > 50  # the priority rules ran ...
            assert counts["spreads"] > 30 * counts["saturated"] // 4  # ... with the bisection
    _assert_same(logs[0], logs[1])


def test_non_default_gains_and_options_are_copied_not_assumed():
    from controllers import Backstepping, RobustBackstepping
    from controllers.tuning import BacksteppingGains, PIDGains, PIDSchedule, default_pid

    air = default_pid().air
    no_integral = PIDGains(**{**air.__dict__, "ki_pos": (0.0, 0.0, 0.0), "ki_att": (0.0,) * 3})
    builds = [
        lambda: PID(gains=PIDSchedule(no_integral, no_integral), max_tilt=0.3),
        lambda: Backstepping(drag="measured", ref_rate_filter=0.0),
        lambda: RobustBackstepping(gains=BacksteppingGains(boundary_pos=0.0, k3_att=3.0)),
    ]
    for build in builds:
        logs = []
        for compiled in (False, True):
            sim = Simulation(
                controller=build(),
                params=UNCERTAIN,
                reference=lambda t: Reference((1.0, 0.5, -1.0 if t < 4.0 else 1.5), yaw=0.5),
                compiled_control=compiled,
            )
            assert unsupported(sim.loop) is None  # so compiled=True really runs in C
            logs.append(sim.run(8.0))
            assert sim.loop.calls == 800
        _assert_same(logs[0], logs[1])


def test_a_run_after_stepping_by_hand_keeps_the_loops_schedule():
    ref = lambda t: Reference((0.3, -0.2, 1.5))  # noqa: E731
    for hand, mode in ((5, None), (10, True)):  # mid-period: Python runs it; on a boundary: C
        out = []
        for compiled in (False, mode):
            sim = Simulation(controller="pid", reference=ref, compiled_control=compiled)
            with sim.session():
                mujoco.mj_step(sim.model, sim.data, nstep=hand)
            assert sim.loop.calls == 1 and sim.loop._next_step == 10
            if hand == 5 and compiled is None:
                strict = Simulation(controller="pid", reference=ref, compiled_control=True)
                with strict.session():
                    mujoco.mj_step(strict.model, strict.data, nstep=hand)
                with pytest.raises(ParameterError, match="inside a control period"):
                    strict.run(1.0)
            out.append((sim.run(1.0), sim.run(0.5), sim.loop))
        (a1, a2, pa), (b1, b2, pb) = out
        _assert_same(a1, b1)
        _assert_same(a2, b2)
        assert pa.calls == pb.calls == 1 + 150  # every 10 steps from the first update
        assert (pa._next_step, pa._last_step) == (pb._next_step, pb._last_step)


def test_what_the_c_loop_cannot_honour_runs_in_python():
    from controllers import Backstepping

    ref = lambda t: Reference((0.5, 0.0, 1.0))  # noqa: E731
    sim = Simulation(controller="pid", reference=ref, delay=native.DELAY_MAX)
    assert "delay" in unsupported(sim.loop)
    sim.run(1.0)  # in Python
    short = Simulation(controller="pid", reference=ref, delay=native.DELAY_MAX - 1)
    assert unsupported(short.loop) is None
    flipped = Backstepping()
    flipped.robust = True  # the law reads the flag, so C must too
    a, b = [
        Simulation(controller=c, reference=ref, params=UNCERTAIN, compiled_control=cc).run(3.0)
        for c, cc in ((flipped, True), (Backstepping(), True))
    ]
    assert not np.array_equal(a["wrench"], b["wrench"])
    with pytest.raises(ParameterError, match="increase"):
        scenarios.StepReference((0, 0, 0), (scenarios.MISSION[1], scenarios.MISSION[0]))


def test_another_control_handler_on_the_model_sends_the_loop_to_python():
    from huauv_mj import callbacks

    sim = Simulation(controller="robust", reference=lambda t: Reference((0, 0, 1.0)))
    seen = []
    with callbacks.registered(
        sim.model, callbacks.Phase.CONTROL, lambda m, d: seen.append(d.time), label="spy"
    ):
        log = sim.run(0.5)
    assert len(seen) == 500 and sim.loop.calls == 50 and np.isfinite(log["pos"]).all()


def test_a_world_limit_crossing_reports_the_same_time_with_any_log_rate():
    ref = lambda t: Reference((0.0, 0.0, 60.0))  # noqa: E731
    z = Simulation(controller="pid", reference=ref).run(3.0)["pos"][:, 2]
    limit = 0.5 * (z[255] + z[256])  # crossed inside a 256-update table
    outcomes = []
    for compiled in (False, True):
        sim = Simulation(
            controller="pid", reference=ref, compiled_control=compiled, world_limit=limit
        )
        with pytest.raises(SimulationDiverged) as err:
            sim.run(3.0, log_rate=100 / 3)
        outcomes.append((err.value.cause, err.value.time))
    assert outcomes[0] == outcomes[1]


def test_another_handler_keeps_the_python_loops_own_schedule_after_hand_stepping():
    from huauv_mj import callbacks

    ref = lambda t: Reference((0.0, 0.0, 2.0))  # noqa: E731
    sim = Simulation(controller="pid", reference=ref)
    with sim.session():
        mujoco.mj_step(sim.model, sim.data, nstep=3)
    updates = []
    inner = sim.loop.control

    def spy(m, d):
        before = sim.loop.calls
        inner(m, d)
        if sim.loop.calls > before:
            updates.append(round(d.time / 0.001))

    sim.loop.control = spy
    with callbacks.registered(sim.model, callbacks.Phase.CONTROL, lambda m, d: None, label="x"):
        sim.run(0.1)
    assert updates == list(range(10, 110, 10))  # the loop's schedule: every 10 steps from 0
