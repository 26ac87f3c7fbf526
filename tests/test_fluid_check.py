"""``huauv fluid-check``: a user's model in the water, checked against sources that are not
the plugin's, on public models nobody here wrote (dm_control's suite, installed with it) and
on bad input."""

import json
import os
from pathlib import Path

import dm_control
import pytest

from huauv_mj.cli import main
from huauv_mj.experiments.fluid_check import CheckSettings, check_model, in_the_water

SUITE = Path(os.path.dirname(dm_control.__file__)) / "suite"
BOX = """<mujoco><option timestep="0.001"/><worldbody>
  <body name="b" pos="0 0 1"><freejoint/>
    <geom type="box" size="0.1 0.08 0.06" density="300"/></body>
</worldbody></mujoco>"""


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_floating_box_is_ready_and_the_table_says_why(tmp_path, capsys):
    path = _write(tmp_path, "box.xml", BOX)
    assert main(["fluid-check", str(path), "b", "--energy", "20", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["ok"] and got["bodies"] == 1 and got["geoms"] == 1
    assert got["volume"] == pytest.approx(0.2 * 0.16 * 0.12, rel=1e-12)
    names = [c["name"] for c in got["checks"]]
    assert names[0].startswith("volume") and names[-1] == "MuJoCo warnings"
    assert main(["fluid-check", str(path), "b", "--energy", "5"]) == 0
    assert "ready for the water" in capsys.readouterr().out


def test_a_check_that_fails_is_reported_and_exits_1(tmp_path, capsys):
    """A sinker dropped for 5 s: it sinks as its mass says (ok), and the floater's criteria
    are not applied; with the water 10 times lighter, a density-300 box sinks."""
    path = _write(tmp_path, "box.xml", BOX)
    code = main(
        ["fluid-check", str(path), "b", "--rho-water", "100", "--settle", "5", "--energy", "5"]
    )
    out = capsys.readouterr().out
    assert code == 0 and "drop 1 m: sinks" in out
    heavy = _write(tmp_path, "heavy.xml", BOX.replace('density="300"', 'density="300" mass="1e-4"'))
    code = main(["fluid-check", str(heavy), "b", "--settle", "2", "--energy", "2"])
    out = capsys.readouterr().out
    assert code == 1 and "FAIL" in out and "NOT ready" in out  # a 0.1 g box is not at rest in 2 s


@pytest.mark.parametrize(
    "args, words",
    [
        (["/nonexistent/model.xml", "b"], ["/nonexistent/model.xml", "no such file"]),
        (["{box}", "nobody"], ["no body 'nobody'", "bodies: b"]),
        (["{bad}", "b"], ["does not load"]),
        (["{fixed}", "b"], ["no free joint"]),
        (["{open}", "b"], ["geom 'g'", "mesh 'm'", "not closed"]),
    ],
)
def test_bad_input_exits_2_and_names_it(tmp_path, capsys, args, words):
    files = {
        "box": _write(tmp_path, "box.xml", BOX),
        "bad": _write(tmp_path, "bad.xml", "<mujoco><worldbody><body></worldbody></mujoco>"),
        "fixed": _write(
            tmp_path, "fixed.xml", BOX.replace("<freejoint/>", '<joint type="slide"/>')
        ),
        "open": _write(
            tmp_path,
            "open.xml",
            """<mujoco><asset><mesh name="m" vertex="0 0 0 1 0 0 0 1 0 0 0 1"
              face="0 2 1 0 1 3 0 3 2"/></asset><worldbody><body name="b"><freejoint/>
              <geom name="g" type="mesh" mesh="m"/></body></worldbody></mujoco>""",
        ),
    }
    argv = ["fluid-check"] + [a.format(**{k: str(v) for k, v in files.items()}) for a in args]
    assert main(argv) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, err


def test_the_fish_of_dm_control_is_ready_for_the_water():
    """dm_control's fish (5 bodies, ellipsoid fins, gravity off in its own model): volume,
    buoyancy, tilted immersion, the drop (it floats: 34 g in 0.18 L) and the energy."""
    report = check_model(SUITE / "fish.xml", "torso", CheckSettings(energy=20.0))
    assert report.bodies == 5
    assert any("gravity" in n for n in report.notes)
    assert report.ok, report.table()


@pytest.mark.slow
@pytest.mark.parametrize("model", ["fish", "quadruped", "humanoid", "dog"])
def test_dm_control_models_are_ready_for_the_water(model):
    """The full check (30 s drop, 60 s energy runs) on dm_control's fish (floats),
    quadruped (17 bodies, floats; its ball held in place), humanoid (16 bodies, as dense as
    water: it sinks) and dog (57 bodies, its open skeleton meshes floated by their convex
    hulls; floats) at their own timesteps."""
    hull = {"open_meshes": "hull", "samples": 5000} if model == "dog" else {}
    report = check_model(SUITE / f"{model}.xml", "torso", CheckSettings(**hull))
    assert report.ok, report.table()


def test_the_checks_immersible_types_are_the_plugins():
    """fluid_check's list of immersible geom types against the plugin's own: a named geom of
    each type is accepted by the plugin exactly where the list has it."""
    import mujoco

    from huauv_mj.experiments.fluid_check import IMMERSIBLE
    from huauv_mj.physics import hydro

    sizes = {"sphere": ".1", "capsule": ".05 .1", "ellipsoid": ".1 .1 .05", "cylinder": ".05 .1",
             "box": ".1 .1 .1", "plane": "1 1 .1"}  # fmt: skip
    for kind, size in sizes.items():
        xml = f"""<mujoco><worldbody><body name="b"><freejoint/>
          <geom name="g" type="{kind}" size="{size}" mass="1"/>
          <geom type="sphere" size=".1"/></body></worldbody></mujoco>"""
        spec = mujoco.MjSpec.from_string(xml)
        hydro.attach(spec, "b", geoms="g")
        try:
            spec.compile()
            accepted = True
        except ValueError:
            accepted = False
        assert accepted == (int(getattr(mujoco.mjtGeom, f"mjGEOM_{kind.upper()}")) in IMMERSIBLE)


DRONE = """<mujoco><option timestep="0.002"/><worldbody>
  <body name="drone" pos="0 0 1"><freejoint/>
    <inertial pos="0 0 0" mass="2.3" diaginertia="0.03 0.03 0.05"/>
    <geom name="bound" type="sphere" size="0.41" mass="0"/>
    <geom name="hull" type="box" size="0.12 0.12 0.05" group="2" contype="0" conaffinity="0"
          mass="0"/></body>
</worldbody></mujoco>"""


def test_a_mean_density_far_from_a_vehicles_names_it_and_exits_1(tmp_path, capsys):
    """A 2.3 kg drone in its 0.41 m bounding sphere is 8 kg/m^3: the check names the number
    and the likely reason and exits 1; --accept-density passes that row; its hull's shapes
    (group 2) give 2.3 kg / 5.76 L = 399 kg/m^3, a vehicle's."""
    path = _write(tmp_path, "drone.xml", DRONE)
    fast = ["--settle", "1", "--energy", "1", "--samples", "2000", "--json"]
    assert main(["fluid-check", str(path), "drone", *fast]) == 1
    rows = {c["name"]: c for c in json.loads(capsys.readouterr().out)["checks"]}
    density = rows["mean density, body 'drone'"]
    assert not density["ok"] and "7.967 kg/m^3" in density["found"], density
    assert "bounding shape" in density["found"] and "--accept-density" in density["found"]
    assert main(["fluid-check", str(path), "drone", *fast, "--accept-density"]) in (0, 1)
    rows = {c["name"]: c for c in json.loads(capsys.readouterr().out)["checks"]}
    assert rows["mean density, body 'drone'"]["ok"]
    main(["fluid-check", str(path), "drone", *fast, "--geoms", "group:2"])
    rows = {c["name"]: c for c in json.loads(capsys.readouterr().out)["checks"]}
    assert rows["mean density, body 'drone'"]["ok"]
    assert "399.3 kg/m^3" in rows["mean density, body 'drone'"]["found"]


def test_the_checks_model_without_its_fluid_is_the_same_model_with_no_plugin():
    """``in_the_water(..., fluid=False)``, the bench's bare quadruped: the check's model and
    options with the fluid taken out, so its step is MuJoCo's own and nothing of the plugin's."""
    import mujoco

    path = os.path.join(os.path.dirname(dm_control.__file__), "suite", "quadruped.xml")
    wet, qwet = in_the_water(path, "torso")
    bare, qbare = in_the_water(path, "torso", fluid=False)
    assert wet.nplugin == 1 and bare.nplugin == 0 and qwet == qbare
    for size in ("nq", "nv", "nbody", "ngeom", "nu", "nsensor"):
        assert getattr(bare, size) == getattr(wet, size), size
    assert bare.opt.timestep == wet.opt.timestep
    assert bare.opt.disableflags == wet.opt.disableflags
    assert bare.opt.enableflags == wet.opt.enableflags
    data = mujoco.MjData(bare)
    mujoco.mj_step(bare, data, nstep=10)
    assert data.plugin_state.size == 0
