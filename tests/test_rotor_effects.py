"""The rotors' surface effects of huauv.fluid (README: "Rotors at the surface") against their
closed forms, written here a second time: the disc's lost area, the near-water ratio bounded
by Cheeseman and Bennett's rigid ground, ventilation's hysteresis loop, its state through
mj_copyData and mujoco.batch, the defaults against core.rotor_effects, and bad input."""

import math

import mujoco
import mujoco.batch as mj_batch
import numpy as np
import pytest

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.rotor_effects import ROTOR_EFFECTS, RotorEffects
from huauv_mj.core.water import Water
from huauv_mj.experiments.rotor_surface import probe, sweep
from huauv_mj.physics import hydro
from huauv_mj.physics.model import fluid_config, load_model

R = 0.1


def _model(effects="all", zaxis="0 0 1", blend=1e-4, air=1.0, water=1.0, extra=""):
    config = dict(kv.split("=") for kv in extra.split(";") if kv)
    axis = tuple(float(v) for v in zaxis.split())
    return probe(effects, axis, R, blend, air, water, config)


def disc_air(h, e):
    """The part of a disc of half-extent e above a plane its centre is h above."""
    u = np.clip(h / e, -1.0, 1.0)
    return 1.0 - (np.arccos(u) - u * np.sqrt(1.0 - u * u)) / math.pi


def near_water(x, gain=0.5, splash=1.0, penetrate=0.5, loss=0.2):
    xs = np.maximum(x, splash)
    cb = 1.0 / (1.0 - (1.0 / (4.0 * xs)) ** 2)  # Cheeseman and Bennett, R/4h
    s = np.clip((splash - x) / (splash - penetrate), 0.0, 1.0)
    return 1.0 + gain * (cb - 1.0) - loss * s * s * (3.0 - 2.0 * s)


def test_the_lost_area_is_the_disc_above_the_surface_half_at_h_zero():
    # a vertical disc (a ship's propeller): its half-extent is R; air gives nothing
    model = _model(effects="lost_area", zaxis="1 0 0", blend=1e-6, air=0.0, water=1.0)
    h = np.linspace(-1.2 * R, 1.2 * R, 97)
    got = sweep(model, h)
    a = disc_air(h, math.hypot(R, 1e-6))
    np.testing.assert_allclose(got[:, 2], a, atol=1e-12)
    np.testing.assert_allclose(got[:, 0], 1.0 - a, atol=1e-12)
    mid = sweep(model, [0.0])
    assert mid[0, 2] == pytest.approx(0.5, abs=1e-12)
    assert got[0, 2] == 0.0 and got[-1, 2] == 1.0  # wholly under, wholly out
    # a disc tilted by 30 degrees spans R sin 30 across the surface
    tilted = _model(effects="lost_area", zaxis=f"{math.sin(math.pi / 6)} 0 {math.cos(math.pi / 6)}",
                    blend=1e-6, air=0.0)  # fmt: skip
    np.testing.assert_allclose(sweep(tilted, h)[:, 2], disc_air(h, math.hypot(R / 2, 1e-6)),
                               atol=1e-9)  # fmt: skip


def test_a_level_disc_crosses_over_the_blend_width_continuously():
    w = 0.05
    model = _model(effects="lost_area", blend=w, air=1.0, water=0.0)
    h = np.linspace(-0.08, 0.08, 1601)
    got = sweep(model, h)
    np.testing.assert_allclose(got[:, 2], disc_air(h, w), atol=1e-12)
    assert np.max(np.abs(np.diff(got[:, 0]))) < 2.0 / math.pi * 1e-4 / w * 1.01  # max slope


