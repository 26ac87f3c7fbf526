"""Write the scene's two procedural textures into models/common/assets/ (run once; committed).

Usage: .venv/bin/python scripts/make_textures.py

* ``seabed.png``: sand, 512x512 and tileable: smooth value noise in a few octaves for patches
  of lighter and darker sand, wave ripples (a sinusoid whose phase the noise bends), and
  scattered pebbles;
* ``water.png``: 256x256, tileable: a blue-green base with lighter crests (the absolute value
  of band-limited noise, the usual cheap "caustic" look).

Seeded, so a rerun writes the same pixels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

ASSETS = Path(__file__).resolve().parent.parent / "models" / "common" / "assets"


def value_noise(rng: np.random.Generator, size: int, cells: int) -> np.ndarray:
    """Tileable smooth noise in [0, 1]: a random lattice of ``cells`` x ``cells``, bicubic."""
    lattice = rng.random((cells, cells))
    t = np.arange(size) * cells / size
    i = np.floor(t).astype(int)
    f = t - i
    s = f * f * (3 - 2 * f)  # smoothstep between lattice points
    a, b = i % cells, (i + 1) % cells
    rows = lattice[a] * (1 - s)[:, None] + lattice[b] * s[:, None]
    return rows[:, a] * (1 - s)[None, :] + rows[:, b] * s[None, :]


def fractal(rng: np.random.Generator, size: int, octaves: tuple[int, ...]) -> np.ndarray:
    total = sum(1 / k for k in range(1, len(octaves) + 1))
    out = sum(value_noise(rng, size, c) / (k + 1) for k, c in enumerate(octaves))
    return out / total


def seabed(size: int = 512) -> np.ndarray:
    rng = np.random.default_rng(20261213)
    patches = fractal(rng, size, (4, 8, 16, 32, 64))
    bend = fractal(rng, size, (3, 6))
    y, x = np.mgrid[0:size, 0:size] / size
    ripples = 0.5 + 0.5 * np.sin(2 * np.pi * (12 * (x + 0.3 * y) + 3.0 * bend))
    grain = rng.random((size, size))
    shade = 0.55 * patches + 0.25 * ripples + 0.2 * grain
    sand = np.array([0.76, 0.68, 0.50])
    dark = np.array([0.40, 0.36, 0.27])
    rgb = dark + (sand - dark) * shade[..., None]
    pebbles = fractal(rng, size, (48, 96)) > 0.78
    rgb[pebbles] = rgb[pebbles] * 0.6 + np.array([0.30, 0.30, 0.32]) * 0.4
    return (255 * np.clip(rgb, 0, 1)).astype(np.uint8)


def water(size: int = 256) -> np.ndarray:
    rng = np.random.default_rng(8)
    n = fractal(rng, size, (4, 8, 16))
    crest = 1.0 - np.abs(2.0 * n - 1.0)  # ridges where the noise crosses its middle
    crest = crest**6
    base = np.array([0.10, 0.38, 0.55])
    light = np.array([0.65, 0.85, 0.95])
    rgb = base + (light - base) * (0.7 * crest[..., None])
    return (255 * np.clip(rgb, 0, 1)).astype(np.uint8)


def main() -> None:
    ASSETS.mkdir(parents=True, exist_ok=True)
    for name, pixels in (("seabed.png", seabed()), ("water.png", water())):
        Image.fromarray(pixels).save(ASSETS / name, optimize=True)
        print(f"wrote {ASSETS / name} {pixels.shape}")


if __name__ == "__main__":
    main()
