"""Submerged volume and centre of buoyancy of each primitive, against a second
implementation: axial slicing with exact disc segments, integrated by Gauss-Legendre over
pieces split at every kink (and, for meshes, against the primitives they tessellate)."""

import ctypes
import math

import mujoco
import numpy as np
import pytest

from huauv_mj.physics import hydro, native

SPHERE, CAPSULE, ELLIPSOID, CYLINDER, BOX = 2, 3, 4, 5, 6
XG, WG = np.polynomial.legendre.leggauss(30)


def clip(kind, size, n, delta):
    """The plugin's clip of one primitive in its own frame: water is {x : n.x < delta}."""
    hydro.load_plugin()
    lib = native.library()
    lib.huauv_hydro_clip.restype = ctypes.c_double
    d3 = ctypes.c_double * 3
    c = d3()
    v = lib.huauv_hydro_clip(kind, d3(*size), d3(*n), ctypes.c_double(delta), c)
    return v, np.array(c[:])


def _segment(rho, c):
    c = np.clip(c, -rho, rho)
    q = np.maximum(rho * rho - c * c, 0.0)
    safe = np.where(rho > 0, rho, 1.0)
    return rho * rho * (np.pi - np.arccos(np.clip(c / safe, -1, 1))) + c * np.sqrt(
        q
    ), -2 / 3 * q**1.5


def _slices(s, w, rho, n, delta):
    nz, npp = n[2], math.hypot(n[0], n[1])
    if npp > 0:
        area, mom = _segment(rho, (delta - nz * s) / npp)
    else:
        area, mom = np.where(nz * s < delta, np.pi * rho**2, 0.0), 0 * s
    return np.array([np.sum(w * area), np.sum(w * s * area), np.sum(w * mom)])


def _pieces(fn, lo, hi, splits, nsub=16):
    pts = sorted({lo, hi, *[p for p in splits if lo < p < hi]})
    out = np.zeros(3)
    for a, b in zip(pts[:-1], pts[1:]):
        edges = np.linspace(a, b, nsub + 1)
        for e0, e1 in zip(edges[:-1], edges[1:]):
            out += fn((e1 - e0) / 2 * XG + (e1 + e0) / 2, WG * (e1 - e0) / 2)
    return out


def _roots(f, lo, hi, extra=()):
    grid = np.sort(np.concatenate([np.linspace(lo, hi, 4001), [e for e in extra if lo < e < hi]]))
    fv = f(grid)
    roots = []
    for i in np.nonzero(np.sign(fv[:-1]) * np.sign(fv[1:]) < 0)[0]:
        a, b = grid[i], grid[i + 1]
        for _ in range(200):
            m = (a + b) / 2
            a, b = (m, b) if np.sign(f(m)) == np.sign(f(a)) else (a, m)
        roots.append((a + b) / 2)
    return roots


def reference(kind, r, h, n, delta):
    """(volume, centroid) of a cylinder or capsule (axis z, radius r, half-length h) below
    n.x < delta, by axial slicing; the caps in the angle theta, s = h + r sin(theta)."""
    n = np.asarray(n, float)
    nz, npp = n[2], math.hypot(n[0], n[1])
    uh = n[:2] / npp if npp > 0 else np.array([1.0, 0.0])
    splits = [(delta - npp * r) / nz, (delta + npp * r) / nz, delta / nz] if nz else []
    total = _pieces(lambda s, w: _slices(s, w, np.full_like(s, r), n, delta), -h, h, splits)
    if kind == CAPSULE:
        for sign in (-1, 1):

            def fn(th, w, sign=sign):
                return _slices(
                    sign * (h + r * np.sin(th)), w * r * np.cos(th), r * np.cos(th), n, delta
                )

            def kink(th, sign=sign):
                c = (delta - nz * sign * (h + r * np.sin(th))) / npp if npp > 0 else np.inf
                return c * c - (r * np.cos(th)) ** 2

            extra = []
            if nz and -1 < (delta / nz * sign - h) / r < 1:
                extra = [math.asin((delta / nz * sign - h) / r)]
            ks = _roots(kink, 0, np.pi / 2, extra) if npp > 0 else []
            total += _pieces(fn, 0, np.pi / 2, ks + extra)
    vol, ms, mu = total
    if vol <= 0:
        return 0.0, np.zeros(3)
    return vol, np.array([mu * uh[0] / vol, mu * uh[1] / vol, ms / vol])


