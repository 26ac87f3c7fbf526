"""Writes this model's meshes (assets/*.obj): run ``python tests/corpus/drone/build.py``;
``tests/test_corpus.py`` checks that the committed files are what it writes."""

from __future__ import annotations

import math
from pathlib import Path

ASSETS = Path(__file__).parent / "assets"


def _box(sx: float, sy: float, sz: float, top: bool = True) -> tuple[list, list]:
    """A box's 8 corners and its 12 outward triangles (10 without the top: an open shell)."""
    v = [(x * sx / 2, y * sy / 2, z * sz / 2) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    if not top:
        quads = quads[:-1]  # (1 5 7 3) is the +z face
    return v, [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]


def _cylinder(r: float, h: float, n: int = 24) -> tuple[list, list]:
    """A closed n-gon prism along z, outward."""
    v = [(r * math.cos(2 * math.pi * i / n), r * math.sin(2 * math.pi * i / n), z)
         for z in (-h / 2, h / 2) for i in range(n)]  # fmt: skip
    v += [(0.0, 0.0, -h / 2), (0.0, 0.0, h / 2)]
    f = []
    for i in range(n):
        j = (i + 1) % n
        f += [(i, j, n + j), (i, n + j, n + i), (2 * n, j, i), (2 * n + 1, n + i, n + j)]
    return v, f


def _write(name: str, mesh: tuple[list, list], header: str) -> None:
    v, f = mesh
    lines = [f"# {header}"] + [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in v]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
    (ASSETS / name).write_text("\n".join(lines) + "\n")


def main() -> None:
    ASSETS.mkdir(exist_ok=True)
    # the canopy as a visual shell: open underneath (no bottom plate), as shipped meshes are
    v, f = _box(0.30, 0.30, 0.08, top=False)
    _write("canopy.obj", ([(x, y, -z) for x, y, z in v], [(a, c, b) for a, b, c in f]),
           "canopy shell, open underneath")  # fmt: skip
    _write("arm.obj", _box(0.20, 0.03, 0.02), "arm, closed")
    _write("motor.obj", _cylinder(0.02, 0.04), "motor can, closed")
    _write("prop.obj", _box(0.24, 0.025, 0.006), "two-blade propeller, closed")


if __name__ == "__main__":
    main()