def test_the_near_water_ratio_is_its_closed_form_bounded_by_the_rigid_ground_and_one_far_off():
    model = _model(effects="near_water", air=1.0, water=0.0)
    x = np.concatenate([np.linspace(0.01, 3.0, 600), [10.0, 50.0]])
    got = sweep(model, x * R)
    np.testing.assert_allclose(got[:, 0], near_water(x), rtol=1e-12)
    rigid = 1.0 / (1.0 - (1.0 / (4.0 * x)) ** 2)
    far = x >= 1.0
    assert np.all(got[far, 0] > 1.0) and np.all(got[far, 0] <= rigid[far])  # a gain, below ground
    assert abs(got[-1, 0] - 1.0) < 1e-4  # 50 R up: out of the effect
    assert got[0, 0] == pytest.approx(1.0 + 0.5 * (16.0 / 15.0 - 1.0) - 0.2)  # penetrated
    # continuity: no step larger than the slope allows, L 1.5 / (x_s - x_p) + G |k_CB'(x_s)|
    slope = 0.2 * 1.5 / 0.5 + 0.5 * (1 / 8) / (1 - 1 / 16) ** 2
    assert np.max(np.abs(np.diff(got[:600, 0]))) <= slope * (x[1] - x[0])
    # coefficients are the model's: no gain and no loss is no effect
    flat = _model(effects="near_water", air=1.0, water=0.0, extra="near_water=0 1 0.5 0")
    np.testing.assert_allclose(sweep(flat, x * R)[:, 0], 1.0, atol=1e-15)


def test_a_wake_that_leaves_the_surface_feels_no_near_water_effect():
    down = _model(effects="near_water", zaxis="0 0 -1", air=1.0, water=0.0)  # thrust down
    np.testing.assert_allclose(sweep(down, [0.3 * R, 0.8 * R])[:, 0], 1.0)
    data = mujoco.MjData(_model(effects="near_water", air=1.0, water=0.0))
    model = data.model
    data.ctrl[0] = -1.0  # reversed: the wake goes up
    data.qpos[0] = 0.3 * R
    mujoco.mj_forward(model, data)
    assert hydro.Readout(model).rotor(data, 0)[0] == 1.0


def test_ventilation_follows_its_hysteresis_loop_at_the_stated_depths():
    loss = 0.5
    model = _model(effects="ventilation", air=0.0, water=1.0)
    depth = np.linspace(2.0, 0.1, 191)  # over R: up towards the surface, then back down
    path = np.concatenate([depth, depth[::-1]])
    got = sweep(model, -path * R)
    up, down = got[: len(depth)], got[len(depth) :]
    on = depth[np.argmax(up[:, 3] == 1)]
    off = depth[::-1][np.argmax(down[:, 3] == 0)]
    assert 0.74 - 1e-9 <= on <= 0.75 + 1e-9  # starts at 0.75 R
    assert 1.5 - 1e-9 <= off <= 1.51 + 1e-9  # stops at 1.5 R
    between = (path > 0.76) & (path < 1.49)
    flags = got[:, 3]
    assert np.all(flags[: len(depth)][between[: len(depth)]] == 0)  # going up: not yet
    assert np.all(flags[len(depth) :][between[len(depth) :]] == 1)  # going down: still
    np.testing.assert_allclose(got[flags == 1, 0], 1.0 - loss, atol=1e-12)
    np.testing.assert_allclose(got[flags == 0, 0], 1.0, atol=1e-12)


def _ventilating():
    """A disc brought up to 0.5 R deep, then back to 1 R: ventilated on the loop's lower path."""
    model = _model(effects="all", air=0.0, water=1.0)
    data = mujoco.MjData(model)
    sweep(model, [-2 * R, -0.5 * R, -R], data)
    return model, data


def test_the_ventilation_state_survives_mj_copydata_and_reset_clears_it():
    model, data = _ventilating()
    read = hydro.Readout(model)
    assert read.rotor_surface(data, 0)[2]
    copy = mujoco.MjData(model)
    mujoco.mj_copyData(copy, model, data)
    mujoco.mj_forward(model, copy)
    assert read.rotor_surface(copy, 0)[2] and read.rotor(copy, 0)[0] == pytest.approx(0.5)
    fresh = mujoco.MjData(model)  # the same position with no history: not ventilated
    sweep(model, [-R], fresh)
    assert not read.rotor_surface(fresh, 0)[2]
    mujoco.mj_resetData(model, data)
    sweep(model, [-R], data)
    assert not read.rotor_surface(data, 0)[2]


