"""Convex hulls for open meshes (``open_meshes="hull"``): the project's hull (scipy's Qhull)
against closed forms for box, cylinder and sphere meshes, its orientation, its cache, and
the plugin floating a visual mesh by it (against MuJoCo's own convex-hull volume)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from huauv_mj.core.errors import ParameterError
from huauv_mj.physics import hydro, mesh_hull

ROT = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))[0]
SHIFT = np.array([0.3, -1.2, 0.7])


def _box(a=0.4, b=0.2, c=0.1):
    return np.array([[x, y, z] for x in (-a, a) for y in (-b, b) for z in (-c, c)]) / 2


def _cylinder(r=0.15, h=0.3, n=48):
    t = 2 * np.pi * np.arange(n) / n
    ring = np.stack([r * np.cos(t), r * np.sin(t)], axis=1)
    return np.concatenate([np.c_[ring, np.full(n, -h / 2)], np.c_[ring, np.full(n, h / 2)]])


def _sphere(r=0.2, n=24):
    """A UV sphere's vertices (poles and rings): symmetric about its centre."""
    pts = [[0, 0, r], [0, 0, -r]]
    for i in range(1, n):
        th = np.pi * i / n
        for j in range(2 * n):
            ph = np.pi * j / n
            pts.append([r * np.sin(th) * np.cos(ph), r * np.sin(th) * np.sin(ph), r * np.cos(th)])
    return np.array(pts)


def _uv_volume(r=0.2, n=24):
    """The UV sphere's polytope volume in closed form: each band between rings i and i+1 is
    a frustum of a regular 2n-gon pyramid stack; summed as tetrahedra from the centre."""
    total = 0.0
    ring = [r * np.sin(np.pi * i / n) for i in range(n + 1)]
    z = [r * np.cos(np.pi * i / n) for i in range(n + 1)]
    area = n * math.sin(np.pi / n)  # a regular 2n-gon of circumradius 1 has area n sin(pi/n)
    for i in range(n):  # a prismatoid: (h/6)(A0 + 4 Am + A1)
        a0, a1 = area * ring[i] ** 2, area * ring[i + 1] ** 2
        am = area * ((ring[i] + ring[i + 1]) / 2) ** 2
        total += (z[i] - z[i + 1]) / 6 * (a0 + 4 * am + a1)
    return total


CASES = {
    "box": (_box(), 0.4 * 0.2 * 0.1),
    "cylinder": (_cylinder(), 48 / 2 * 0.15**2 * math.sin(2 * math.pi / 48) * 0.3),
    "sphere": (_sphere(), _uv_volume()),
}


@pytest.mark.parametrize("shape", CASES)
def test_the_hull_has_the_closed_form_volume_and_centroid(shape):
    """Rotated and moved off the origin, each shape's hull encloses its closed-form volume
    with its centroid at the shape's centre, to 1e-9."""
    vert, volume = CASES[shape]
    moved = vert @ ROT.T + SHIFT
    faces = mesh_hull.convex_hull(moved, shape)
    v, c = mesh_hull.hull_volume(moved, faces)
    assert v == pytest.approx(volume, rel=1e-9)
    np.testing.assert_allclose(c, SHIFT, atol=1e-9)
    a, b, d = (moved[faces[:, i]] - c for i in range(3))
    assert (np.einsum("ij,ij->i", a, np.cross(b, d)) > 0).all()  # every face outward


def test_interior_points_do_not_change_the_hull_and_the_cache_keys_on_content(monkeypatch):
    vert = np.concatenate([_box(), np.random.default_rng(0).uniform(-0.04, 0.04, (50, 3))])
    faces = mesh_hull.convex_hull(vert, "box")
    assert set(faces.ravel()) <= set(range(8))
    from scipy import spatial

    calls = []
    real = spatial.ConvexHull
    monkeypatch.setattr(spatial, "ConvexHull", lambda p: calls.append(1) or real(p))
    again = mesh_hull.convex_hull(vert.copy(), "box")
    np.testing.assert_array_equal(again, faces)
    assert calls == []  # the same content: from the cache
    mesh_hull.convex_hull(vert + 1e-3, "box")
    assert calls == [1]


