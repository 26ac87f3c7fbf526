"""What the pictures show (huauv_mj.pictures.scenery through huauv_mj.pictures.render):
segmentation renders of
the committed clips' framing, the water's fog, the drawn waves against the plugin's surface,
and the turning rotors."""

import ctypes.util
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from huauv_mj.core.vehicles import params_for
from huauv_mj.core.water import Water, Wave
from huauv_mj.experiments import runs
from huauv_mj.physics import hydro
from huauv_mj.physics.model import load_model
from huauv_mj.pictures import clips, render, scenery

needs_osmesa = pytest.mark.skipif(
    ctypes.util.find_library("OSMesa") is None, reason="libosmesa6 is not installed"
)
OCTO = params_for("octorotor")


def _segments(clip: clips.Clip, scale: int = 10):
    """(model, vehicle body, z, segmentation, segmentation without the surface) of every
    third frame of ``clip`` at 1/scale of its size (the surface is translucent: the vehicle
    is seen through it)."""
    full = clip.settings
    small = render.RenderSettings(full.width // scale, full.height // scale, full.fps)
    params = OCTO if clip.water is None else OCTO.replace(water=clip.water)
    model = load_model(params=params)
    body = model.body("huauv").id
    see_through = mujoco.MjvOption()
    see_through.geomgroup[1] = 0
    for controller in clip.controllers:
        log = runs.run(clip.scenario, controller, clip.duration, water=clip.water).log
        with render.open_renderer(model, small) as r, render.open_renderer(model, small) as r2:
            r.enable_segmentation_rendering()
            r2.enable_segmentation_rendering()
            both = zip(
                render.views(log, model, small, r, params),
                render.views(log, model, small, r2, params, see_through),
            )
            for k, ((i, seg), (_, bare)) in enumerate(both):
                if k % 3 == 0:
                    yield model, body, float(log["pos"][i, 2]), seg, bare


@pytest.mark.slow  # 20-45 s on 2 cores: run by CI with -m slow
@needs_osmesa
@pytest.mark.parametrize("clip", clips.CLIPS, ids=lambda c: c.name)
def test_the_committed_clips_keep_the_vehicle_a_sixth_wide_and_the_surface_in_view(clip):
    widths, surfaces = [], []
    geom = int(mujoco.mjtObj.mjOBJ_GEOM)
    for model, body, z, seg, bare in _segments(clip):
        ids, kinds = bare[..., 0], bare[..., 1]
        vehicle = (kinds == geom) & (model.geom_bodyid[np.where(kinds == geom, ids, 0)] == body)
        cols = np.nonzero(vehicle.any(axis=0))[0]
        widths.append((cols.max() - cols.min() + 1) / seg.shape[1] if cols.size else 0.0)
        if abs(z) <= 3.0:
            surface = (seg[..., 1] == geom) & (seg[..., 0] == model.geom("water_surface").id)
            surfaces.append(surface.mean())
    assert min(widths) >= 1 / 6, (clip.name, min(widths))
    assert surfaces and min(surfaces) > 0.03, (clip.name, min(surfaces))  # the surface in view


def _look_down(model, renderer, eye_z: float, underwater: bool) -> np.ndarray:
    """The mean colour of a frame looking straight down from ``eye_z`` (the seabed fills it)."""
    data = mujoco.MjData(model)
    data.qpos[:3] = (40.0, 40.0, 5.0)  # the vehicle out of the picture
    mujoco.mj_kinematics(model, data)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:], cam.distance, cam.elevation = (0.0, 0.0, -10.0), eye_z + 10.0, -90.0
    eye = np.array([0.0, 0.0, eye_z])
    opt = mujoco.MjvOption()
    opt.geomgroup[1] = 0  # not the surface (the camera is under it or looks through it)
    renderer._gl_context.make_current()
    renderer.update_scene(data, camera=cam, scene_option=opt)
    scenery.Look(model).apply(renderer._mjr_context, renderer.scene, underwater, eye)
    return renderer.render().reshape(-1, 3).mean(0)


