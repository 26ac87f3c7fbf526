"""The paper's vehicle in both immersion modes: where the water does not cut it (wholly under
water, wholly in air) the geometric twin is the blend model, force for force; at the surface
they differ by design (docs/figures/immersion.png)."""

import mujoco
import numpy as np
import pytest

from huauv_mj.core.params import VehicleParams
from huauv_mj.core.vehicles import info
from huauv_mj.core.water import Water
from huauv_mj.physics import fluid_body, geom_selection, hydro
from huauv_mj.physics.model import apply_params, fluid_config, load_model

P = VehicleParams()


def _twin(params: VehicleParams) -> mujoco.MjModel:
    """The geometric twin with its added mass and the inertia force off (the paper has
    neither), through the same public pieces that load_model uses."""
    hydro.load_plugin()
    p = params.replace(water=Water(immersion="geometric", wave_inertia=0.0))
    spec = mujoco.MjSpec.from_file(str(info(p).scene))
    body = spec.body(info(p).body)
    config = fluid_config(p)
    config["terms"] = " ".join(t for t in config["terms"].split() if t != "added_mass")
    next(x for x in spec.plugins if x.name == body.plugin.name).config = config
    fluid_body.apply(spec, info(p).body, p.volume, p.cob_offset)
    model = spec.compile()
    apply_params(model, p)
    return model


@pytest.mark.parametrize("z", [-2.0, -0.5, 0.5, 2.0])
@pytest.mark.parametrize("moving", [False, True])
def test_the_twin_is_the_blend_model_wherever_the_water_does_not_cut_it(z, moving):
    """Wholly submerged (CoM 0.5 m and 2 m deep) or wholly in air (0.5 m, 2 m up), at rest and
    moving (a tilted attitude, 1 m/s and 1 rad/s, the rotors commanded): the twin's wrench
    (passive and actuator forces) equals blend's to 1e-9 of its size."""
    blend = load_model(params=P)
    twin = _twin(P)
    vel = np.random.default_rng(int(10 * z) + 100).uniform(-1.0, 1.0, 6) * moving
    out = []
    for model in (blend, twin):
        data = mujoco.MjData(model)
        data.time = 1.3
        quat = np.array([1.0, 0.1, -0.2, 0.3])
        data.qpos[:7] = (0.1, -0.2, z, *(quat / np.linalg.norm(quat)))
        data.qvel[:6] = vel
        data.ctrl[:] = (1.0, 2.0, 3.0, 4.0, 0.5, -0.5, 1.0, -1.0)
        mujoco.mj_forward(model, data)
        out.append(data.qfrc_passive + data.qfrc_actuator)  # blend takes the off-medium
        # rotors' force back in its passive stage, the twin scales it in the actuator stage
    scale = np.abs(out[0]).max()
    np.testing.assert_allclose(out[1], out[0], rtol=0, atol=1e-9 * scale)
    assert scale > 0.01


def test_at_the_surface_the_two_differ_by_design():
    """At the still level the blend puts half the volume in the water at the CoM; the twin
    immerses what lies below z = 0, its hull riding high (d_e above the CoM): less than
    half."""
    blend, twin = load_model(params=P), _twin(P)
    vols = []
    for model in (blend, twin):
        data = mujoco.MjData(model)
        data.qpos[2] = 0.0
        mujoco.mj_forward(model, data)
        vols.append(hydro.Readout(model).body(data, "huauv").volume)
    assert vols[0] == pytest.approx(0.5 * P.volume, rel=1e-12)
    assert 0.0 < vols[1] < 0.5 * P.volume


def test_the_immersion_figures_curves_meet_table_1_away_from_the_surface():
    """docs/figures/immersion.png's data: 0.25 m under, both modes buoy rho_w V g with the
    centroid d_e above the CoM (tilted 30°: d_e sin 30° across the roll); 0.25 m up, dry."""
    from huauv_mj.experiments import immersion

    heights = np.array([-0.25, 0.25])
    for mode in ("blend", "geometric"):
        for tilt in immersion.TILTS:
            c = immersion.curves(heights, tilt, mode)
            w = np.radians(tilt)
            assert c["buoyancy"][0] == pytest.approx(P.rho_water * P.volume * P.gravity, rel=1e-9)
            assert c["up"][0] == pytest.approx(P.cob_offset * np.cos(w), rel=1e-9)
            assert c["across"][0] == pytest.approx(-P.cob_offset * np.sin(w), abs=1e-12)
            assert c["volume"][1] == 0.0 and np.isnan(c["up"][1])


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--immersion", "geometric", "--wave-inertia", "-1"], ["--wave-inertia", "-1"]),
        (["--immersion", "geometric", "--wave-inertia", "nan"], ["--wave-inertia", "nan"]),
        (["--wave-inertia", "0.5"], ["--wave-inertia", "geometric"]),
        (["--immersion", "sideways"], ["--immersion", "sideways"]),
    ],
)
def test_bad_immersion_input_exits_2_naming_it(argv, words, capsys):
    from huauv_mj.cli.parser import main

    try:
        code = main(["run", "water-to-air", "--duration", "0.1", *argv])
    except SystemExit as exc:  # argparse's own usage errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert all(w in err for w in words), err


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"immersion": "geometric", "wave_inertia": -0.5}, ["wave_inertia", "-0.5"]),
        ({"immersion": "geometric", "wave_inertia": float("inf")}, ["wave_inertia", "inf"]),
        ({"immersion": "blend", "wave_inertia": 0.0}, ["wave_inertia", "geometric"]),
        ({"immersion": "geometric", "drag": "lift"}, ["drag", "lift"]),
    ],
)
def test_a_bad_water_is_refused_by_name(kwargs, words):
    from huauv_mj.core.errors import ParameterError

    with pytest.raises(ParameterError) as err:
        Water(**kwargs)
    assert all(w in str(err.value) for w in words), err.value


