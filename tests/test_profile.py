"""``huauv bench --profile``: the campaign's thread-seconds by category account for its wall,
the profile changes no record, and an unknown target exits 2 naming it."""

import json
import subprocess
import sys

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
    prof = Profile(2)
    prof.threads(2.0, [2.0, 0.5])
    assert prof.seconds["idle_threads"] == 1.5 and prof.parallel == 2.0
    one = Profile(2)
    one.threads(1.0, [1.0])  # one thread on two cores: the other core idles throughout
    assert one.seconds["idle_threads"] == 1.0
    with pytest.raises(ValueError, match="'gil'"):
        prof.add("gil", 1.0)


def test_an_unknown_profile_target_exits_2_and_names_it():
    out = subprocess.run([sys.executable, "-m", "huauv_mj.cli", "bench", "--profile", "nowhere"],
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert out.returncode == 2 and "'nowhere'" in out.stderr
