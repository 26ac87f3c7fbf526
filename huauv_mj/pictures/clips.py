"""The clips committed in ``renders/``, as data: ``huauv clips`` renders them (the main job
runs it), the README shows their stills, and tests/test_frames.py checks their framing and
the committed files.

Each clip is 1280x720 at 30 fps (the comparison: two 640x720 panels side by side), 12 s of
simulated time at 1x, H.264 at CRF 28, with a still saved at ``still`` seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.water import Water, Wave
from huauv_mj.pictures.render import RenderSettings, render

__all__ = ["CLIPS", "WAVES", "Clip", "render_clips", "select"]


@dataclass(frozen=True)
class Clip:
    name: str
    scenario: str
    controllers: tuple[str, ...]
    still: float  # clip time of the README's still [s]
    water: Water | None = None
    caption: str = ""
    duration: float = 12.0

    @property
    def settings(self) -> RenderSettings:
        return RenderSettings(width=1280 // len(self.controllers), height=720, fps=30)


# 0.4 m high, 4.5 s (32 m long): the robust law keeps the geometric twin within 30 deg of
# level at the surface (docs/pictures.md, "How far the waves tilt the vehicle")
WAVES = Water(immersion="geometric", waves=(Wave(amplitude=0.2, period=4.5),))

CLIPS = (
    Clip("dive", "air-to-water", ("robust",), still=1.6),
    Clip("takeoff", "water-to-air", ("robust",), still=2.2),
    Clip("compare_takeoff", "water-to-air", ("pid", "robust"), still=1.8),
    Clip(
        "waves",
        "air-to-surface",
        ("robust",),
        still=9.6,
        water=WAVES,
        caption=" | 0.4 m, 4.5 s waves, geometric fluid",
    ),
)


def select(only: str | None) -> tuple[Clip, ...]:
    """The clips named in ``only`` (comma-separated; None: all), or a ParameterError."""
    if only is None:
        return CLIPS
    names = [n.strip() for n in only.split(",") if n.strip()]
    known = {c.name: c for c in CLIPS}
    if not names:
        raise ParameterError(f"--only names no clip; known: {', '.join(known)}")
    for name in names:
        if name not in known:
            raise ParameterError(f"unknown clip {name!r}; known: {', '.join(known)}")
    return tuple(c for c in CLIPS if c.name in names)


def render_clips(out: str | Path = "renders", clips: tuple[Clip, ...] = CLIPS) -> list[Path]:
    """Render ``clips`` into ``out``: NAME.mp4, then its still NAME.png."""
    written = []
    for clip in clips:
        path = Path(out) / f"{clip.name}.mp4"
        written.append(
            render(
                clip.scenario,
                clip.controllers,
                path,
                duration=clip.duration,
                settings=clip.settings,
                water=clip.water,
                caption=clip.caption,
                still=(clip.still, path.with_suffix(".png")),
            )
        )
    return written