def test_a_fluid_group_that_holds_no_geom_fails_the_compile(compile_error):
    xml = """<mujoco><worldbody><body name="hull"><freejoint/>
      <geom type="box" size="0.1 0.1 0.1" group="4"/></body></worldbody></mujoco>"""
    msg = compile_error(xml, {"geoms": "group:3"})
    assert "hull" in msg and "geoms" in msg and "groups named" in msg, msg
    msg = compile_error(xml, {"geoms": "group:x"})
    assert "'x'" in msg and "0 to 31" in msg, msg


def test_fluid_geoms_that_leave_no_volume_for_the_hull_are_refused():
    """A V smaller than the fixed fluid geoms' own (no hull height solves it): a clear error
    naming the body and both volumes."""
    from huauv_mj.core.errors import ParameterError
    from huauv_mj.physics.model import VEHICLE_XML

    spec = mujoco.MjSpec.from_file(str(VEHICLE_XML))
    with pytest.raises(ParameterError, match="'huauv'.*displace.*no less than the volume"):
        fluid_body.solve(spec, "huauv", 5e-4, 0.02)


@pytest.mark.parametrize("how", ["collision", "all", "group:2", "group:2,4", "c", "a c"])
def test_the_plugin_and_python_select_the_same_geoms(how):
    """geom_selection.geom_selector (fluid-check's selection) and the plugin's own parse of the same
    ``geoms`` text pick the same geoms: their volumes agree."""
    import math

    xml = """<mujoco><worldbody><body name="hull"><freejoint/>
      <geom name="a" type="box" size="0.1 0.1 0.1" group="2" contype="0" conaffinity="0"/>
      <geom name="b" type="box" size="0.05 0.05 0.05" group="3"/>
      <geom name="c" type="sphere" size="0.07" group="4" contype="0" conaffinity="0"/>
    </body></worldbody></mujoco>"""
    hydro.load_plugin()
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "hull", geoms=how)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    volumes = {"a": 8e-3, "b": 1e-3, "c": 4 / 3 * math.pi * 0.07**3}
    test = geom_selection.geom_selector(how)
    chosen = [g.name for g in spec.geoms if test(g.name, g.group, g.contype, g.conaffinity)]
    want = sum(volumes[n] for n in chosen)
    assert hydro.coefficients(model, data, "hull")["volume"] == pytest.approx(want, rel=1e-12)


def test_geoms_by_class_in_attach_and_fluid_check(tmp_path):
    """``geoms="class:NAME"``: the geoms of a default class, as authors mark visual or fluid
    shapes; an unnamed one is named body/index; a class with no geom on the bodies is a
    clear error naming it and the classes there."""
    from huauv_mj.core.errors import ParameterError
    from huauv_mj.experiments.fluid_check import CheckSettings, check_model

    xml = """<mujoco><default><default class="shell"><geom group="2" contype="0"
      conaffinity="0" mass="0"/></default></default>
      <worldbody><body name="drone" pos="0 0 1"><freejoint/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.01 0.01 0.01"/>
      <geom type="sphere" size="0.4" mass="0"/>
      <geom class="shell" type="box" size="0.1 0.1 0.05"/>
      <geom name="pod" class="shell" type="box" size="0.02 0.02 0.02" pos="0.3 0 0"/>
    </body></worldbody></mujoco>"""
    hydro.load_plugin()
    spec = mujoco.MjSpec.from_string(xml)
    hydro.attach(spec, "drone", geoms="class:shell")
    assert spec.plugins[0].config["geoms"] == "drone/1 pod"
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    vol = hydro.coefficients(model, data, "drone")["volume"]
    assert vol == pytest.approx(0.2 * 0.2 * 0.1 + 0.04**3, rel=1e-12)
    with pytest.raises(ParameterError, match="no geom of class 'hull'.*shell"):
        hydro.attach(mujoco.MjSpec.from_string(xml), "drone", geoms="class:hull")
    path = tmp_path / "drone.xml"
    path.write_text(xml)
    fast = CheckSettings(geoms="class:shell", settle=1.0, energy=1.0, samples=2000)
    report = check_model(path, "drone", fast)
    assert report.geoms == 2 and report.volume == pytest.approx(vol, rel=1e-12)


@pytest.mark.parametrize("how", ["group:1_0", "group:10\r", "group:\u0663", "group:32",
                                 "group:-1", "group:", "group:+3", "group:010"])  # fmt: skip
def test_a_malformed_group_is_refused_by_the_plugin_and_by_python_alike(how, compile_error):
    xml = """<mujoco><worldbody><body name="hull"><freejoint/>
      <geom type="box" size="0.1 0.1 0.1" group="3"/></body></worldbody></mujoco>"""
    msg = compile_error(xml, {"geoms": how})
    assert "geoms" in msg and "group" in msg, msg
    from huauv_mj.core.errors import ParameterError

    with pytest.raises(ParameterError, match="0 to 31"):
        geom_selection.geom_selector(how)