def test_the_ventilation_state_runs_the_same_in_mujoco_batch_as_in_one_mjdata():
    # the disc rises from 2 R deep at 0.2 m/s and its body (1e6 kg) keeps that speed: it
    # ventilates at 0.75 R; a second one from 1 R deep, already ventilated, sinks
    model = _model(effects="all", air=0.0, water=1.0)
    starts = [(-2 * R, 0.2, False), (-R, -0.2, True)]
    steps = 1500
    ref = []
    for z, v, vent in starts:
        d = mujoco.MjData(model)
        d.ctrl[0] = 1.0
        if vent:
            sweep(model, [-0.5 * R], d)
        d.qpos[0], d.qvel[0] = z, v
        seq = []
        for _ in range(steps):
            mujoco.mj_step(model, d)
            seq.append(d.plugin_state.copy())
        ref.append((d, np.array(seq)))
    batch = mj_batch.Batch(model, len(starts), 2, persistent=True)
    qpos, qvel, ctrl, state = (batch.bind(n) for n in ("qpos", "qvel", "ctrl", "plugin_state"))
    for i, (z, v, vent) in enumerate(starts):
        src = mujoco.MjData(model)
        if vent:
            sweep(model, [-0.5 * R], src)  # its history: ventilated
        state[i], qpos[i], qvel[i], ctrl[i] = src.plugin_state, z, v, 1.0
    seqs = [[], []]
    for _ in range(steps):
        batch.step()
        for i in range(len(starts)):
            seqs[i].append(np.array(state[i]))
    lay = hydro.layout()
    col = lay["body_width"] + lay["ventilated"]
    for i, (_, seq) in enumerate(ref):
        np.testing.assert_array_equal(np.array(seqs[i]), seq)
    assert ref[0][1][0, col] == 0 and ref[0][1][-1, col] == 1  # rose into it
    assert ref[1][1][0, col] == 1 and ref[1][1][-1, col] == 0  # sank out of it past 1.5 R


def test_the_plugins_defaults_are_core_rotor_effects_defaults():
    fx = RotorEffects(effects=ROTOR_EFFECTS)
    a = _model(effects="all", air=1.0, water=1.0)
    nw = " ".join(map(repr, fx.near_water))
    vent = " ".join(map(repr, fx.ventilation))
    b = _model(effects="all", air=1.0, water=1.0, extra=f"near_water={nw};ventilation={vent}")
    path = np.concatenate([np.linspace(-2, 3, 201), np.linspace(3, -2, 201)]) * R
    np.testing.assert_array_equal(sweep(a, path), sweep(b, path))


def test_the_effects_are_off_in_the_papers_model_and_on_when_asked():
    plain = fluid_config(VehicleParams())
    assert "rotor_effects" not in plain
    on = VehicleParams(water=Water(rotor_effects=RotorEffects(effects=ROTOR_EFFECTS)))
    config = fluid_config(on)
    assert config["rotor_effects"] == "near_water lost_area ventilation"
    model = load_model(params=on)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("hover").id)
    data.qpos[2] = 0.5 * 0.11 - 0.08  # aerial discs (0.08 m above the CoM) R/2 over the water
    data.ctrl[:4] = 2.0
    mujoco.mj_forward(model, data)
    read = hydro.Readout(model)
    h, air, _ = read.rotor_surface(data, model.actuator("rotor1").id)
    assert h == pytest.approx(0.5 * 0.11) and air == 1.0
    eff = read.rotor(data, model.actuator("rotor1").id)[0]
    assert eff == pytest.approx(near_water(0.5), rel=1e-12)  # the model's radius, 0.11 m


@pytest.mark.parametrize(
    "extra, why",
    [
        ("rotor_radius=0", "must be > 0, got 0"),
        ("rotor_radius=-0.1", "got -0.1"),
        ("near_water=0.5 0.2 0.1 0.2", "splashing height must exceed R/4"),
        ("near_water=1.5 1 0.5 0.2", "gain must be in [0, 1]"),
        ("ventilation=1.5 0.75 0.5", "start < stop"),
        ("ventilation=0.5 1", "expected 3 numbers"),
    ],
)
def test_bad_coefficients_fail_the_compile_naming_the_value(extra, why):
    with pytest.raises(ValueError, match=f"attribute '{extra.split('=')[0]}'.*{why}".replace(
            "[", r"\[").replace("]", r"\]")):  # fmt: skip
        _model(extra=extra)


def test_unknown_or_unused_effects_fail_the_compile():
    with pytest.raises(ValueError, match="unknown effect 'splash'"):
        _model(effects="splash")
    with pytest.raises(ValueError, match="near_water.*set, but rotor_effects does not include"):
        _model(effects="ventilation", extra="near_water=0.5 1 0.5 0.2")


