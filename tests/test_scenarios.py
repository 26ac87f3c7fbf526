"""Scenarios follow docs/paper-reading.md; every controller completes every manoeuvre; the mission
job."""

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from huauv_mj.core.errors import ParameterError
from huauv_mj.experiments import runs, scenarios
from huauv_mj.sim.log import Log

# docs/paper-reading.md, "The six transmedia manoeuvres": (from t, set point)
TIMELINE = [
    (0, (0, 0, -2)),
    (300, (0, 0, 2)),
    (600, (1, 1, -3)),
    (900, (0, 0, 2)),
    (1200, (0, 0, 0)),
    (1500, (0, 0, -2)),
    (2000, (0, 0, 0)),
    (2500, (0, 0, 2)),
]


def test_the_mission_reference_follows_the_timeline():
    sc = scenarios.get("mission")
    assert sc.duration == 3000.0 and sc.start.pos == (0.0, 0.0, 2.0)
    ref = sc.reference()
    for k, (t0, setpoint) in enumerate(TIMELINE):
        t1 = TIMELINE[k + 1][0] if k + 1 < len(TIMELINE) else 3000
        for t in (t0, t0 + 0.01, 0.5 * (t0 + t1), t1 - 0.01):
            r = ref(t)
            assert r.pos == setpoint and r.vel == (0, 0, 0) and r.yaw == 0.0, t


def test_each_manoeuvre_on_its_own_is_one_step_of_the_timeline():
    pairs = {
        "air-to-water": ((0, 0, 2), (0, 0, -2)),
        "water-to-air": ((0, 0, -2), (0, 0, 2)),
        "air-to-surface": ((0, 0, 2), (0, 0, 0)),
        "surface-to-water": ((0, 0, 0), (0, 0, -2)),
        "water-to-surface": ((0, 0, -2), (0, 0, 0)),
        "surface-to-air": ((0, 0, 0), (0, 0, 2)),
    }
    for name, (start, end) in pairs.items():
        sc = scenarios.get(name)
        assert sc.start.pos == start and sc.start.vel == (0, 0, 0)
        assert sc.reference()(0.0).pos == end


def test_figure8_is_the_lemniscate_with_consistent_derivatives():
    sc = scenarios.get("figure8")
    assert sc.duration == 80.0 and sc.start.pos == (0.0, 0.0, 2.0)
    ref = sc.reference()
    for t in np.linspace(0, 80, 17):
        w = 2 * math.pi / 40
        r = ref(t)
        assert r.pos == pytest.approx((2 * math.sin(w * t), math.sin(2 * w * t), 2.0))
        h = 1e-5
        fd_vel = (np.array(ref(t + h).pos) - np.array(ref(t - h).pos)) / (2 * h)
        fd_acc = (np.array(ref(t + h).vel) - np.array(ref(t - h).vel)) / (2 * h)
        np.testing.assert_allclose(r.vel, fd_vel, atol=1e-6)
        np.testing.assert_allclose(r.acc, fd_acc, atol=1e-6)


def test_smooth_references_are_minimum_jerk_between_the_same_set_points():
    ref = scenarios.get("mission").reference(smooth=True, smooth_time=8.0)
    assert ref(0.0).pos == pytest.approx((0, 0, 2)) and ref(8.0).pos == (0, 0, -2)
    assert ref(4.0).pos[2] == pytest.approx(0.0)  # the midpoint of a symmetric profile
    assert ref(4.0).vel[2] == pytest.approx(-4 * 30 / 16 / 8)  # peak speed 15/8 * step / T
    assert ref(600.0 + 8.0).pos == (1, 1, -3)
    z = [ref(t).pos[2] for t in np.linspace(0, 8, 801)]
    assert np.all(np.diff(z) <= 1e-12)  # monotone: no overshoot in the reference itself


def test_unknown_names_and_bad_durations_are_named():
    with pytest.raises(ParameterError, match="'loop'.*hover-air"):
        scenarios.get("loop")
    with pytest.raises(ParameterError, match="duration"):
        scenarios.get("mission").truncated(-1.0)


