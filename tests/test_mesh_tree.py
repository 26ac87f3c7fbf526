"""The tree of boxes a mesh of many faces is clipped through (hydro_bvh.c) against the
face-by-face clip it replaces, and the cut's area against the volume's derivative."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from huauv_mj.bench.meshes import uv_sphere
from huauv_mj.physics import plugin_lib


def _clip(vert, face, n, delta, tree):
    fn = plugin_lib.lib().huauv_hydro_clip_faces
    fn.restype = ctypes.c_double
    v = np.ascontiguousarray(vert, np.float32)
    f = np.ascontiguousarray(face, np.int32)
    n = np.ascontiguousarray(n, np.float64)
    c, cap = np.zeros(3), ctypes.c_double()
    vol = fn(v.ctypes.data_as(ctypes.c_void_p), f.ctypes.data_as(ctypes.c_void_p), len(f),
             n.ctypes.data_as(ctypes.c_void_p), ctypes.c_double(delta), tree,
             c.ctypes.data_as(ctypes.c_void_p), ctypes.byref(cap))  # fmt: skip
    return vol, c, cap.value


def _torus(big=0.3, small=0.1, n=60, m=30):
    """A closed torus (not convex: planes cut it in two loops), outward."""
    u, w = np.meshgrid(2 * np.pi * np.arange(n) / n, 2 * np.pi * np.arange(m) / m, indexing="ij")
    r = big + small * np.cos(w)
    vert = np.stack([r * np.cos(u), r * np.sin(u), small * np.sin(w)], -1).reshape(-1, 3)
    face = []
    for i in range(n):
        for j in range(m):
            a, b = i * m + j, ((i + 1) % n) * m + j
            c, d = ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
            face += [(a, b, c), (a, c, d)]
    return vert, np.array(face)


MESHES = {"sphere 9800 faces": uv_sphere(50), "torus 3600 faces": _torus()}


@pytest.mark.parametrize("name", MESHES)
def test_the_tree_clips_as_face_by_face_does(name):
    """200 random planes across the mesh: the same volume, centroid and cut area to 1e-12
    of the whole (the same sums in another order)."""
    vert, face = MESHES[name]
    rng = np.random.default_rng(7)
    whole, _, _ = _clip(vert, face, [0, 0, 1.0], 10.0, 0)
    for _ in range(200):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        delta = rng.uniform(-0.45, 0.45)
        v0, c0, a0 = _clip(vert, face, n, delta, 0)
        v1, c1, a1 = _clip(vert, face, n, delta, 1)
        assert abs(v1 - v0) <= 1e-12 * whole
        if v0 > 1e-6 * whole:
            np.testing.assert_allclose(c1, c0, atol=1e-12)
        assert a1 == pytest.approx(a0, abs=1e-12)


@pytest.mark.parametrize("name", MESHES)
@pytest.mark.parametrize("tree", [0, 1])
def test_the_cut_area_is_the_volumes_derivative(name, tree):
    """dV/d(delta) is the area of the cut (a central difference, 1e-6 m)."""
    vert, face = MESHES[name]
    n = np.array([0.3, -0.2, 0.9])
    n /= np.linalg.norm(n)
    for delta in (-0.15, -0.05, 0.0, 0.07):
        _, _, area = _clip(vert, face, n, delta, tree)
        up, _, _ = _clip(vert, face, n, delta + 1e-6, tree)
        down, _, _ = _clip(vert, face, n, delta - 1e-6, tree)
        assert area == pytest.approx((up - down) / 2e-6, rel=1e-4)
        assert area > 0.0