@pytest.mark.parametrize(
    "kwargs, why",
    [
        ({"effects": ("splash",)}, "unknown rotor effects"),
        ({"radius": (0.1, 0.0)}, "radius must be > 0"),
        ({"near_water": (0.5, 0.2, 0.1, 0.2)}, "splash > 0.25"),
        ({"ventilation": (1.0, 1.0, 0.5)}, "start < stop"),
    ],
)
def test_bad_parameters_raise_a_parameter_error(kwargs, why):
    with pytest.raises(ParameterError, match=why):
        RotorEffects(**kwargs)


@pytest.mark.parametrize("vehicle", ["octorotor", "quadrotor"])
def test_each_rotor_sites_size_is_its_visual_discs_radius(vehicle):
    from huauv_mj.core.vehicles import info, params_for

    model = load_model(params=params_for(vehicle))
    for name in info(params_for(vehicle)).rotors:
        site = model.site(model.actuator(name).trnid[0])
        disc = model.geom(f"{name}_visual")
        assert disc.type == mujoco.mjtGeom.mjGEOM_CYLINDER
        np.testing.assert_allclose(disc.pos, site.pos)
        assert site.size[0] == disc.size[0], name


def test_the_cli_refuses_a_bad_rotor_radius_or_effect_with_exit_2():
    import subprocess
    import sys

    for args, why in (
        (["--rotor-effects", "all", "--rotor-radius", "0"], "a radius must be > 0 m, got 0"),
        (["--rotor-effects", "splash"], "unknown effect 'splash'"),
        (["--rotor-radius", "0.1"], "--rotor-radius is given, but no --rotor-effects"),
    ):
        cmd = [sys.executable, "-m", "huauv_mj.cli", "run", "water-to-air", "--duration", "0.1"]
        run = subprocess.run(cmd + args, capture_output=True, text=True, timeout=120)
        assert run.returncode == 2 and why in run.stderr, (args, run.stderr)


@pytest.mark.parametrize("gear", ["0 0 -1 0 0 0", "1 0 0 0 0 0"])
def test_rotors_that_do_not_push_along_their_site_z_are_refused_with_effects_on(gear):
    xml = f"""<mujoco><option gravity="0 0 0" density="0"/>
      <extension><plugin plugin="huauv.fluid"><instance name="w">
        <config key="rotors" value="r"/><config key="rotor_effects" value="all"/>
      </instance></plugin></extension>
      <worldbody><body name="b"><freejoint/><plugin instance="w"/>
        <geom type="sphere" size="0.05"/><site name="disc" size="0.1"/></body></worldbody>
      <actuator><motor name="r" site="disc" gear="{gear}"/></actuator></mujoco>"""
    hydro.load_plugin()
    with pytest.raises(ValueError, match="rotor 'r' must push along its site's \\+z"):
        mujoco.MjModel.from_xml_string(xml)
    mujoco.MjModel.from_xml_string(xml.replace('value="all"', 'value="none"'))  # no effects: fine


def test_a_rotor_radius_without_effects_is_refused():
    with pytest.raises(ValueError, match="rotor_radius.*set, but rotor_effects is none"):
        _model(effects="none", extra="rotor_radius=0.1")


def test_a_disc_deeper_than_every_effect_reaches_skips_the_sea_with_the_same_physics():
    """In waves a disc whose centre lies below any surface the sea can have there (the surface
    at the CoM and the sea's slope bound) by more than its widest half-extent and the
    ventilation's stop depth gets the water gain without the sea at the disc: at random
    poses, wherever the plugin took that way the local surface (the plugin's own, at the
    disc) puts the disc that deep, so the full effects give the same gain; elsewhere the
    reported height is the one above the local surface."""
    from huauv_mj.core.vehicles import info
    from huauv_mj.core.water import Sea

    sea = Sea(0.5, 4.0, 3.3, 0.0, 10.0, 64).waves()  # the bench's 64-component sea
    effects = RotorEffects(effects=ROTOR_EFFECTS)
    params = VehicleParams(water=Water(immersion="geometric", waves=sea, rotor_effects=effects))
    model, kind = load_model(params=params), info(params)
    data, read = mujoco.MjData(model), hydro.Readout(model)
    config = hydro.instance_config(model, kind.body)
    water = [float(v) for v in config["rotor_water"].split()]
    blend, stop = float(config["rotor_blend"]), float(config["ventilation"].split()[1])
    rng, shortcut, full = np.random.default_rng(3), 0, 0
    for _ in range(300):
        mujoco.mj_resetDataKeyframe(model, data, model.key("hover").id)
        data.qpos[2] = rng.uniform(-2.5, 0.3)
        tilt = rng.normal(0.0, 0.3, 3)
        mujoco.mju_axisAngle2Quat(data.qpos[3:7], tilt / np.linalg.norm(tilt), np.linalg.norm(tilt))
        data.time = rng.uniform(0.0, 100.0)
        mujoco.mj_forward(model, data)
        com = data.xipos[model.body(kind.body).id]
        eta_c = hydro.surface(model, data, kind.body, com[None, :2], data.time)[0][0]
        for i, name in enumerate(kind.rotors):
            actuator = model.actuator(name).id
            site = model.actuator_trnid[actuator, 0]
            p, radius = data.site_xpos[site], model.site_size[site, 0]
            eta, grad = hydro.surface(model, data, kind.body, p[None, :2], data.time)
            h_true = (p[2] - eta[0]) / math.sqrt(1.0 + grad[0] @ grad[0])
            height, air, vented = read.rotor_surface(data, actuator)
            if abs(height - h_true) > 1e-12:  # the sea left out at this disc
                shortcut += 1
                assert h_true < -max(math.hypot(radius, blend), stop * radius)
                assert height == pytest.approx(p[2] - eta_c, abs=1e-12)
                assert air == 0.0 and not vented
                assert read.rotor(data, actuator)[0] == water[i]
            else:
                full += 1
    assert shortcut > 100 and full > 100


