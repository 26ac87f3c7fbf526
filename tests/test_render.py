"""Offscreen renders: decodable MP4s, moving pictures, the underwater tint, side by side."""

import ctypes.util

import imageio_ffmpeg
import mediapy
import numpy as np
import pytest

from huauv_mj.cli.parser import main
from huauv_mj.experiments import runs as experiments
from huauv_mj.pictures import render

mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
SMALL = render.RenderSettings(width=96, height=64, fps=10, speed=1.0)
needs_osmesa = pytest.mark.skipif(
    ctypes.util.find_library("OSMesa") is None, reason="libosmesa6 is not installed"
)


@needs_osmesa
def test_a_short_dive_decodes_with_the_expected_frames_and_colours(tmp_path):
    out = render.render("air-to-water", ["robust"], tmp_path / "dive.mp4", 2.0, SMALL)
    video = mediapy.read_video(out)
    assert video.shape == (20, 64, 96, 3)  # 1.99 s of log at 10 fps, 1 x speed
    assert video.metadata.fps == 10
    diffs = [np.abs(video[k].astype(int) - video[0]).mean() for k in range(1, 20)]
    assert max(diffs) > 2.0  # the picture changes over time
    assert list(tmp_path.iterdir()) == [out]  # no partial file left


@needs_osmesa
def test_underwater_frames_are_tinted_and_side_by_side_is_twice_as_wide(tmp_path):
    log = experiments.run("hover-water", "robust", duration=0.5).log
    from huauv_mj.physics.model import load_model

    model = load_model()
    with render.open_renderer(model, SMALL) as r:
        below = next(render.frames(log, model, SMALL, "x", r))
        air_log = experiments.run("hover-air", "robust", 0.5).log
        air = next(render.frames(air_log, model, SMALL, "x", r))
    mean_below, mean_air = below.reshape(-1, 3).mean(0), air.reshape(-1, 3).mean(0)
    assert np.abs(mean_below - mean_air).max() > 10.0
    # the tint pulls frames towards the water colour: green-blue over red
    assert mean_below[2] - mean_below[0] > 30.0
    out = render.render("water-to-air", ["pid", "robust"], tmp_path / "cmp.mp4", 1.0, SMALL)
    video = mediapy.read_video(out)
    assert video.shape[1:] == (64, 192, 3)
    assert np.abs(video[5][:, :96].astype(int) - video[5][:, 96:]).mean() > 0.0  # two runs


@needs_osmesa
def test_rendering_is_pure_observation(tmp_path):
    plain = experiments.run("water-to-air", "pid", duration=1.0).log
    render.render("water-to-air", ["pid"], tmp_path / "x.mp4", 1.0, SMALL)
    again = experiments.run("water-to-air", "pid", duration=1.0).log
    for key in ("pos", "quat", "vel", "ctrl"):
        np.testing.assert_array_equal(plain[key], again[key])


def test_a_failed_or_interrupted_render_leaves_nothing_at_out(tmp_path):
    def clip():
        yield np.zeros((64, 96, 3), np.uint8)
        yield np.zeros((64, 96, 3), np.uint8)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        render.write_mp4(tmp_path / "cut.mp4", clip(), 10)
    assert list(tmp_path.iterdir()) == []


def test_missing_osmesa_says_how_to_install_it(monkeypatch):
    monkeypatch.setattr(ctypes.util, "find_library", lambda name: None)
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    with pytest.raises(render.RenderError, match="apt-get install libosmesa6"):
        render.select_backend("osmesa")


def test_bad_render_settings_exit_2(tmp_path, capsys):
    assert main(["render", "air-to-water", "--width", "7", "--out", str(tmp_path / "a.mp4")]) == 2
    assert "width" in capsys.readouterr().err
    assert main(["render", "air-to-water", "--out", str(tmp_path / "a.gif")]) == 2
    assert ".mp4" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@needs_osmesa
def test_the_render_command_writes_an_mp4(tmp_path, capsys):
    out = tmp_path / "clips" / "dive.mp4"
    argv = ["render", "air-to-water", "--duration", "1", "--width", "96", "--height", "64"]
    assert main([*argv, "--fps", "10", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert mediapy.read_video(out).shape == (10, 64, 96, 3)
