"""``huauv bench --profile surface``: each row's model is the variant its label says (the
plugin's own record of its attributes), and the report adds up."""

from __future__ import annotations

import json

import pytest

from huauv_mj.bench import surface
from huauv_mj.cli import main
from huauv_mj.physics import hydro
from huauv_mj.physics.model import load_model


def test_each_row_is_the_variant_it_names():
    from huauv_mj.core.params import VehicleParams
    from huauv_mj.core.water import Sea, Water

    water = Water(immersion="geometric", waves=Sea(0.5, 4.0, 3.3, 0.0, 10.0, 64).waves())
    for label, over in surface.ROWS[1:]:
        model = load_model(params=VehicleParams(water=water), fluid=over)
        config = hydro.instance_config(model, "huauv")
        assert config["terms"] == over["terms"], label
        assert ("waves" in config) == ("still water" not in label), label
        assert (float(config.get("wave_inertia", 1.0)) > 0) == ("wave_inertia" not in over), label


def test_the_report_adds_up(capsys):
    assert main(["bench", "--profile", "surface", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    rows = report["rows"]
    assert [r["what"] for r in rows] == [label for label, _ in surface.ROWS]
    assert sum(r["adds_us"] for r in rows) == pytest.approx(rows[-1]["us"])
    assert report["total_over_bare"] == pytest.approx(rows[-1]["us"] / rows[0]["us"])
    assert all(r["us"] > 0 for r in rows)