def test_the_deep_disc_shortcut_holds_at_its_threshold_and_keeps_the_ventilation_loop():
    """Two ventilating discs (one at the CoM, one 0.3 m off it) in a wave whose surface falls
    from the CoM to the far disc at its steepest, so that the shortcut's bound is nearly
    tight for both: lowered from 0.5 R through the hysteresis band to 3 R in 0.2 mm steps,
    each disc's effectiveness is the closed form of its own local surface at every height,
    the ventilation's loss held until the stop depth. A looser bound (no ventilation stop in
    it, or a smaller slope) would give a disc the water gain inside the band."""
    a, period, w = 0.2, 2.0, 1e-4
    xml = f"""<mujoco>
  <extension><plugin plugin="huauv.fluid"><instance name="f">
    <config key="terms" value="medium"/><config key="rotors" value="r1 r2"/>
    <config key="rotor_air" value="0 0"/><config key="rotor_water" value="1 1"/>
    <config key="rotor_blend" value="{w}"/><config key="rotor_effects" value="all"/>
    <config key="waves" value="{a} {period} 0 {math.pi / 2}"/>
  </instance></plugin></extension>
  <worldbody>
    <body name="b"><joint type="slide" axis="0 0 1"/><plugin instance="f"/>
      <geom type="sphere" size="0.05" mass="1e6"/>
      <site name="d1" size="{R}"/><site name="d2" pos="0.3 0 0" size="{R}"/>
    </body>
  </worldbody>
  <actuator><motor name="r1" site="d1" gear="0 0 1 0 0 0"/>
    <motor name="r2" site="d2" gear="0 0 1 0 0 0"/></actuator>
</mujoco>"""
    hydro.load_plugin()
    model = mujoco.MjModel.from_xml_string(xml)
    data, read = mujoco.MjData(model), hydro.Readout(model)
    data.ctrl[:] = 1.0
    start, stop, loss = RotorEffects().ventilation
    vent, shortcut = [1, 1], [0, 0]
    for z in np.concatenate([[-0.5 * R], np.arange(-0.09, -0.3, -2e-4)]):
        data.qpos[0] = z
        mujoco.mj_forward(model, data)
        for i in range(2):
            p = data.site_xpos[i]
            eta, grad = hydro.surface(model, data, "b", p[None, :2], data.time)
            h = (p[2] - eta[0]) / math.sqrt(1.0 + grad[0] @ grad[0])  # along the normal
            depth = -h / R
            vent[i] = 1 if depth < start else (0 if depth > stop else vent[i])
            height, air, vented = read.rotor_surface(data, i)
            if depth >= 0.9:  # all of the disc in water: the loss alone
                assert air == 0.0 and vented == bool(vent[i])
                assert read.rotor(data, i)[0] == pytest.approx(1.0 - loss * vent[i], abs=1e-12)
            shortcut[i] += abs(height - h) > 1e-12
    assert shortcut[0] > 100 and shortcut[1] > 100  # the deep end took the shortcut
