"""Models as users bring them to ``huauv fluid-check`` and ``hydro.attach``: URDF (through
MuJoCo's own URDF compiler, a base with no joint, links welded by fixed joints), and the
bad inputs that must exit 2 with one line naming the file, the body and the geom."""

from __future__ import annotations

import math

import mujoco
import pytest

from huauv_mj.cli import main
from huauv_mj.experiments.fluid_check import check_model
from huauv_mj.physics import hydro

URDF = """<robot name="float_drone">
  <link name="base">
    <inertial><origin xyz="0 0 -0.01"/><mass value="2.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.3 0.3 0.1"/></geometry></collision>
  </link>
  {props}
</robot>"""
PROP = """<link name="prop{i}">
    <collision><geometry><cylinder radius="0.06" length="0.01"/></geometry></collision>
  </link>
  <joint name="fix{i}" type="fixed"><parent link="base"/><child link="prop{i}"/>
    <origin xyz="{x} {y} 0.06"/></joint>"""
VOLUME = 0.3 * 0.3 * 0.1 + 4 * math.pi * 0.06**2 * 0.01


def _urdf(tmp_path):
    props = "\n".join(
        PROP.format(i=i, x=0.2 * sx, y=0.2 * sy)
        for i, (sx, sy) in enumerate([(1, 1), (-1, 1), (-1, -1), (1, -1)])
    )
    path = tmp_path / "robot.urdf"
    path.write_text(URDF.format(props=props))
    return path


def test_fluid_check_takes_a_urdf_by_its_base(tmp_path, capsys):
    """The base gets a free joint (said in the notes), the massless propeller links stay
    bodies welded to it and count for its volume."""
    path = _urdf(tmp_path)
    assert main(["fluid-check", str(path), "base"]) == 0
    out = capsys.readouterr().out
    assert "'base' has no joint: the check gives it a free joint" in out
    report = check_model(path, "base")
    assert report.bodies == 1 and report.geoms == 5
    assert report.volume == pytest.approx(VOLUME, rel=1e-9)


def test_attach_works_on_a_spec_loaded_from_urdf(tmp_path):
    spec = mujoco.MjSpec.from_file(str(_urdf(tmp_path)))
    with pytest.raises(ValueError, match="'base' is welded to the world.*add_freejoint"):
        hydro.attach(spec, "base", subtree=True)
    spec.body("base").add_freejoint()
    hydro.attach(spec, "base", subtree=True)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert hydro.coefficients(model, data, "base")["volume"] == pytest.approx(VOLUME, rel=1e-9)


FLAT = """<mujoco><asset><mesh name="blade" inertia="shell" vertex="0 0 0 1 0 0 0 1 0 1 1 0"
  face="0 1 3 0 3 2"/></asset><worldbody><body name="b"><freejoint/>
  <geom type="mesh" mesh="blade" contype="0" conaffinity="0" group="2" density="0"/>
  <geom type="box" size="0.1 0.1 0.1"/></body></worldbody></mujoco>"""


@pytest.mark.parametrize(
    "name, text, args, words",
    [
        ("bad.urdf", "<robot name='r'><link name='base'>", [], ["bad.urdf", "does not load"]),
        (
            "box.xml",
            FLAT,
            ["--geoms", "group:7"],
            ["box.xml", "body 'b'", "geoms=group:7", "their groups: 0, 2"],
        ),
        ("box.xml", FLAT, ["--geoms", "class:nosuch"], ["no geom of class 'nosuch'"]),
        ("box.xml", FLAT, ["--geoms", "nosuch"], ["no geom 'nosuch'"]),
        (
            "flat.xml",
            FLAT,
            ["--geoms", "group:2", "--open-meshes", "hull"],
            ["flat.xml", "body 'b', geom 0", "mesh 'blade'", "span no volume"],
        ),
    ],
)
def test_bad_models_and_selections_exit_2_naming_file_body_and_geom(
    tmp_path, capsys, name, text, args, words
):
    path = tmp_path / name
    path.write_text(text)
    assert main(["fluid-check", str(path), "b", *args]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, err
    assert list(tmp_path.iterdir()) == [path]  # nothing written


@pytest.mark.parametrize(
    "model, body", [("octorotor/octorotor.xml", "huauv"), ("quadrotor/quadrotor.xml", "quadrotor")]
)
def test_the_projects_own_vehicles_are_checked_with_their_own_instance(model, body, capsys):
    """A model that declares huauv.fluid is checked with the attributes it declares: the
    octorotor in blend immersion (its declared volume), the quadrotor geometric."""
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "models" / model
    assert main(["fluid-check", str(path), body]) == 0
    out = capsys.readouterr().out
    assert f"its own huauv.fluid instance {body!r}" in out and "ready for the water" in out
    report = check_model(path, body)
    from huauv_mj.core.params import VehicleParams
    from huauv_mj.core.vehicles import QUADROTOR

    params = QUADROTOR if body == "quadrotor" else VehicleParams()
    assert report.volume == pytest.approx(params.volume, rel=1e-9)


def test_the_checks_terms_are_the_plugins_and_a_declared_set_is_kept():
    from huauv_mj.experiments import fluid_declared as fluid_check

    hydro.load_plugin()
    spec = mujoco.MjSpec.from_string(
        "<mujoco><worldbody><body name='b'><freejoint/><geom type='box' size='.1 .1 .1'/>"
        "</body></worldbody></mujoco>"
    )
    hydro.attach(spec, "b", terms="nosuch")
    with pytest.raises(ValueError) as err:
        spec.compile()
    known = str(err.value).split("(known: all none ")[1].split(",")[0].split()
    assert tuple(known) == fluid_check.TERMS
    terms = "buoyancy linear_drag angular_drag gyroscopic medium disturbance"
    assert fluid_check.terms("all", terms) == "buoyancy linear_drag angular_drag gyroscopic medium"
    assert fluid_check.terms("buoyancy added_mass", terms) == "buoyancy"
    assert fluid_check.terms("buoyancy added_mass", "all") == "buoyancy added_mass"
    assert fluid_check.terms("all", "-radiation -disturbance").split()[-1] == "medium"