@needs_osmesa
def test_fog_makes_the_distant_seabed_bluer_in_water_and_barely_in_air():
    model = load_model()
    fog = np.array(scenery.WATER_FOG[2][:3]) * 255
    with render.open_renderer(model, render.RenderSettings(96, 64)) as r:
        near, far = _look_down(model, r, -9.0, True), _look_down(model, r, -2.0, True)
        air_near, air_far = _look_down(model, r, -9.0, False), _look_down(model, r, -2.0, False)
    assert np.linalg.norm(far - fog) < 0.5 * np.linalg.norm(near - fog)  # towards the fog
    assert (far[2] - far[0]) > (near[2] - near[0]) + 40  # bluer: sand is red over blue
    assert far.sum() < near.sum()  # and darker
    assert np.abs(air_far - air_near).max() < 3.0  # 8 m of air: no change


def test_the_drawn_surface_is_the_plugins_eta():
    water = Water(waves=(Wave(0.25, 3.5, 0.4, 1.0), Wave(0.1, 2.0, -0.8, 0.0)))
    model = load_model(params=OCTO.replace(water=water))
    data = mujoco.MjData(model)
    surface = scenery.Surface(model, data, "huauv")
    t, centre = 7.3, np.array([3.0, -2.0])
    mujoco.mj_kinematics(model, data)  # (it puts world geoms back where compiled)
    assert surface.update(t, centre)
    rng = np.random.default_rng(0)
    group = np.array([0, 1, 0, 0, 0, 0], np.uint8)  # the surface's group only
    heights, expected = [], []
    for x, y in rng.uniform(-20, 20, (25, 2)) + centre:
        geom = np.array([-1], np.int32)
        dist = mujoco.mj_ray(
            model, data, np.array([x, y, 5.0]), np.array([0, 0, -1.0]), group, 1, -1, geom
        )
        heights.append(5.0 - dist)
        eta, _ = hydro.surface(model, data, "huauv", np.array([x, y]), t)
        expected.append(float(eta))
        closed = sum(
            w.amplitude
            * math.cos(
                (2 * math.pi / w.period) ** 2
                / 9.81
                * (x * math.cos(w.heading) + y * math.sin(w.heading))
                - 2 * math.pi / w.period * t
                + w.phase
            )
            for w in water.waves
        )
        assert float(eta) == pytest.approx(closed, abs=1e-12)  # the plugin's eta is Airy's
    # the height field (1 m grid) carries eta within its interpolation error, a (k h)^2 / 8
    np.testing.assert_allclose(heights, expected, atol=0.01)
    assert np.ptp(heights) > 0.3  # and the waves are there
    still = scenery.Surface(load_model(), data, "huauv")
    assert not still.active and not still.update(t, centre)  # still water: left flat


