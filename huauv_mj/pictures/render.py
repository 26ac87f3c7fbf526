"""Offscreen MP4s of a scenario: OSMesa (or EGL) frames, captions, side by side.

A render is pure observation. The scenario runs first, exactly as ``huauv run`` runs it (the
same :func:`huauv_mj.experiments.runs.run`, the same log); frames are then drawn from the logged
poses on a separate ``MjData`` with no callbacks installed, so nothing a renderer does can
reach the physics. What a frame shows beyond the model (camera, fog, waves, rotors, markers)
is :mod:`huauv_mj.pictures.scenery`'s. The clip is written through mediapy (H.264,
yuv420p) to a temporary file and renamed into place, so an interrupted or failed render leaves
nothing at ``out``.
"""

from __future__ import annotations

import contextlib
import ctypes.util
import math
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.vehicles import info, params_for
from huauv_mj.core.water import Water

__all__ = ["RenderError", "RenderSettings", "render", "select_backend"]


class RenderError(RuntimeError):
    """Rendering is unavailable or failed (the message says how to fix it)."""


@dataclass(frozen=True)
class RenderSettings:
    width: int = 640
    height: int = 360
    fps: int = 30
    speed: float = 1.0  # simulated seconds per second of clip

    def __post_init__(self) -> None:
        for name, least in (("width", 16), ("height", 16), ("fps", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < least:
                raise ParameterError(f"{name} must be an integer >= {least}, got {value!r}")
        if self.width % 2 or self.height % 2:
            raise ParameterError(
                f"width and height must be even (H.264), got {self.width}x{self.height}"
            )
        if not (math.isfinite(self.speed) and self.speed > 0):
            raise ParameterError(f"speed must be positive, got {self.speed!r}")


def select_backend(backend: str | None = None) -> str:
    """Set ``MUJOCO_GL`` (default osmesa, unless already set) and check its library exists."""
    chosen = backend or os.environ.get("MUJOCO_GL") or "osmesa"
    if chosen not in ("osmesa", "egl"):
        raise ParameterError(f"unknown GL backend {chosen!r}; valid: osmesa, egl")
    current = os.environ.get("MUJOCO_GL")
    if current and current != chosen and "mujoco.gl_context" in sys.modules:
        raise RenderError(f"MUJOCO_GL is already {current!r} in this process; cannot switch")
    os.environ["MUJOCO_GL"] = chosen
    if chosen == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
        if ctypes.util.find_library("OSMesa") is None:
            raise RenderError(
                "OSMesa is not installed (libOSMesa not found). Install it with "
                "`sudo apt-get install libosmesa6` (Debian/Ubuntu), or run "
                "`bash scripts/setup.sh`, or choose --gl egl."
            )
    elif ctypes.util.find_library("EGL") is None:
        raise RenderError("EGL is not installed (libEGL not found): `sudo apt-get install libegl1`")
    return chosen


def _caption(frame: np.ndarray, lines: Sequence[str]) -> np.ndarray:
    from PIL import Image, ImageDraw, ImageFont

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    size = max(10, min(frame.shape[0] // 22, frame.shape[1] // 36))  # narrow panels: smaller
    try:
        font = ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1
        font = ImageFont.load_default()
    y = 4
    for line in lines:
        draw.text(
            (6, y), line, fill=(255, 255, 255), font=font, stroke_width=2, stroke_fill=(0, 0, 0)
        )
        y += size + 4
    return np.asarray(image)


def views(
    log,
    model,
    settings: RenderSettings,
    renderer,
    vehicle=None,
    option=None,
) -> Iterator[tuple[int, np.ndarray]]:
    """(log row, picture) for each frame of the clip (one per 1/fps s of clip), drawn from
    ``log`` on their own MjData: the tracking camera, the medium's fog, the plugin's waves,
    the turning rotors, the reference and the velocity. With a segmenting ``renderer`` the
    pictures are its (object id, type) pairs; ``option`` is the scene's MjvOption."""
    import mujoco

    from huauv_mj.pictures import scenery

    vehicle = vehicle or params_for("octorotor")
    names = info(vehicle)
    data = mujoco.MjData(model)
    camera = scenery.TrackingCamera(model, names.body, settings.width / settings.height)
    look = scenery.Look(model)
    surface = scenery.Surface(model, data, names.body)
    rotors = scenery.Rotors(model, names.rotors)
    rotors.blur_discs(model)
    qa = int(model.joint(names.joint).qposadr[0])
    t = log["t"]
    dt_log = float(t[1] - t[0]) if len(t) > 1 else 1.0
    dt_frame = settings.speed / settings.fps
    n = int(math.floor((t[-1] - t[0]) / settings.speed * settings.fps)) + 1
    for k in range(n):
        i = min(int(round(k * dt_frame / dt_log)), len(t) - 1)
        data.time = float(t[i])
        data.qpos[qa : qa + 3] = log["pos"][i]
        data.qpos[qa + 3 : qa + 7] = log["quat"][i]
        mujoco.mj_kinematics(model, data)
        rotors.advance(log["ctrl"][i], 1.0 / settings.fps)
        eye = camera.aim(log["pos"][i], dt_frame)
        renderer._gl_context.make_current()
        if surface.update(data.time, log["pos"][i]):
            mujoco.mjr_uploadHField(model, renderer._mjr_context, surface.hfield)
        renderer.update_scene(data, camera=camera.cam, scene_option=option)
        under = eye[2] < surface.height(eye, data.time)
        look.apply(renderer._mjr_context, renderer.scene, under, eye)
        rotors.draw(renderer.scene, data)
        scenery.markers(renderer.scene, log["ref_pos"][i], log["pos"][i], log["vel"][i])
        yield i, renderer.render()


def frames(
    log,
    model,
    settings: RenderSettings,
    caption: str,
    renderer,
    vehicle=None,
) -> Iterator[np.ndarray]:
    """The clip's captioned frames (:func:`views`): the run, the time, depth or altitude,
    the medium and which way the vehicle goes."""
    for i, picture in views(log, model, settings, renderer, vehicle):
        z, vz = float(log["pos"][i, 2]), float(log["vel"][i, 2])
        where = f"depth {-z:5.2f} m" if z < 0 else f"altitude {z:5.2f} m"
        heading = "rising" if vz > 0.05 else "sinking" if vz < -0.05 else "holding"
        medium = "under water" if z < 0 else "in air"
        line = f"t = {log['t'][i]:6.2f} s   {where}   {medium}   {heading} {vz:+.2f} m/s"
        yield _caption(picture, [caption, line])


@contextlib.contextmanager
def open_renderer(model, settings: RenderSettings):
    import mujoco

    try:
        renderer = mujoco.Renderer(model, settings.height, settings.width)
    except Exception as exc:  # the GL library or context is missing: say how to fix it
        raise RenderError(
            f"cannot create an offscreen renderer with MUJOCO_GL={os.environ.get('MUJOCO_GL')} "
            f"({type(exc).__name__}: {exc}). For OSMesa: `sudo apt-get install libosmesa6`."
        ) from exc
    try:
        yield renderer
    finally:
        renderer.close()


def write_mp4(path: Path, clip: Iterator[np.ndarray], fps: int) -> Path:
    """Encode frames as H.264 into a temp file beside ``path``, then rename it into place."""
    import imageio_ffmpeg
    import mediapy

    mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        first = next(clip)
        h, w = first.shape[:2]
        with mediapy.VideoWriter(tmp, shape=(h, w), fps=fps, codec="h264", crf=28) as writer:
            writer.add_image(first)
            for frame in clip:
                writer.add_image(frame)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def render(
    scenario: str,
    controllers: Sequence[str] = ("robust",),
    out: str | Path = "results/renders/clip.mp4",
    duration: float | None = None,
    settings: RenderSettings | None = None,
    backend: str | None = None,
    uncertainty: bool = True,
    water: Water | None = None,
    vehicle: str = "octorotor",
    caption: str = "",
    still: tuple[float, str | Path] | None = None,
) -> Path:
    """Run ``scenario`` for each controller and write one MP4 (side by side if several).

    ``water``: the immersion, waves and current the scenario runs in; the picture draws the
    waves the physics used (:class:`huauv_mj.pictures.scenery.Surface`). ``caption`` is added to
    each panel's first line; ``still`` = (t, PNG path) also saves the frame at clip time t."""
    settings = settings or RenderSettings()
    select_backend(backend)
    from huauv_mj.experiments import runs as experiments
    from huauv_mj.physics.model import load_model

    out = Path(out)
    if out.suffix.lower() != ".mp4":
        raise ParameterError(f"--out must be an .mp4 file, got {str(out)!r}")
    logs = [
        experiments.run(
            scenario, c, duration=duration, uncertainty=uncertainty, water=water, vehicle=vehicle
        ).log
        for c in controllers
    ]
    params = params_for(vehicle)
    if water is not None:
        params = params.replace(water=water)
    model = load_model(params=params)
    with open_renderer(model, settings) as renderer:
        streams = [
            frames(log, model, settings, f"{scenario} | {name}{caption}", renderer, params)
            for log, name in zip(logs, controllers)
        ]
        clip = (np.concatenate(row, axis=1) for row in zip(*streams))
        kept: dict[str, np.ndarray] = {}
        if still is not None:
            clip = _keeping(clip, round(still[0] * settings.fps), kept)
        path = write_mp4(out, clip, settings.fps)
    if still is not None:  # after the clip is in place: a failed render leaves the old pair
        from PIL import Image

        from huauv_mj.core.files import atomic_write

        image = Image.fromarray(kept["frame"])
        atomic_write(still[1], lambda f: image.save(f, format="PNG"))
    return path


def _keeping(clip: Iterator[np.ndarray], k: int, kept: dict) -> Iterator[np.ndarray]:
    """``clip``, keeping its frame ``k`` (or the last) in ``kept["frame"]`` on the way."""
    for j, frame in enumerate(clip):
        if j <= k:
            kept["frame"] = frame
        yield frame
