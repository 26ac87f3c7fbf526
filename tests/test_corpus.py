"""The corpus drone (tests/corpus/drone: visual meshes in group 2, welded massless
propellers, a bounding collision sphere, as published drones are built) into the water in
one command, with the numbers a user must see."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from huauv_mj.cli import main
from huauv_mj.experiments.fluid_check import CheckSettings, check_model
from huauv_mj.physics import hydro

DRONE = Path(__file__).parent / "corpus" / "drone"
MODEL = DRONE / "drone.xml"


def _geometry_volume() -> float:
    """What its meshes enclose, in closed form: the canopy's box (its hull), four arms,
    four 24-gon motor cans and four propeller blades."""
    can = 24 / 2 * 0.02**2 * math.sin(2 * math.pi / 24) * 0.04
    return 0.30 * 0.30 * 0.08 + 4 * (0.20 * 0.03 * 0.02 + can + 0.24 * 0.025 * 0.006)


def test_the_committed_meshes_are_what_build_py_writes(tmp_path, monkeypatch):
    import importlib.util

    spec = importlib.util.spec_from_file_location("build", DRONE / "build.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    monkeypatch.setattr(build, "ASSETS", tmp_path)
    build.main()
    for path in sorted(tmp_path.iterdir()):
        assert path.read_text() == (DRONE / "assets" / path.name).read_text(), path.name


def test_its_hull_selection_is_ready_and_its_density_is_its_geometrys(capsys):
    argv = ["fluid-check", str(MODEL), "drone", "--geoms", "group:2", "--open-meshes", "hull"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "ready for the water" in out and "convex hull of 7.2 L" in out
    report = check_model(MODEL, "drone", CheckSettings(geoms="group:2", open_meshes="hull"))
    assert report.bodies == 1 and report.geoms == 13  # the props folded into the airframe
    assert report.volume == pytest.approx(_geometry_volume(), rel=1e-6)
    density = next(c for c in report.checks if c.name.startswith("mean density"))
    rho = 2.3 / _geometry_volume()
    assert density.ok and f"{rho:.4g} kg/m^3" in density.found


def test_by_default_it_names_its_balloon_density_and_exits_1(capsys):
    assert main(["fluid-check", str(MODEL), "drone"]) == 1
    out = capsys.readouterr().out
    rho = 2.3 / (4 / 3 * math.pi * 0.41**3)
    assert f"{rho:.4g} kg/m^3" in out and "bounding shape" in out and "--accept-density" in out
    assert main(["fluid-check", str(MODEL), "drone", "--accept-density"]) == 0


@pytest.mark.parametrize("tilt", [0.0, 15.0])
def test_it_rises_from_2_m_without_turning_over(tilt):
    """Released 2 m deep (tilted 15 degrees, or level), in the water as the check puts it:
    in 2 s it rises more than a metre and stays within 30 degrees of upright."""
    spec = mujoco.MjSpec.from_file(str(MODEL))
    hydro.attach(spec, "drone", subtree=True, geoms="group:2", open_meshes="hull")
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:3] = [0.0, 0.0, -2.0]
    half = math.radians(tilt) / 2
    data.qpos[3:7] = [math.cos(half), math.sin(half), 0.0, 0.0]
    worst = 0.0
    for _ in range(round(2.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
        up = data.xmat[model.body("drone").id][8]
        worst = max(worst, math.degrees(math.acos(np.clip(up, -1.0, 1.0))))
    assert data.qpos[2] > -1.0, data.qpos[2]
    assert worst <= 30.0
    read = hydro.Readout(model)
    assert read.body(data, "prop_fl") == read.body(data, "drone")  # a welded body's row


def test_declared_on_its_airframe_in_mjcf_by_class_it_takes_its_welded_propellers(tmp_path):
    """The plugin written into the MJCF on the airframe alone, choosing the geoms by default
    class: MuJoCo's compiled model keeps no classes, so a plain load says what to do;
    ``hydro.prepare`` resolves the class and the hulls, and the welded propellers, in no
    instance of their own, count for the airframe."""
    xml = MODEL.read_text().replace(
        "<asset>",
        '<extension><plugin plugin="huauv.fluid"><instance name="w">'
        '<config key="geoms" value="class:visual"/><config key="open_meshes" value="hull"/>'
        "</instance></plugin></extension><asset>",
    )
    xml = xml.replace("<freejoint/>", '<freejoint/><plugin instance="w"/>')
    path = DRONE / "drone.xml"
    hydro.load_plugin()
    with pytest.raises(ValueError, match="keeps no default classes.*hydro.prepare"):
        mujoco.MjModel.from_xml_string(xml.replace('meshdir="assets"', f'meshdir="{DRONE}/assets"'))
    spec = mujoco.MjSpec.from_string(xml)
    spec.meshdir = str(path.parent / "assets")
    model = hydro.prepare(spec).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    volume = hydro.coefficients(model, data, "drone")["volume"]
    assert volume == pytest.approx(_geometry_volume(), rel=1e-6)
