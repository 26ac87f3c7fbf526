"""huauv_mj.sim.batch: many vehicles on mujoco.batch, each log the single-vehicle Simulation's,
bit for bit; divergence isolated to its vehicle; bad input refused."""

import numpy as np
import pytest

from controllers import PID, Reference
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.experiments import scenarios
from huauv_mj.sim import batch
from huauv_mj.sim.batch import BatchSimulation, Vehicle, fleet
from huauv_mj.sim.sensing import SensorNoise
from huauv_mj.sim.simulation import Simulation, SimulationDiverged, Start

UNCERTAIN = VehicleParams().replace(uncertainty_scale=1.0)
FAULTY = UNCERTAIN.replace(
    mass=1.6, rotor_gain=(1.0, 0.7, 1, 1, 1, 1, 1, 1), rotor_lag_air=0.03, rotor_lag_water=0.05
)
NOISE = SensorNoise(pos=0.005, vel=0.01, euler=0.003, omega=0.01)


def _vehicle(controller, scenario, duration, **kwargs):
    sc = scenarios.get(scenario)
    return Vehicle(controller, sc.reference(), duration, start=sc.start, **kwargs)


def _single(v, log_rate=None):
    sim = Simulation(params=v.params, controller=v.controller, reference=v.reference,
                     start=v.start, noise=v.noise, seed=v.seed, delay=v.delay)  # fmt: skip
    try:
        return sim.run(v.duration, log_rate=log_rate), None, None
    except SimulationDiverged as exc:
        return None, exc.cause, exc.time


def _assert_same(a, b):
    assert a.arrays.keys() == b.arrays.keys()
    for key in a.arrays:
        np.testing.assert_array_equal(b[key], a[key], err_msg=key)


VEHICLES = [
    _vehicle("robust", "air-to-water", 6.0, params=UNCERTAIN),
    _vehicle("pid", "water-to-air", 5.0, params=FAULTY, noise=NOISE, seed=4, delay=2),
    _vehicle("backstepping", "figure8", 4.0),
    _vehicle("pid", "surface-to-water", 3.0, params=UNCERTAIN.replace(volume=1.5e-3), seed=9),
    _vehicle("robust", "water-to-air", 5.0, params=FAULTY, noise=NOISE, seed=5, delay=1),
]


@pytest.mark.parametrize("where", ["inside", "between"])
@pytest.mark.parametrize("nthread", [1, 2])
def test_each_batch_vehicles_log_is_the_single_vehicle_log_bit_for_bit(nthread, where, monkeypatch):
    """Three laws, faults (noise, delay, a weak and a lagged rotor: a second MjData layout),
    other plants and durations, in one batch: the updates inside the batch's steps (the rate
    divider), and without the divider between them."""
    if where == "between":
        monkeypatch.setattr(batch.native, "layer", lambda: None)
    sim = BatchSimulation(VEHICLES, nthread=nthread)
    assert (sim.inside is not None) == (where == "inside")
    out = sim.run()
    assert len(out) == len(VEHICLES)
    for v, o in zip(VEHICLES, out):
        single, cause, _ = _single(v)
        assert cause is None and o.cause is None
        _assert_same(single, o.log)
        assert len(o.log) == round(100 * v.duration)


def test_thinned_logs_agree_too():
    vs = VEHICLES[:3]
    out = BatchSimulation(vs, nthread=2).run(log_rate=25.0)
    for v, o in zip(vs, out):
        _assert_same(_single(v, log_rate=25.0)[0], o.log)


def test_a_diverging_vehicle_is_stopped_and_recorded_and_the_others_go_on():
    wild = VehicleParams().replace(uncertainty_scale=400.0)
    ref = lambda t: Reference((0.0, 0.0, 2.0))  # noqa: E731
    vs = [
        Vehicle("pid", ref, 12.0),
        Vehicle("pid", ref, 12.0, params=wild),
        _vehicle("robust", "air-to-water", 12.0, params=UNCERTAIN),
    ]
    out = BatchSimulation(vs, nthread=2).run()
    _, cause, time = _single(vs[1])
    assert cause is not None and out[1].cause == cause and out[1].time == time
    assert 0.0 < time < 12.0 and len(out[1].log) < 1200
    for i in (0, 2):  # the others ran to the end, exactly as alone
        assert out[i].cause is None and len(out[i].log) == 1200
        _assert_same(_single(vs[i])[0], out[i].log)


def test_a_fleet_varies_what_it_is_given_per_vehicle():
    ref = lambda t: Reference((0.0, 0.0, 2.0))  # noqa: E731
    vs = fleet(3, "robust", ref, 1.0, mass=[1.4, 1.5, 1.6], seed=[1, 2, 3],
               inertia=(0.015, 0.015, 0.016), start=Start(pos=(0.0, 0.0, 1.0)))  # fmt: skip
    assert [v.params.mass for v in vs] == [1.4, 1.5, 1.6] and [v.seed for v in vs] == [1, 2, 3]
    assert all(v.params.inertia == (0.015, 0.015, 0.016) and v.start.pos[2] == 1.0 for v in vs)
    out = BatchSimulation(vs).run()
    finals = [o.log["pos"][-1, 2] for o in out]
    assert len(set(finals)) == 3  # three plants, three trajectories