SINGLE = [n for n in scenarios.SCENARIOS if n != "mission"]


@pytest.mark.parametrize("name", ["pid", "backstepping", "robust"])
def test_every_controller_completes_every_manoeuvre(name):
    """No leaving the world, no tumbling (tilt > 90 deg), no NaN; the set point is reached."""
    for scenario in SINGLE:
        result = runs.run(scenario, name)
        log = result.log
        assert np.all(np.isfinite(log["pos"])) and np.all(np.isfinite(log["ctrl"])), scenario
        assert len(log) == scenarios.get(scenario).duration * 100
        assert all(m.max_tilt_deg < 90.0 for m in result.metrics), scenario
        final = np.linalg.norm(log["pos"][-1] - log["ref_pos"][-1])
        assert final < 0.05, (scenario, final)


def test_a_shortened_mission_writes_every_output_file(tmp_path):
    table = runs.mission(["pid", "robust"], duration=320.0, out=tmp_path, progress=False)
    names = {p.name for p in tmp_path.iterdir()}
    expected = {
        "metrics.csv",
        "metrics.md",
        "mission_altitude.png",
        "mission_crossings.png",
        "mission_tracking_error.png",
        "figure8.png",
    } | {f"{s}_{c}.npz" for s in ("mission", "figure8") for c in ("pid", "robust")}
    assert names == expected
    assert [(m.manoeuvre, m.controller) for m in table] == [
        ("figure8", "pid"), ("figure8", "robust"), ("air-to-water", "pid"),
        ("air-to-water", "robust"), ("water-to-air", "pid"), ("water-to-air", "robust"),
    ]  # fmt: skip
    log = Log.load(tmp_path / "mission_robust.npz")
    assert log["t"][-1] == pytest.approx(320.0 - 0.05)  # thinned to 20 Hz
    csv = (tmp_path / "metrics.csv").read_text().splitlines()
    assert csv[0].startswith("manoeuvre,controller,overshoot_m,overshoot_pct,excursion_m")
    assert len(csv) == 7


def test_ctrl_c_leaves_no_half_written_files(tmp_path):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "huauv_mj.cli", "mission", "--out", str(tmp_path), "--quiet"]
    proc = subprocess.Popen(cmd, env=env, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 120.0
    while not any(tmp_path.glob("*.npz")):  # the first run is whole: the others are in flight
        assert proc.poll() is None and time.monotonic() < deadline, "no run finished"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: the whole process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert leftovers == []
    for path in tmp_path.glob("*.npz"):  # whatever finished is whole
        Log.load(path)
    assert not (tmp_path / "metrics.csv").exists()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["pid", "backstepping", "robust"])
def test_the_full_mission_completes(name):
    result = runs.run("mission", name, log_rate=20.0)
    assert np.all(np.isfinite(result.log["pos"]))
    assert len(result.metrics) == 8
    assert all(m.max_tilt_deg < 90.0 for m in result.metrics)
    assert all(m.steady_state_m < 0.05 for m in result.metrics)


@pytest.mark.parametrize("smooth", [False, True])
def test_constant_until_promises_only_what_holds(smooth):
    ref = scenarios.get("mission").reference(smooth=smooth)
    rng = np.random.default_rng(2)
    for t in rng.uniform(0.0, 3000.0, 200):
        end = ref.constant_until(t)
        assert end >= t
        if end == t:  # inside a transition: nothing promised
            continue
        for u in np.linspace(t, min(end, 3000.0), 7, endpoint=False):
            assert ref(u) == ref(t)
        if math.isfinite(end):
            assert ref(end) != ref(t) or smooth  # the next set point starts there


def test_a_run_after_a_ctrl_c_in_the_same_process_completes():
    from controllers import Reference
    from huauv_mj.sim.simulation import Simulation, request_stop

    sim = Simulation(controller="pid", reference=lambda t: Reference((0.0, 0.0, 2.0)))
    request_stop()  # what the SIGINT handler does
    with pytest.raises(KeyboardInterrupt):
        sim.run(1.0)
    assert len(sim.run(1.0)["t"]) == 100  # the request was spent on the first run