SPECIAL = [
    (0, 0, 1.0),
    (1.0, 0, 0),
    (math.sin(1e-5), 0, math.cos(1e-5)),
    (math.cos(1e-9), 0, math.sin(1e-9)),
    (math.cos(1e-6), 0, math.sin(1e-6)),
    (math.sin(1e-3), 0, -math.cos(1e-3)),
    (0.6, 0, 0.8),
    (-0.6, 0, -0.8),
]


@pytest.mark.parametrize("kind", [CYLINDER, CAPSULE])
def test_cylinders_and_capsules_match_the_slicing_reference(kind):
    """Any orientation, including within 1e-9 of parallel and of perpendicular to the axis:
    volume within 1e-10 of the whole shape's, centroid within 1e-9 of its length."""
    rng = np.random.default_rng(1)
    for trial in range(120):
        n = np.array(SPECIAL[trial % len(SPECIAL)] if trial < 40 else rng.normal(size=3))
        n /= np.linalg.norm(n)
        r, h = rng.uniform(0.05, 0.5), rng.uniform(0.01, 0.8)
        ext = h + (r if kind == CAPSULE else 0)
        delta = rng.uniform(-1.1, 1.1) * (abs(n[2]) * ext + math.hypot(n[0], n[1]) * r)
        v, c = clip(kind, (r, h, 0), n, delta)
        vr, cr = reference(kind, r, h, n, delta)
        full = math.pi * r * r * 2 * h + (4 / 3 * math.pi * r**3 if kind == CAPSULE else 0)
        assert abs(v - vr) < 1e-10 * full, (n, r, h, delta)
        if vr > 1e-6 * full:
            assert np.linalg.norm(c - cr) < 1e-9 * ext, (n, r, h, delta)


def test_a_capsule_of_zero_length_is_a_sphere_and_spheres_are_caps():
    rng = np.random.default_rng(2)
    for _ in range(50):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        r, delta = rng.uniform(0.1, 1.0), rng.uniform(-1.2, 1.2)
        vs, cs = clip(SPHERE, (r, 0, 0), n, delta * r)
        vc, cc = clip(CAPSULE, (r, 0.0, 0), n, delta * r)
        assert vc == pytest.approx(vs, rel=1e-11, abs=1e-14)
        np.testing.assert_allclose(cc, cs, atol=1e-11)
        hcap = np.clip(r + delta * r, 0, 2 * r)  # the cap: pi h^2 (3 r - h) / 3
        assert vs == pytest.approx(math.pi * hcap**2 * (3 * r - hcap) / 3, rel=1e-12, abs=1e-15)


def _monte_carlo(kind, size, n, delta, count=1_000_000, seed=3):
    rng = np.random.default_rng(seed)
    s = np.asarray(size, float)
    p = rng.uniform(-1, 1, size=(count, 3)) * s
    inside = np.ones(count, bool) if kind == BOX else np.sum((p / s) ** 2, 1) <= 1
    wet = inside & (p @ n < delta)
    return wet.mean() * 8 * np.prod(s), p[wet].mean(0)


@pytest.mark.parametrize("kind, size", [(ELLIPSOID, (0.3, 0.1, 0.2)), (BOX, (0.3, 0.1, 0.2))])
def test_ellipsoids_and_boxes_match_monte_carlo(kind, size):
    """A million samples: volume within 0.5 % of the shape's, centroid within 1 mm."""
    n = np.array([0.3, -0.5, 0.81])
    n /= np.linalg.norm(n)
    whole = (4 / 3 * math.pi if kind == ELLIPSOID else 8) * np.prod(size)
    for delta in (-0.15, 0.0, 0.07):
        v, c = clip(kind, size, n, delta)
        vm, cm = _monte_carlo(kind, size, n, delta)
        assert abs(v - vm) < 5e-3 * whole and np.linalg.norm(c - cm) < 1e-3


