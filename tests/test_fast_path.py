"""The control loop's update compiled (numba, called from the rate divider in C) against the
same source run as Python: the same logs, bit for bit."""

import ctypes
import warnings

import mujoco
import numpy as np
import pytest
from conftest import requires

import controllers
from controllers import PID, Reference
from huauv_mj.core import jit
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.experiments import scenarios
from huauv_mj.physics import native
from huauv_mj.sim.sensing import SensorNoise
from huauv_mj.sim.simulation import Simulation, SimulationDiverged

pytestmark = requires(jit.enabled(), f"no fast path: {jit.why_disabled()}")

CONTROLLERS = tuple(controllers.CONTROLLERS)  # the extension robust-aw too
UNCERTAIN = VehicleParams().replace(uncertainty_scale=1.0)


def _pair(scenario, controller, duration, log_rate=None, smooth=False, **kwargs):
    """(Python log, compiled log, Python sim, compiled sim) for the same run."""
    sc = scenarios.get(scenario)
    out = []
    for fast in (False, True):
        build = controller() if callable(controller) else controller
        sim = Simulation(
            controller=build, reference=sc.reference(smooth=smooth), start=sc.start, fast=fast,
            **kwargs,
        )  # fmt: skip
        assert sim.loop.fast is fast
        out.append((sim.run(duration, log_rate=log_rate), sim))
    return out[0][0], out[1][0], out[0][1], out[1][1]


def _assert_same(a, b):
    assert a.arrays.keys() == b.arrays.keys()
    for key in a.arrays:
        np.testing.assert_array_equal(b[key], a[key], err_msg=key)


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize(
    ("scenario", "duration"), [("water-to-air", 8.0), ("air-to-water", 8.0), ("figure8", 4.0)]
)
def test_the_compiled_loop_gives_the_python_loops_log_bit_for_bit(controller, scenario, duration):
    a, b, py, c = _pair(scenario, controller, duration, params=UNCERTAIN)
    _assert_same(a, b)
    assert py.loop.calls == c.loop.calls == 100 * duration
    assert np.isfinite(b["wrench"]).all()


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_thinned_logs_and_smooth_references_agree(controller):
    a, b, _, _ = _pair("surface-to-water", controller, 6.0, log_rate=20.0, smooth=True)
    assert len(a["t"]) == 120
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
    a, b, py, c = _pair("water-to-air", controller, 6.0, params=plant, noise=noise, seed=4, delay=2)
    _assert_same(a, b)
    assert py.loop.rng.random() == c.loop.rng.random()  # the same draws were taken


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_state_carries_over_and_a_second_run_continues_it(controller):
    runs = []
    for fast in (False, True):
        sim = Simulation(
            controller=controller,
            params=UNCERTAIN,
            reference=lambda t: Reference((0.3, -0.2, 1.0 if t < 3.0 else -1.0)),
            fast=fast,
            delay=1,
        )
        first = sim.run(3.0)
        second = sim.run(3.0)
        runs.append((first, second, sim.loop))
    (a1, a2, pa), (b1, b2, pb) = runs
    _assert_same(a1, b1)
    _assert_same(a2, b2)
    assert pa.controller.memory.tobytes() == pb.controller.memory.tobytes()
    np.testing.assert_array_equal(pa.pending, pb.pending)
    assert pb.last_command == pa.last_command and pb.last_wrench == pa.last_wrench
    assert pb.last_reference == pa.last_reference and pa.calls == pb.calls == 600
    if controller == "robust":
        assert np.abs(pb.controller.lam).max() > 1e-3  # the adaptive terms moved


def test_a_diverging_run_stops_at_the_same_row_with_the_same_cause():
    wild = VehicleParams().replace(uncertainty_scale=400.0)
    outcomes = []
    for fast in (False, True):
        sim = Simulation(
            controller="pid", params=wild, reference=lambda t: Reference((0, 0, 2.0)), fast=fast
        )
        with pytest.raises(SimulationDiverged) as err:
            sim.run(20.0, log_rate=20.0)
        outcomes.append((err.value.cause, err.value.time))
    assert outcomes[0] == outcomes[1]
    assert 0.0 < outcomes[0][1] < 20.0


