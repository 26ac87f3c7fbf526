"""The log format, atomic saving, and the command line's contract."""

import numpy as np
import pytest

from huauv_mj import __version__
from huauv_mj.cli import main
from huauv_mj.log import LOG_KEYS, Log, atomic_write
from huauv_mj.simulation import Simulation, Start


def test_log_has_the_documented_keys_and_shapes_and_round_trips(tmp_path):
    sim = Simulation(start=Start(pos=(0, 0, 1.0)))
    log = sim.run(0.5, thrusts=[3.7] * 4 + [0] * 4)
    n = len(log)
    assert n == 50
    for key, (cols, _) in LOG_KEYS.items():
        assert log[key].shape == ((n,) if cols is None else (n, cols)), key
    assert np.all(np.isnan(log["ref_pos"])) and np.all(np.isnan(log["wrench"]))
    np.testing.assert_allclose(np.diff(log["t"]), 0.01)
    path = log.save(tmp_path / "out" / "run.npz")
    back = Log.load(path)
    for key in LOG_KEYS:
        np.testing.assert_array_equal(back[key], log[key])
    assert back.meta["controller"] == "open-loop"
    assert list(tmp_path.joinpath("out").iterdir()) == [path]  # no temp file left


def test_a_failed_write_leaves_nothing_behind(tmp_path):
    target = tmp_path / "result.npz"

    def broken(f):
        f.write(b"partial")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, broken)
    assert list(tmp_path.iterdir()) == []


def test_version_and_list(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert __version__ in capsys.readouterr().out
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "dive" in out and "robust" in out and "pid" in out


def test_unknown_controller_exits_2_and_lists_the_valid_names(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["dive", "--controller", "lqr"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "'lqr'" in err and "pid, backstepping, robust" in err


def test_unwritable_out_fails_before_simulating(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["dive", "--out", str(blocker / "sub"), "--quiet"]) == 2
    assert "--out" in capsys.readouterr().err


def test_dive_reports_and_writes_its_log(tmp_path, capsys):
    assert main(["dive", "--duration", "3", "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "crossed the surface" in out
    log = Log.load(tmp_path / "dive_robust.npz")
    assert log["pos"][-1, 2] < 0.0 < log["pos"][0, 2]
    assert log["density"][0] == pytest.approx(1.24) and log["density"][-1] == 1000.0