def test_a_flat_mesh_has_no_hull_and_says_so():
    flat = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    with pytest.raises(ParameterError, match="mesh 'blade'.*span no volume"):
        mesh_hull.convex_hull(flat, "blade")


OPEN_SHELL = """
<mujoco>
  <asset><mesh name="shell" vertex="{vertex}" face="{face}"/></asset>
  <worldbody>
    <body name="b" pos="0 0 -1">
      <freejoint/>
      <geom name="visual" type="mesh" mesh="shell" contype="0" conaffinity="0" group="2"
            density="0"/>
      <geom name="bound" type="sphere" size="0.3" mass="0.3"/>
    </body>
  </worldbody>
</mujoco>
"""


def _open_box() -> str:
    """A box shell without its top: open (its edges around the top have no opposite)."""
    faces = "0 1 3 0 3 2 4 6 7 4 7 5 0 4 5 0 5 1 2 3 7 2 7 6 0 2 6 0 6 4"
    # (x, y, z) over the eight corners; the +z face (1 3 7 5) left out
    quads = [q for q in np.array(faces.split(), int).reshape(-1, 3)]
    keep = [f for f in quads if not set(f) <= {1, 3, 5, 7}]
    vert = " ".join(f"{x:g}" for x in (_box() @ ROT.T).ravel())
    return OPEN_SHELL.format(vertex=vert, face=" ".join(map(str, np.ravel(keep))))


def test_the_plugin_floats_a_visual_open_mesh_by_the_projects_hull():
    """The visual mesh collides with nothing, so MuJoCo has no hull for it; attach computes
    one, and the plugin's volume is the hull's (to 1e-9) and MuJoCo's convex-inertia
    volume (to 1e-6: float32 vertices, another hull code)."""
    spec = mujoco.MjSpec.from_string(_open_box())
    hydro.attach(spec, "b", geoms="group:2", open_meshes="hull")
    assert [n.name for n in spec.numerics] == ["huauv_hull:shell"]
    model = spec.compile()
    assert model.mesh_graphadr[0] < 0
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    volume = hydro.coefficients(model, data, "b")["volume"]
    vert = model.mesh_vert.astype(float)
    own, _ = mesh_hull.hull_volume(vert, mesh_hull.convex_hull(vert))
    assert volume == pytest.approx(own, rel=1e-9)
    assert volume == pytest.approx(0.4 * 0.2 * 0.1, rel=1e-5)  # float32 vertices
    probe = mujoco.MjSpec.from_string(_open_box())
    probe.meshes[0].inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX
    probe.geoms[0].density = 1.0
    probe.geoms[1].mass = 0.0
    probe.geoms[1].density = 0.0
    assert probe.compile().body_mass[1] == pytest.approx(volume, rel=1e-6)


def test_a_hand_written_model_without_a_hull_is_told_how_to_add_one():
    xml = (
        _open_box()
        .replace(
            "<asset>",
            '<extension><plugin plugin="huauv.fluid"><instance name="w">'
            '<config key="geoms" value="group:2"/><config key="open_meshes" value="hull"/>'
            "</instance></plugin></extension><asset>",
        )
        .replace("<freejoint/>", '<freejoint/><plugin instance="w"/>')
    )
    hydro.load_plugin()
    with pytest.raises(ValueError, match="mesh 'shell' has no convex hull.*add_hulls"):
        mujoco.MjModel.from_xml_string(xml)
    spec = mujoco.MjSpec.from_string(xml)
    assert hydro.add_hulls(spec) == ["shell"]
    spec.compile()
    spec.numerics[0].data = [0.0, 1.0, 99.0] * 4  # not indices into its 8 vertices
    with pytest.raises(ValueError, match="'huauv_hull:shell' is not a convex hull"):
        spec.compile()