def test_who_runs_compiled_and_who_runs_in_python():
    class Custom(PID):  # a subclass keeps its law function: compiled
        pass

    class Duck:  # the Controller interface, no law function: its update in Python, the
        name = "duck"  # rest of the loop compiled (huauv_mj.sim.python_law), no warning

        def reset(self):
            pass

        def update(self, state, ref, t):
            return PID().update(state, ref, t)

    ref = lambda t: Reference((0.0, 0.0, 2.0))  # noqa: E731
    assert Simulation(controller=Custom(), reference=ref).loop.fast
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        duck = Simulation(controller=Duck(), reference=ref)
    assert duck.loop.fast and duck.loop.native_entry(duck.model) is not None
    assert np.isfinite(duck.run(0.2)["pos"]).all()
    assert Simulation(controller=Duck(), reference=ref, fast=True).loop.fast
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plain = Simulation(controller="pid", reference=ref, fast=False)  # asked: no warning
    assert not plain.loop.fast and plain.loop.native_entry(plain.model) is None
    python_fluid = Simulation(controller="pid", reference=ref, plugin=False)
    with python_fluid.session():  # its hooks must see every update: no C entry
        assert python_fluid.loop.native_entry(python_fluid.model) is None
    stock = Simulation(controller="pid", reference=ref)
    assert stock.loop.native_entry(stock.model) is not None
    with stock.session():  # stepping by hand: each update tabulates its own reference
        mujoco.mj_step(stock.model, stock.data, nstep=100)
    assert stock.loop.calls == 10


def test_a_law_that_does_not_compile_runs_in_python_and_says_why():
    import decimal

    from controllers.pid import pid_law

    def broken_law(p, mem, nm, s, ref, t, out):
        pid_law(p, mem, nm, s, ref, t, out)
        out.thrust = out.thrust + float(decimal.Decimal(0))  # a Python object: not compilable

    class Broken(PID):
        law = staticmethod(broken_law)

    with pytest.warns(RuntimeWarning, match="did not compile"):
        sim = Simulation(controller=Broken(), reference=lambda t: Reference((0.0, 0.0, 2.0)))
    assert not sim.loop.fast
    assert np.isfinite(sim.run(0.1)["pos"]).all()


def test_another_model_steps_untouched_inside_a_session():
    xml = '<mujoco><worldbody><body><joint name="hinge" type="hinge" axis="0 1 0"/><geom type="capsule" size="0.1" fromto="0 0 0 0 0 -1"/></body></worldbody><actuator><motor joint="hinge"/></actuator></mujoco>'  # noqa: E501
    other = mujoco.MjModel.from_xml_string(xml)

    def swing():
        d = mujoco.MjData(other)
        d.qpos[0], d.ctrl[0] = 0.5, 0.1
        mujoco.mj_step(other, d, nstep=500)
        return d.qpos.copy(), d.ctrl.copy()

    alone = swing()
    sim = Simulation(controller="pid", reference=lambda t: Reference((0.0, 0.0, 2.0)))
    with sim.session():
        inside = swing()
        assert sim.loop.calls == 0
    np.testing.assert_array_equal(inside[0], alone[0])
    np.testing.assert_array_equal(inside[1], alone[1])


def _clock() -> int | None:
    lay = native.layer()
    return ctypes.c_void_p.in_dll(lay._mujoco, "mjcb_time").value


@requires(native.available(), "the compiled divider is off")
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
        counts["saturated"] += not out
        return out

    def counted_spread(v, n):
        counts["spreads"] += 1
        return spread(v, n)

    def violent(t):  # a far set point and a half-turn of yaw: every limit acts
        return Reference((6.0, -6.0, 9.0) if t > 0.5 else (0.0, 0.0, 2.0), yaw=3.0 * (t > 1.0))

    logs = []
    for speed in (False, True):
        with monkeypatch.context() as patch:  # counted in Python; compiled code is not
            if not speed:
                patch.setattr(allocation, "_unsaturated", counted_fast)
                patch.setattr(allocation, "_spread", counted_spread)
            sim = Simulation(controller=controller, reference=violent, fast=speed)
            logs.append(sim.run(3.0))
    assert counts["saturated"] > 50  # the priority rules ran ...
    assert counts["spreads"] > 30 * counts["saturated"] // 4  # ... with the bisection
    _assert_same(logs[0], logs[1])


