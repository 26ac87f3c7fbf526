"""Offscreen MP4s of a scenario: OSMesa (or EGL) frames, captions, side by side.

A render is pure observation. The scenario runs first, exactly as ``huauv run`` runs it (the
same :func:`huauv_mj.experiments.run`, the same log); frames are then drawn from the logged
poses on a separate ``MjData`` with no callbacks installed, so nothing a renderer does can
reach the physics. The camera tracks the vehicle and keeps the surface in view; frames whose
camera is below the surface are tinted like water. The clip is written through mediapy (H.264,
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

from huauv_mj.params import ParameterError, Water
from huauv_mj.vehicles import params_for

__all__ = ["RenderError", "RenderSettings", "render", "select_backend"]

WATER_TINT = np.array([18.0, 78.0, 104.0])  # RGB of the water colour blended into frames
TINT_STRENGTH = 0.45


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
    size = max(10, frame.shape[0] // 22)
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


class _Camera:
    """A free camera that follows the vehicle and keeps the surface (z = 0) in the frame."""

    def __init__(self, mujoco_module) -> None:  # noqa: ANN001
        self.cam = mujoco_module.MjvCamera()
        self.cam.type = mujoco_module.mjtCamera.mjCAMERA_FREE
        self.cam.azimuth = 120.0
        self.cam.elevation = -6.0

    def aim(self, pos: np.ndarray) -> tuple:
        x, y, z = (float(v) for v in pos)
        look = 0.7 * z  # between the vehicle and the surface, nearer the vehicle
        self.cam.lookat[:] = (x, y, look)
        self.cam.distance = 2.2 + 0.9 * abs(z)
        eye_z = look - self.cam.distance * math.sin(math.radians(self.cam.elevation))
        return self.cam, eye_z


def frames(log, model, settings: RenderSettings, caption: str, renderer) -> Iterator[np.ndarray]:  # noqa: ANN001
    """The clip's frames, drawn from ``log`` (one per 1/fps s of clip)."""
    import mujoco

    data = mujoco.MjData(model)
    camera = _Camera(mujoco)
    t = log["t"]
    dt_log = float(t[1] - t[0]) if len(t) > 1 else 1.0
    n = int(math.floor((t[-1] - t[0]) / settings.speed * settings.fps)) + 1
    for k in range(n):
        when = t[0] + k * settings.speed / settings.fps
        i = min(int(round((when - t[0]) / dt_log)), len(t) - 1)
        data.qpos[:3] = log["pos"][i]
        data.qpos[3:7] = log["quat"][i]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        cam, eye_z = camera.aim(log["pos"][i])
        renderer.update_scene(data, camera=cam)
        frame = renderer.render()
        if eye_z < 0.0:
            frame = ((1 - TINT_STRENGTH) * frame + TINT_STRENGTH * WATER_TINT).astype(np.uint8)
        z = float(log["pos"][i, 2])
        where = f"depth {-z:5.2f} m" if z < 0 else f"altitude {z:5.2f} m"
        yield _caption(frame, [caption, f"t = {t[i]:6.2f} s   {where}"])


@contextlib.contextmanager
def _renderer(model, settings: RenderSettings):  # noqa: ANN001, ANN202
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
    out: str | Path = "renders/clip.mp4",
    duration: float | None = None,
    settings: RenderSettings | None = None,
    backend: str | None = None,
    uncertainty: bool = True,
    water: Water | None = None,
    vehicle: str = "octorotor",
) -> Path:
    """Run ``scenario`` for each controller and write one MP4 (side by side if several).

    ``water``: the immersion, waves and current the scenario runs in (the picture still
    shows the still surface)."""
    settings = settings or RenderSettings()
    select_backend(backend)
    from huauv_mj import experiments
    from huauv_mj.model import load_model

    out = Path(out)
    if out.suffix.lower() != ".mp4":
        raise ParameterError(f"--out must be an .mp4 file, got {str(out)!r}")
    logs = [
        experiments.run(
            scenario, c, duration=duration, uncertainty=uncertainty, water=water, vehicle=vehicle
        ).log
        for c in controllers
    ]
    model = load_model(params=params_for(vehicle))
    with _renderer(model, settings) as renderer:
        streams = [
            frames(log, model, settings, f"{scenario} | {name}", renderer)
            for log, name in zip(logs, controllers)
        ]
        clip = (np.concatenate(row, axis=1) for row in zip(*streams))
        return write_mp4(out, clip, settings.fps)
