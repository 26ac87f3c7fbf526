"""``huauv bench --only``: the selector parses and refuses an unknown section by name, a
measurement two sections share is taken once, and a cheap section runs, giving only its
keys (``--json``) or its lines."""

from __future__ import annotations

import json

import pytest

from huauv_mj.bench import sections
from huauv_mj.cli.parser import build_parser, main


def test_only_parses_a_comma_list_each_name_once():
    args = build_parser().parse_args(["bench", "--only", "step, fluid,step"])
    assert args.only == ["step", "fluid"]
    assert build_parser().parse_args(["bench"]).only is None  # the full bench, as before


@pytest.mark.parametrize("value", ["fluid,warp", ","])
def test_only_refuses_an_unknown_or_empty_selection_with_exit_2(value, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["bench", "--only", value])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "valid names: fluid, step, render, suite, mission" in err
    assert ("unknown section 'warp'" if value != "," else "no sections given") in err


def test_only_and_profile_are_a_usage_error(capsys):
    assert main(["bench", "--only", "fluid", "--profile", "meshes"]) == 2
    assert "give --only or --profile, not both" in capsys.readouterr().err


def test_a_measurement_two_sections_need_is_taken_once(monkeypatch):
    from huauv_mj.bench import fluid, measure

    calls: list[str] = []

    def fake(name: str, figures: dict):
        return lambda *a, **k: calls.append(name) or dict(figures)

    monkeypatch.setattr(fluid, "fluid_costs", fake("fluid_costs", {"bare_air_us_per_step": 1}))
    monkeypatch.setattr(fluid, "batch_rates", fake("batch_rates", {"batch_nsim": 64}))
    monkeypatch.setattr(measure, "step_costs", fake("step_costs", {"floor_us_per_step": 2}))
    got = sections.measure(["step", "fluid"], steps=1000, progress=False)
    assert calls == ["step_costs", "fluid_costs", "batch_rates"]
    assert list(got) == ["step", "fluid"]
    assert got["step"] == {"floor_us_per_step": 2, "bare_air_us_per_step": 1}
    assert got["fluid"] == {"bare_air_us_per_step": 1, "batch_nsim": 64}


def test_the_fluid_section_runs_and_gives_only_its_keys(capsys, monkeypatch):
    """A few seconds: the fluid's costs at 200 steps and the batch at 20."""
    assert main(["bench", "--only", "fluid", "--steps", "200", "--quiet", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    for key in ("bare_surface_us_per_step", "plugin_blend_surface_ratio",
                "plugin_geometric_waves_surface_ratio", "python_blend_surface_ratio",
                "batch_1_thread_steps_per_s", "batch_thread_speedup"):  # fmt: skip
        assert figures[key] > 0, key
    assert figures["batch_nsim"] == 64
    for other in ("closed_loop_ratio", "render_ratio", "suite_ratio", "mission_wall_s",
                  "machine", "mesh_100000_over_1000_surface"):  # fmt: skip
        assert other not in figures, other
    # the same figures as lines, without measuring them again
    monkeypatch.setattr(sections, "measure", lambda names, **kw: {"fluid": figures})
    assert main(["bench", "--only", "fluid", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("fluid:\nair: bare mj_step ")
    assert "surface: bare mj_step " in out and "  python_blend " in out
    assert "mujoco.batch of 64 vehicles: " in out and "steps/s on 1 thread" in out
