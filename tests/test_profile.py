"""``huauv bench --profile``: the campaign's thread-seconds by category account for its wall,
the profile changes no record, and an unknown target exits 2 naming it."""

import json
import subprocess
import sys
import threading
import time

import pytest

from huauv_mj.experiments import campaign, sweep
from huauv_mj.sim.profile import CATEGORIES, Profile

SPREADS = dict(campaign.DEFAULT_SPREADS)


def _campaign(out, profile=None):
    return sweep.run_sweep(4, ["pid", "robust"], ["water-to-air"], SPREADS, out, seed=2,
                           duration=5.0, jobs=2, progress=False, profile=profile)  # fmt: skip


def test_the_categories_account_for_the_wall_and_change_no_record(tmp_path):
    plain = _campaign(tmp_path / "plain")
    prof = Profile(2)
    profiled = _campaign(tmp_path / "profiled", prof)
    assert json.dumps(profiled, sort_keys=True) == json.dumps(plain, sort_keys=True)
    report = prof.report()
    assert set(report["seconds"]) == set(CATEGORIES)
    for key in ("compile", "physics", "control", "references", "checks", "logs", "metrics",
                "records", "idle_serial"):  # fmt: skip
        assert report["seconds"][key] > 0.0, key
    total = sum(report["shares"].values()) + report["other_share"]
    assert total == pytest.approx(1.0, abs=1e-9)  # other is the rest, by definition
    assert abs(report["other_share"]) < 0.05  # and the clocks saw all but 5 %
    assert report["seconds"]["physics"] > report["seconds"]["control"]


def test_a_thread_that_finishes_early_idles_until_the_last_does():
    """A batch phase of two threads on two cores, one computing 0.3 s, the other done at once:
    0.3 s of CPU, and the phase's other core-seconds idle; the main thread's 0.2 s of CPU
    alone idles the other core for as long as it takes. Walls are measured, not assumed: on
    a busy machine (the other test worker) 0.2 s of CPU takes longer than 0.2 s."""

    def spin(seconds: float) -> None:
        end = time.thread_time() + seconds
        while time.thread_time() < end:
            pass

    begin = time.perf_counter()
    prof = Profile(2)
    with prof.timed("compile"):
        spin(0.2)
    start = time.perf_counter()
    worker = threading.Thread(target=lambda: prof.add("physics", _spun(spin, 0.3)))
    worker.start()
    worker.join()
    phase = time.perf_counter() - start
    prof.threads(phase)
    report = prof.report()
    serial = report["wall_s"] - phase
    assert serial == pytest.approx(start - begin, abs=0.01)  # the profile's clock is the wall
    s = report["seconds"]
    assert s["compile"] == pytest.approx(0.2, abs=0.02)  # CPU seconds, whatever the load
    assert s["physics"] == pytest.approx(0.3, abs=0.02)
    assert s["idle_serial"] == pytest.approx(serial, abs=1e-9)  # the other core, while compiling
    # the rest of the machine's core-seconds: the core with no thread (all of them where the
    # machine is idle: 0.3 s), and whatever the main thread waited for a core
    assert s["idle_threads"] == pytest.approx(2 * (serial + phase) - 0.5 - serial, abs=0.05)
    assert abs(report["other_share"]) < 0.05
    with pytest.raises(ValueError, match="'gil'"):
        prof.add("gil", 1.0)
    with pytest.raises(ValueError, match="'idle_serial'"):  # idle is what no thread computed
        prof.add("idle_serial", 1.0)


def _spun(spin, seconds: float) -> float:
    start = time.thread_time()
    spin(seconds)
    return time.thread_time() - start


def test_an_unknown_profile_target_exits_2_and_names_it():
    out = subprocess.run([sys.executable, "-m", "huauv_mj.cli", "bench", "--profile", "nowhere"],
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert out.returncode == 2 and "'nowhere'" in out.stderr