def test_box_clipping_is_exact_where_it_has_a_closed_form():
    e = (0.3, 0.1, 0.2)
    v, c = clip(BOX, e, (0, 0, 1.0), 0.05)  # a horizontal cut: a slab
    assert v == pytest.approx(0.6 * 0.2 * 0.25, rel=1e-14)
    np.testing.assert_allclose(c, (0, 0, (0.05 - 0.2) / 2), atol=1e-15)
    s = 1 / math.sqrt(2)  # the diagonal through two opposite edges: half, centroid on it
    v, c = clip(BOX, (0.1, 0.1, 0.1), (s, 0, s), 0.0)
    assert v == pytest.approx(0.004, rel=1e-14)
    np.testing.assert_allclose(c, (-0.1 / 3, 0, -0.1 / 3), atol=1e-15)


def _mesh_model(vertices, faces):
    hydro.load_plugin()
    spec = mujoco.MjSpec()
    mesh = spec.add_mesh(name="m")
    mesh.uservert = np.asarray(vertices, float).ravel().tolist()
    mesh.userface = np.asarray(faces, int).ravel().tolist()
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="m", density=500)
    return spec.compile()


def _icosphere(level):
    t = (1 + 5**0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]  # fmt: skip
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]  # fmt: skip
    v = [np.array(p) / np.linalg.norm(p) for p in v]
    for _ in range(level):
        cache, nf = {}, []

        def mid(a, b, cache=cache):
            key = (min(a, b), max(a, b))
            if key not in cache:
                p = v[a] + v[b]
                v.append(p / np.linalg.norm(p))
                cache[key] = len(v) - 1
            return cache[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return np.array(v), np.array(f)


def test_a_mesh_is_clipped_exactly_a_box_mesh_equals_the_box():
    """A mesh is clipped face by face: a box given as 12 triangles gives the box's numbers at
    every cut, in the geom's frame (MuJoCo recentres meshes; the clip follows)."""
    corners = np.array([(x, y, z) for x in (-0.3, 0.3) for y in (-0.1, 0.1) for z in (-0.2, 0.2)])
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7),
             (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]  # fmt: skip
    model = _with_fluid(_mesh_model(corners, faces))
    data = mujoco.MjData(model)
    half = model.mesh_vert.max(0)  # MuJoCo turns the mesh to its principal axes
    np.testing.assert_allclose(sorted(half), (0.1, 0.2, 0.3), rtol=1e-6)
    np.testing.assert_allclose(model.mesh_vert.min(0), -half, rtol=1e-6)
    rng = np.random.default_rng(4)
    readout = hydro.Readout(model)
    for _ in range(30):
        quat = rng.normal(size=4)
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        data.qpos[2] = rng.uniform(-0.3, 0.3)
        mujoco.mj_forward(model, data)
        rot = data.geom_xmat[0].reshape(3, 3)
        n_local = rot.T @ np.array([0, 0, 1.0])
        delta = -data.geom_xpos[0][2]  # still water at z = 0
        out = readout.body(data, "b")
        cm = rot.T @ (np.array(out.buoyancy_centre) - data.geom_xpos[0])
        vb, cb = clip(BOX, tuple(map(float, half)), n_local, delta)
        assert out.volume == pytest.approx(vb, rel=1e-9, abs=1e-12)
        if vb > 1e-9:
            np.testing.assert_allclose(cm, cb, atol=1e-9)


def _with_fluid(model):
    """The compiled mesh (recentred, turned to its principal axes) with the fluid attached."""
    spec = mujoco.MjSpec()
    mesh = spec.add_mesh(name="m")
    mesh.uservert = model.mesh_vert.ravel().tolist()
    mesh.userface = model.mesh_face.ravel().tolist()
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="m", density=500)
    hydro.attach(spec, "b")
    return spec.compile()


def test_a_tessellated_sphere_converges_on_the_sphere():
    """An icosphere's clip approaches the spherical cap as the facets shrink: the error falls
    by about 4 per level (second order), to 0.3 % at 5120 faces."""
    errors = []
    for level in (2, 3, 4):
        v, f = _icosphere(level)
        model = _with_fluid(_mesh_model(v, f))
        data = mujoco.MjData(model)
        data.qpos[2] = 0.3  # the water 0.3 r below the centre
        mujoco.mj_forward(model, data)
        vol = hydro.Readout(model).body(data, "b").volume
        h = 0.7
        errors.append(abs(vol / (math.pi * h * h * (3 - h) / 3) - 1))
    assert errors[2] < 3e-3 and errors[1] / errors[2] > 3.5 and errors[0] / errors[1] > 3.5
