"""The log format, atomic saving, and the command line's contract."""

import numpy as np
import pytest

from huauv_mj import __version__
from huauv_mj.cli.parser import main
from huauv_mj.core.files import atomic_write
from huauv_mj.sim.log import LOG_KEYS, Log
from huauv_mj.sim.simulation import Simulation, Start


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
    for name in ("hover-air", "figure8", "water-to-air", "surface-to-air", "mission", "robust"):
        assert name in out


def test_unknown_scenario_exits_2_and_lists_the_valid_names(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "barrel-roll"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "'barrel-roll'" in err and "air-to-water" in err and "mission" in err


@pytest.mark.parametrize(
    "argv", [["run", "figure8", "--controller", "lqr"], ["mission", "--controllers", "pid,lqr"]]
)
def test_unknown_controller_exits_2_and_lists_the_valid_names(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "'lqr'" in err and "pid, backstepping, robust" in err


@pytest.mark.parametrize("command", [["run", "hover-air"], ["mission"]])
def test_unwritable_out_fails_before_simulating(command, tmp_path, capsys, monkeypatch):
    import huauv_mj.sim.simulation

    def no_simulation(*args, **kwargs):
        raise AssertionError("a simulation started")

    monkeypatch.setattr(huauv_mj.sim.simulation.Simulation, "run", no_simulation)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main([*command, "--out", str(blocker / "sub"), "--quiet"]) == 2
    assert "--out" in capsys.readouterr().err


def test_bad_duration_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "hover-air", "--duration", "-3"])
    assert exc.value.code == 2
    assert "-3" in capsys.readouterr().err


def test_run_prints_metrics_and_writes_its_log(tmp_path, capsys):
    assert main(["run", "air-to-water", "--duration", "4", "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "| air-to-water | robust |" in out
    log = Log.load(tmp_path / "air-to-water_robust.npz")
    assert log["pos"][-1, 2] < 0.0 < log["pos"][0, 2]
    assert log["density"][0] == pytest.approx(1.24) and log["density"][-1] == 1000.0
    assert log.meta["scenario"] == "air-to-water"


@pytest.mark.slow  # 20-45 s on 2 cores: run by CI with -m slow
def test_bench_json_has_the_documented_keys(capsys):
    import json

    assert main(["bench", "--json", "--steps", "200", "--mission", "2", "--sweep", "1"]) == 0
    figures = json.loads(capsys.readouterr().out)
    for key in ("bare_us_per_step", "closed_loop_us_per_step", "closed_loop_ratio",
                "mission_wall_s", "render_ratio", "render_waves_ratio",
                "render_1280x720_ms_per_frame", "suite_ratio", "plugin_blend_surface_ratio",
                "plugin_geometric_waves_surface_ratio", "quadruped_geometric_ratio",
                "batch_thread_speedup",
                "closed_loop_floor_ratio", "batch_steps_per_s", "batch_thread_scaling",
                "sweep_1_wall_s", "sweep_floor_ratio", "vector_env_steps_per_s",
                "async_vector_env_steps_per_s", "single_env_steps_per_s",
                "python_controller_ratio", "plugin_geometric_sea_rotors_surface_ratio",
                "training_batch_steps_per_s", "training_dummy_steps_per_s",
                "plant_thread_scaling", "wave_inertia_waves_surface_ratio",
                "wave_inertia_sea_surface_ratio", "mesh_100000_over_1000_surface",
                "mesh_100000_over_box_deep", "cross_waves_over_hover_air", "plant_us_per_step",
                "closed_loop_plant_floor_ratio", "plant_floor_ratio",
                "batch_mujoco_thread_scaling", "memory_bandwidth_gb_s"):  # fmt: skip
        assert key in figures
    assert set(figures["batch_steps_per_s"]) == {"64", "256"}
    assert all(set(r) == {"1_thread", "2_thread", "mujoco_1_thread", "mujoco_2_thread"}
               for r in figures["batch_steps_per_s"].values())  # fmt: skip
    assert set(figures["batch_mujoco_thread_scaling"]) == {"64", "256"}
    assert 1024 < figures["batch_world_bytes"] < 2**20  # a 6-dof vehicle's MjData arrays
    assert all(v > 0 for v in figures["memory_bandwidth_gb_s"].values())
    assert figures["sweep_runs"] == 4 and figures["sweep_floor_ratio"] > 1.0
    assert figures["sweep_plant_floor_ratio"] > 0 and figures["sweep_backend_ratio"] > 0
    assert figures["batch_nsim"] == 64 and figures["batch_thread_speedup"] > 0
    assert figures["vector_env_num_envs"] == 16 and figures["vector_env_speedup"] > 0
    assert 0 < figures["python_controller_ratio"] < 10 and figures["training_batch_speedup"] > 0
    assert 0 < figures["cross_waves_over_hover_air"] < 2  # the sea is no cheaper than air
    assert set(figures["mission_wall_s"]) == {"pid", "backstepping", "robust"}
    assert all(v > 0 for v in figures["mission_wall_s"].values())


def test_run_in_geometric_water_with_waves_and_a_current(tmp_path, capsys):
    argv = ["run", "hover-water", "--duration", "2", "--quiet", "--out", str(tmp_path),
            "--immersion", "geometric", "--waves", "0.5,4,30",
            "--current", "0.3,0.1,0.05"]  # fmt: skip
    assert main(argv) == 0
    log = Log.load(tmp_path / "hover-water_robust.npz")
    assert log.meta["immersion"] == "geometric"
    assert "0.25" in log.meta["waves"] and "0.3" in log.meta["current"]
    assert np.all(np.isfinite(log["pos"]))


@pytest.mark.parametrize(
    "option, value, words",
    [
        ("--waves", "0.5", "HEIGHT,PERIOD"),
        ("--waves", "0.5,-4", "period"),
        ("--waves", "a,b", "not numbers"),
        ("--current", "0.3", "VX,VY"),
        ("--current", "nan,0", "finite"),
        ("--immersion", "soup", "invalid choice"),
        ("--fluid", "soup", "invalid choice"),
    ],
)
def test_bad_water_options_exit_2_naming_the_value(option, value, words, capsys):
    assert_exit = pytest.raises(SystemExit)
    with assert_exit as err:
        main(["run", "hover-water", option, value])
    assert err.value.code == 2
    assert words in capsys.readouterr().err


def test_the_docs_document_the_log_schema_in_its_order():
    """huauv_mj.sim.log.LOG_KEYS is the one schema: docs/log-format.md lists the same keys, in
    the order of a row's columns, with their shapes."""
    import re
    from pathlib import Path

    from huauv_mj.sim.log import LOG_KEYS

    readme = (Path(__file__).parent.parent / "docs" / "log-format.md").read_text()
    rows = re.findall(r"^\| `(\w+)` \| \(N,(\d*)\) \|", readme, flags=re.M)
    table = [(k, n) for k, n in rows if k in LOG_KEYS or k in {"t"}]
    assert [k for k, _ in table] == list(LOG_KEYS)
    for key, n in table:
        cols = LOG_KEYS[key][0]
        assert (int(n) if n else None) == cols, key