def _skyline(model, renderer, waves: bool) -> np.ndarray:
    """Per image column, the top row of the surface, seen along the crests from an eye 5 cm
    above the still level, over a trough."""
    data = mujoco.MjData(model)
    data.qpos[:3] = (40.0, 40.0, 5.0)
    mujoco.mj_kinematics(model, data)
    surface = scenery.Surface(model, data, "huauv")
    surface.update(1.75, np.zeros(2))  # half a period: a trough under the eye
    renderer._gl_context.make_current()
    mujoco.mjr_uploadHField(model, renderer._mjr_context, surface.hfield)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:], cam.distance, cam.elevation, cam.azimuth = (0, 0, 0.05), 3.0, 0.0, 90.0
    renderer.update_scene(data, camera=cam)
    seg = renderer.render()
    water = (seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (
        seg[..., 0] == model.geom("water_surface").id
    )
    assert water.any(axis=0).all()
    return water.argmax(axis=0).astype(float)


@needs_osmesa
def test_with_waves_the_surface_line_is_not_straight():
    settings = render.RenderSettings(640, 360)
    lines = {}
    waves = Water(waves=(Wave(0.25, 3.5),))
    for name, water in (("still", Water()), ("waves", waves)):
        model = load_model(params=OCTO.replace(water=water))
        with render.open_renderer(model, settings) as r:
            r.enable_segmentation_rendering()
            rows = _skyline(model, r, name == "waves")
        x = np.arange(rows.size)
        lines[name] = np.abs(rows - np.polyval(np.polyfit(x, rows, 1), x)).max()
    assert lines["still"] <= 1.0, lines
    assert lines["waves"] >= 4.0, lines  # a V: the nearest crests, 0.25 m high, either side


def test_the_rotors_turn_at_the_visual_rate_of_their_command():
    model = load_model()
    names = ("rotor1", "rotor2", "rotor3", "rotor4", "screw5", "screw6", "screw7", "screw8")
    rotors = scenery.Rotors(model, names)
    umax = np.array([OCTO.thrust_max_air] * 4 + [OCTO.thrust_max_water] * 4)
    u = umax * np.array([1.0, 0.25, 0.0, 0.5, -1.0, 0.25, 0.0, 0.04])
    rotors.advance(u, 0.02)
    # gear[5] is the yaw torque each rotor's reaction puts on the body: it turns the other way
    sense = -np.sign(model.actuator_gear[[model.actuator(n).id for n in names], 5])
    expected = np.mod(
        scenery.VISUAL_RATE * np.sqrt(np.abs(u) / umax) * np.sign(u) * sense * 0.02, 2 * math.pi
    )
    np.testing.assert_allclose(rotors.angle, expected, atol=1e-12)
    assert rotors.discs == [model.geom(n + "_visual").id for n in names]  # found by position
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    scene = mujoco.MjvScene(model, maxgeom=100)
    rotors.draw(scene, data)
    assert scene.ngeom == 8
    blade = scene.geoms[0]
    site = model.actuator("rotor1").trnid[0]
    np.testing.assert_allclose(blade.pos, data.site_xpos[site], atol=1e-6)
    along = np.array(blade.mat).reshape(3, 3)[:, 0]  # the blade's long axis, turned by angle
    a = expected[0]
    np.testing.assert_allclose(along, [math.cos(a), math.sin(a), 0.0], atol=1e-6)


@pytest.mark.parametrize("clip", clips.CLIPS, ids=lambda c: c.name)
def test_the_committed_clip_and_its_still_are_the_clips_definition(clip):
    import imageio_ffmpeg
    import mediapy

    mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
    root = Path(__file__).resolve().parent.parent / "renders"
    mp4, png = root / f"{clip.name}.mp4", root / f"{clip.name}.png"
    assert mp4.stat().st_size <= 5e6
    still = mediapy.read_image(png).astype(int)
    assert still.shape == (720, 1280, 3)
    diffs = []
    with mediapy.VideoReader(mp4) as reader:
        assert reader.shape == (720, 1280) and reader.fps == 30
        for frame in reader:  # streamed: a whole clip is 1 GB of pixels
            diffs.append(np.abs(frame[::4, ::4].astype(int) - still[::4, ::4]).mean())
    assert len(diffs) == round(clip.duration * 30)  # 12 s at 1x
    # the still is frame `still` of the clip (lossy: near, not equal), and no other frame
    k = round(clip.still * 30)
    assert diffs[k] < 6.0 and int(np.argmin(diffs)) == k, (diffs[k], int(np.argmin(diffs)))


def test_clips_select_names_or_fails_as_a_usage_error(tmp_path, capsys):
    from huauv_mj.cli.parser import main

    assert [c.name for c in clips.select("waves, dive")] == ["dive", "waves"]
    assert clips.select(None) == clips.CLIPS
    assert main(["clips", "--only", "dive,wave", "--out", str(tmp_path / "x")]) == 2
    assert "unknown clip 'wave'" in capsys.readouterr().err
    assert main(["clips", "--only", ",", "--out", str(tmp_path / "x")]) == 2
    assert "names no clip" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()  # nothing was set up