def test_non_default_gains_and_options_are_read_from_the_object():
    from controllers import Backstepping, RobustBackstepping
    from controllers.tuning import BacksteppingGains, PIDGains, PIDSchedule, default_pid

    air = default_pid().air
    no_integral = PIDGains(**{**air.__dict__, "ki_pos": (0.0, 0.0, 0.0), "ki_att": (0.0,) * 3})
    flipped = Backstepping()
    flipped.robust = True  # a setting changed after construction counts
    builds = [
        lambda: PID(gains=PIDSchedule(no_integral, no_integral), max_tilt=0.3),
        lambda: Backstepping(drag="measured", ref_rate_filter=0.0),
        lambda: RobustBackstepping(gains=BacksteppingGains(boundary_pos=0.0, k3_att=3.0)),
    ]
    ref = lambda t: Reference((1.0, 0.5, -1.0 if t < 4.0 else 1.5), yaw=0.5)  # noqa: E731
    for build in builds:
        a, b, _, c = _pair("water-to-air", build, 6.0, params=UNCERTAIN)
        _assert_same(a, b)
        assert c.loop.calls == 600
    logs = [
        Simulation(controller=ctl, reference=ref, params=UNCERTAIN).run(3.0)
        for ctl in (flipped, Backstepping())
    ]
    assert not np.array_equal(logs[0]["wrench"], logs[1]["wrench"])
    assert np.abs(flipped.lam).max() > 0.0


@pytest.mark.parametrize("hand", [5, 10])
def test_a_run_after_stepping_by_hand_keeps_the_loops_schedule(hand):
    """Mid-period (5 steps) or on a boundary (10): the run's updates stay 10 steps apart."""
    ref = lambda t: Reference((0.3, -0.2, 1.5))  # noqa: E731
    out = []
    for fast in (False, True):
        sim = Simulation(controller="pid", reference=ref, fast=fast)
        with sim.session():
            mujoco.mj_step(sim.model, sim.data, nstep=hand)
        assert sim.loop.calls == 1 and sim.loop._next_step == 10
        out.append((sim.run(1.0), sim.run(0.5), sim.loop))
    (a1, a2, pa), (b1, b2, pb) = out
    _assert_same(a1, b1)
    _assert_same(a2, b2)
    assert pa.calls == pb.calls == 1 + 150  # every 10 steps from the first update
    assert (pa._next_step, pa._last_step) == (pb._next_step, pb._last_step)
    steps = np.round(b1["t"] / 0.001).astype(int)
    assert (steps % 10 == 0).all()  # each row at an update


def test_long_delays_run_compiled():
    ref = lambda t: Reference((0.5, 0.0, 1.0))  # noqa: E731
    a, b, _, c = _pair("water-to-air", "pid", 2.0, delay=40)
    _assert_same(a, b)
    assert c.loop.fast and np.array_equal(a["ctrl"][:40], np.zeros_like(a["ctrl"][:40]))
    assert ref(0).pos == (0.5, 0.0, 1.0)
    with pytest.raises(ParameterError, match="increase"):
        scenarios.StepReference((0, 0, 0), (scenarios.MISSION[1], scenarios.MISSION[0]))


def test_another_control_handler_on_the_model_sends_the_loop_to_python():
    from huauv_mj.physics import dispatch

    sim = Simulation(controller="robust", reference=lambda t: Reference((0, 0, 1.0)))
    seen = []
    with dispatch.registered(
        sim.model, dispatch.Phase.CONTROL, lambda m, d: seen.append(d.time), label="spy"
    ):
        log = sim.run(0.5)
    assert len(seen) == 500 and sim.loop.calls == 50 and np.isfinite(log["pos"]).all()


def test_a_world_limit_crossing_reports_the_same_time_with_any_log_rate():
    ref = lambda t: Reference((0.0, 0.0, 60.0))  # noqa: E731
    z = Simulation(controller="pid", reference=ref).run(3.0)["pos"][:, 2]
    limit = 0.5 * (z[255] + z[256])  # crossed inside a 256-update table
    outcomes = []
    for fast in (False, True):
        sim = Simulation(controller="pid", reference=ref, fast=fast, world_limit=limit)
        with pytest.raises(SimulationDiverged) as err:
            sim.run(3.0, log_rate=100 / 3)
        outcomes.append((err.value.cause, err.value.time))
    assert outcomes[0] == outcomes[1]