def test_bad_input_names_the_value():
    ref = lambda t: Reference((0.0, 0.0, 2.0))  # noqa: E731
    with pytest.raises(ParameterError, match="at least one vehicle, got 0"):
        BatchSimulation([])
    with pytest.raises(ParameterError, match="n >= 1 vehicles, got -2"):
        fleet(-2, "pid", ref, 1.0)
    with pytest.raises(ParameterError, match="'mass' has 2 values for 3 vehicles"):
        fleet(3, "pid", ref, 1.0, mass=[1.4, 1.5])
    with pytest.raises(ParameterError, match="'inertia' has 2 values for 3 vehicles"):
        fleet(3, "pid", ref, 1.0, inertia=[(0.01, 0.01, 0.01)] * 2)
    with pytest.raises(ParameterError, match="unknown per-vehicle field 'masss'"):
        fleet(3, "pid", ref, 1.0, masss=1.0)
    with pytest.raises(ParameterError, match="duration must be > 0 s, got -1"):
        BatchSimulation([Vehicle("pid", ref, -1.0)])
    with pytest.raises(ParameterError, match="nthread must be a whole number >= 0, got -1"):
        BatchSimulation([Vehicle("pid", ref, 1.0)], nthread=-1)


def test_a_controller_that_is_not_a_law_runs_its_update_in_python_and_logs_as_alone():
    """Any object with the Controller interface runs: its update in Python, the batch's loop
    compiled (huauv_mj.sim.python_law); its log is still Simulation's."""

    class Duck:
        name = "duck"

        def __init__(self):
            self.inner = PID()

        def reset(self):
            self.inner.reset()

        def update(self, state, ref, t):
            return self.inner.update(state, ref, t)

    ref = lambda t: Reference((0.0, 0.0, 1.5))  # noqa: E731
    vs = [Vehicle(Duck(), ref, 0.5), Vehicle("pid", ref, 0.5)]
    out = BatchSimulation(vs, nthread=2).run()
    alone = _single(vs[0])[0]
    _assert_same(alone, out[0].log)
    for key in out[1].log.arrays:  # the duck is a PID (that does not say its attitude ref)
        if key != "ref_euler":
            np.testing.assert_array_equal(out[0].log[key], out[1].log[key], err_msg=key)


def test_a_contact_gate_toggle_mid_run_keeps_the_batch_bit_identical():
    """At 302.08 s of the mission the gate lets contacts back in while the vehicle climbs out
    of the water (z = 0.4 m, 1.9 m/s); the batch then re-reads its models (set_models), which
    drops the stages its next step continues from. Computed again from the command still in
    ctrl, as Simulation's step has them, the logs stay identical (they differed by 1e-13 m
    from that row, and chaotically by 20 cm on the diagonal dive 300 s later)."""
    m = scenarios.get("mission").truncated(310.0)
    a = Simulation(controller="robust", reference=m.reference(), start=m.start).run(310.0)
    out = BatchSimulation([Vehicle("robust", m.reference(), 310.0, VehicleParams(), m.start)])
    b = out.run()[0].log
    for key in a.arrays:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_the_pieces_get_each_kind_of_run_alike():
    """A campaign's period (a sample's laws x manoeuvres): dealt i % 2, one piece would get
    every takeoff from under water and the other every takeoff from the surface. Each piece
    gets half of each kind."""
    from collections import Counter

    from huauv_mj.experiments import campaign
    from huauv_mj.sim.batch import _deal

    jobs = [campaign.Job(campaign.draw(i, 0, dict(campaign.DEFAULT_SPREADS)), c, m, 5.0)
            for i in range(6) for c in ("pid", "robust")
            for m in ("water-to-air", "surface-to-air")]  # fmt: skip
    vehicles = [campaign.vehicle(j) for j in jobs]
    pieces = _deal(vehicles, 2)
    kinds = Counter((j.controller, j.manoeuvre, s) for j, s in zip(jobs, pieces))
    assert set(kinds.values()) == {3}  # 6 of each kind: 3 in each piece


def test_a_stop_set_before_the_run_ends_that_run_only_and_no_tag_outlives_it():
    """The campaign's pipeline may stop a batch before its thread starts running it: that
    run stops with an error saying so, and the next runs in full; no vehicle's tag (the
    address of its divider entry) stays in its data after a run."""
    sim = BatchSimulation(VEHICLES[:2], nthread=2)
    sim.stopping.set()
    with pytest.raises(RuntimeError, match="stopped with 0 of 2 vehicles"):
        sim.run()
    out = sim.run()
    assert [o.cause for o in out] == [None, None]
    for part in sim.parts:
        assert not part.batch.bind("userdata")[:, -2:].any()


def test_updates_that_the_divider_never_ran_stop_the_run(monkeypatch):
    """With mjcb_control emptied under it (as another thread's Simulation ending could do),
    the vehicles' updates would silently not run: the batch counts them and says so."""
    import contextlib

    from huauv_mj.physics import native

    sim = BatchSimulation(VEHICLES[:1], nthread=1)
    assert sim.inside is not None
    monkeypatch.setattr(
        type(native.layer()), "batch_control", lambda self: contextlib.nullcontext()
    )
    with pytest.raises(RuntimeError, match=r"0 control updates in \d+ periods"):
        sim.run()
