"""``huauv claims``: seeded draws, paired wins with Wilson intervals, the CLI's bad input."""

import dataclasses
import math

import numpy as np
import pytest

from huauv_mj.cli.parser import main
from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.experiments import campaign, claims, claims_report, tables


def _wilson_by_bisection(k, n, z=tables.Z95):
    """Wilson's interval as its definition: the p with |k/n - p| = z sqrt(p (1 - p) / n)."""
    p_hat = k / n

    def root(lo, hi, rising):
        f = lambda p: abs(p_hat - p) - z * math.sqrt(p * (1 - p) / n)  # noqa: E731
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if (f(mid) > 0) == rising:
                hi = mid
            else:
                lo = mid
        return 0.5 * (lo + hi)

    lo = 0.0 if k == 0 else root(0.0, p_hat, rising=False)
    hi = 1.0 if k == n else root(p_hat, 1.0, rising=True)
    return lo, hi


@pytest.mark.parametrize("k,n", [(0, 10), (5, 10), (37, 100), (100, 100), (1, 3)])
def test_wilson_interval_solves_its_defining_equation(k, n):
    lo, hi = tables.wilson(k, n)
    ref = _wilson_by_bisection(k, n)
    assert lo == pytest.approx(ref[0], abs=1e-12) and hi == pytest.approx(ref[1], abs=1e-12)
    assert lo <= k / n <= hi


def test_wilson_refuses_impossible_counts():
    with pytest.raises(ValueError, match="k=4, n=3"):
        tables.wilson(4, 3)


def test_draws_are_seeded_independent_and_within_their_spreads():
    s = claims.SPREADS
    d = [claims.draw(i, 7, s) for i in range(200)]
    assert claims.draw(13, 7, s) == d[13]  # whatever else was drawn
    assert d[0] != claims.draw(0, 8, s)
    nominal = VehicleParams().uncertainty_amplitude
    amp = np.array([x.amplitude for x in d]) / nominal
    assert 0.8 <= amp.min() < 0.85 and 1.15 < amp.max() <= 1.2
    phase = np.array([x.phase for x in d])
    assert 0 <= phase.min() < 0.3 and 2 * math.pi - 0.3 < phase.max() <= 2 * math.pi
    off = np.array([x.offset for x in d])
    assert np.abs(off).max() <= 0.1 and np.abs(off).max() > 0.09
    assert np.abs([x.heading for x in d]).max() <= math.pi
    still = claims.draw(3, 7, dict.fromkeys(s, 0.0))
    assert (still.amplitude, still.phase, still.offset, still.heading) == (
        nominal, 0.0, (0.0, 0.0, 0.0), 0.0)  # fmt: skip


def test_a_job_starts_at_its_offset_and_heading_and_keeps_that_yaw():
    job = claims.jobs(["overshoot"], 1, 0, claims.SPREADS)[0]
    d = claims.draw(0, 0, claims.SPREADS)
    v = campaign.vehicle(job)
    assert v.start.pos == pytest.approx(np.add((0.0, 0.0, -2.0), d.offset))
    w, _, _, z = v.start.quat
    assert 2 * math.atan2(z, w) == pytest.approx(d.heading)
    assert v.reference(5.0).yaw == d.heading and v.reference(5.0).pos == (0.0, 0.0, 2.0)
    assert v.params.uncertainty_amplitude == d.amplitude
    assert v.params.uncertainty_phase == d.phase
    assert not any(dataclasses.astuple(v.noise))  # a nominal plant: no noise, no faults
    assert v.delay == 0 and v.params.rotor_gain == VehicleParams().rotor_gain


def _record(sample, manoeuvre, controller, **metrics):
    return {"sample": sample, "manoeuvre": manoeuvre, "controller": controller,
            "outcome": "completed", "success": True, "metrics": metrics}  # fmt: skip


def test_wins_and_ties_are_paired_per_draw():
    """Four draws of the figure 8's RMSE: robust wins draw 0 against both, ties PID within
    0.1 mm on draw 1, loses to backstepping on draw 2, and on draw 3 PID failed."""
    rmse = {"pid": [0.02, 0.01005, 0.02, 0.02], "backstepping": [0.03, 0.03, 0.005, 0.03],
            "robust": [0.01, 0.01, 0.01, 0.01], "robust-aw": [0.04] * 4}  # fmt: skip
    recs = [_record(i, "figure8", c, rmse_m=v[i]) for c, v in rmse.items() for i in range(4)]
    recs[3] = {**recs[3], "outcome": "failed", "success": False, "metrics": None}
    (pid, bs, robust, aw) = claims_report.summarise(recs, ["tracking"])
    assert pid["failed"] == 1 and robust["failed"] == 0
    assert robust["beats_pid"] == 0.75 and robust["ties_pid"] == 0.25
    assert robust["beats_backstepping"] == 0.75
    assert robust["beats_both"] == 0.5 and robust["ties_both"] == 0.25
    assert (robust["beats_pid_lo"], robust["beats_pid_hi"]) == tables.wilson(3, 4)
    assert aw["beats_pid"] == 0.25  # only where PID failed: a failure is infinitely bad
    assert robust["rmse_p50"] == 0.01 and math.isnan(robust["settling_p50"])
    assert math.isinf(pid["rmse_p90"])  # the failed run
    md = claims_report.to_markdown([pid, bs, robust, aw])
    assert "beats PID in 75 % [30, 95]" in md
    assert claims_report.to_csv([robust]).splitlines()[0].split(",") == list(claims_report.COLUMNS)


def test_a_short_campaign_runs_on_the_batch_and_every_run_is_recorded(tmp_path):
    """One draw of the tracking claim through the CLI: four runs, the files written."""
    out = tmp_path / "c"
    assert main(["claims", "--claims", "tracking", "--draws", "1", "--out", str(out),
                 "--quiet"]) == 0  # fmt: skip
    csv = (out / "claims.csv").read_text().splitlines()
    assert len(csv) == 1 + len(claims.CONTROLLERS)
    lines = (out / "claims.jsonl").read_text().splitlines()
    assert len(lines) == len(claims.CONTROLLERS) and '"heading"' in lines[0]
    assert "beats PID in" in (out / "claims.md").read_text()


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["--draws", "0"], "must be >= 1, got '0'"),
        (["--claims", "speed"], "unknown claim 'speed'"),
        (["--spread", "offset=-0.1"], "spread offset='-0.1' must be a number >= 0"),
        (["--spread", "wobble=1"], "unknown spread 'wobble'"),
    ],
)
def test_bad_input_exits_2_and_names_the_value(argv, needle, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        code = main(["claims", "--out", str(tmp_path), *argv])
        raise SystemExit(code)
    assert exc.value.code == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "claims.csv").exists()


def test_the_api_refuses_zero_draws_and_unknown_claims():
    with pytest.raises(ParameterError, match="draws must be an integer >= 1, got 0"):
        claims.run(["tracking"], 0)
    with pytest.raises(ParameterError, match="unknown claim 'x'"):
        claims.parse_claims("tracking,x")


def test_a_percentile_treats_a_failure_as_worse_than_any_value():
    v = np.array([1.0, 2.0, 3.0, math.inf])
    assert tables.percentile(v, 50) == 2.5  # between the 2nd and 3rd, both finite
    assert tables.percentile(np.array([1.0, 2.0, 3.0, 4.0]), 50) == 2.5
    assert math.isinf(tables.percentile(v, 90))
