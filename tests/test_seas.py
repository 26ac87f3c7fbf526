"""huauv seas, the benchmark of crossing the surface in irregular seas: its wind-sea relation,
its seeded draws, the success criteria on logs built to meet or break each, a small run
end to end, and bad input."""

import math
import subprocess
import sys

import numpy as np
import pytest

from huauv_mj.experiments import seas
from huauv_mj.sim.batch_parts import Outcome


def test_the_peak_period_is_pierson_moskowitz_fully_developed_sea():
    # Hs = 0.21 U^2 / g and w_p = 0.877 g / U, eliminated for U = 10 m/s
    u = 10.0
    hs, wp = 0.21 * u**2 / 9.81, 0.877 * 9.81 / u
    assert seas.peak_period(hs) == pytest.approx(2 * math.pi / wp, rel=1e-12)
    assert seas.peak_period(0.5) == pytest.approx(5.0 * math.sqrt(0.5), rel=0.01)


def test_draws_are_seeded_and_independent():
    a, b = seas.draw(3, 0, 0.3), seas.draw(3, 0, 0.3)
    assert a == b
    assert seas.draw(4, 0, 0.3) != a and seas.draw(3, 1, 0.3) != a
    wavelength = 9.81 * seas.peak_period(0.3) ** 2 / (2 * math.pi)
    offsets = np.array([seas.draw(i, 0, 0.3).offset for i in range(200)])
    assert np.all(np.abs(offsets) <= wavelength / 2)
    assert np.ptp(offsets[:, 0]) > 0.8 * wavelength  # spread over the square


def _log(z, tilt_deg=0.0, xy=(0.0, 0.0)):
    """A log of a vehicle that follows ``z(t)`` at a constant tilt about x."""
    t = np.arange(0.0, seas.DURATION + 1e-9, 1.0 / seas.LOG_RATE)
    pos = np.zeros((t.size, 3))
    pos[:, 0], pos[:, 1], pos[:, 2] = xy[0], xy[1], z(t)
    half = math.radians(tilt_deg) / 2
    quat = np.tile([math.cos(half), math.sin(half), 0.0, 0.0], (t.size, 1))
    return {"t": t, "pos": pos, "quat": quat, "rotor_thrust": np.full((t.size, 8), 1.0)}


def _takeoff():
    d = seas.Draw(0, 1, (0.0, 0.0), 0.0)
    return seas._vehicle("pid", "water-to-air", 0.0, d)


def _rise(t, by=3.0):
    return np.where(t < by, -2.0 + 4.0 * t / by, 2.0)


@pytest.mark.parametrize(
    "z, tilt, why",
    [
        (_rise, 10.0, None),
        (_rise, 61.0, "tilted 61 deg"),
        (lambda t: np.full_like(t, -2.0), 0.0, "never crossed"),
        (
            lambda t: np.interp(t, [0, 1.2, 2.2, 3.7, 10], [-2, 1, -1, 2, 2]),
            0.0,
            "fell back across the surface",
        ),  # fmt: skip
        (lambda t: _rise(t, 9.0), 0.0, "did not hold the set point"),
    ],
)
def test_a_crossing_succeeds_only_when_it_crosses_holds_and_stays_upright(z, tilt, why):
    v = _takeoff()
    rec = seas.evaluate(Outcome(_log(z, tilt)), v, "water-to-air")
    assert rec["why"] == why and rec["success"] == (why is None)
    if why is None:
        # within 0.2 m of z = 2 from (4 - 0.2) / 4 * 3 s on
        assert rec["settling_s"] == pytest.approx(2.85, abs=1 / seas.LOG_RATE + 1e-9)
        assert rec["peak_tilt_deg"] == pytest.approx(tilt)
        # ideal induced energy: 1 N on every rotor for 10 s, air and water discs of the model
        a_air, a_water = math.pi * 0.11**2, math.pi * 0.075**2
        p = 4 / math.sqrt(2 * 1.24 * a_air) + 4 / math.sqrt(2 * 1000.0 * a_water)
        assert rec["energy_j"] == pytest.approx(p * seas.DURATION, rel=1e-9)


def test_a_diverged_run_is_a_failure_with_its_cause():
    rec = seas.evaluate(Outcome({}, "non-finite state", 1.0), _takeoff(), "water-to-air")
    assert not rec["success"] and "non-finite state" in rec["why"]


def test_a_small_benchmark_runs_end_to_end_and_is_reproducible(tmp_path):
    a = seas.run(["pid"], 1, seed=0, heights=(0.0, 0.3))
    assert len(a) == 4  # 2 crossings x 2 sea states
    calm = [r for r in a if r["hs_m"] == 0.0 and r["crossing"] == "water-to-air"]
    assert calm[0]["success"], calm  # the takeoff in still water
    rows = seas.write(a, tmp_path)
    assert {p.name for p in tmp_path.iterdir()} == {"seas.md", "seas.csv", "seas.png",
                                                    "records.json"}  # fmt: skip
    assert len(rows) == 4 and all(r["runs"] == 1 for r in rows)
    b = seas.run(["pid"], 1, seed=0, heights=(0.3,))
    import json

    from huauv_mj.experiments.sweep import json_ready

    same = [r for r in a if r["hs_m"] == 0.3]  # as JSON: a NaN field compares as null
    assert json.dumps(json_ready(same)) == json.dumps(json_ready(b))


@pytest.mark.parametrize(
    "args, why",
    [
        (["--heights", "0,-0.1"], "Hs must be >= 0 m, got -0.1"),
        (["--controllers", "lqr"], "unknown controller 'lqr'"),
        (["--draws", "x"], "not an integer"),
    ],
)
def test_bad_input_exits_2_naming_the_value(args, why, tmp_path):
    cmd = [sys.executable, "-m", "huauv_mj.cli", "seas", "--out", str(tmp_path), *args]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and why in run.stderr, run.stderr
