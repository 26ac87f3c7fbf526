"""Meshes that do not close: refused for buoyancy by name, or floated by their convex hull
(``open_meshes="hull"``); a closed mesh stays closed when its vertices are split per face."""

import ctypes

import mujoco
import numpy as np
import pytest

from huauv_mj.core.errors import ParameterError
from huauv_mj.physics import hydro, native

BOX = 6
CORNERS = np.array([(x, y, z) for z in (-0.1, 0.1) for y in (-0.1, 0.1) for x in (-0.1, 0.1)])
# the box's twelve triangles, outward; the last two are its lid
FACES = [(0, 2, 1), (1, 2, 3), (0, 1, 5), (0, 5, 4), (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2),
         (1, 3, 7), (1, 7, 5), (4, 5, 7), (4, 7, 6)]  # fmt: skip
OPEN = FACES[:-2]  # the box without its lid: 4 edges with no opposite
RHO, G = 1000.0, 9.81
H = float(np.float32(0.1))  # MuJoCo keeps mesh vertices in float32
VOLUME = (2.0 * H) ** 3


def _model(faces, vertices=CORNERS, *, collide=True, convex=False, **config):
    spec = mujoco.MjSpec()
    spec.option.density = 0.0
    mesh = spec.add_mesh(name="open_box", uservert=np.ravel(vertices).tolist(),
                         userface=np.ravel(faces).tolist())  # fmt: skip
    if convex:
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX
    body = spec.worldbody.add_body(name="b", pos=(0.0, 0.0, -2.0))
    body.add_freejoint()
    body.add_geom(name="lidless", type=mujoco.mjtGeom.mjGEOM_MESH, meshname="open_box", mass=1.0,
                  contype=int(collide), conaffinity=int(collide))  # fmt: skip
    hydro.attach(spec, "b", terms="buoyancy", **config)
    return spec.compile()


def _volume(model, z, quat=(1.0, 0.0, 0.0, 0.0)):
    data = mujoco.MjData(model)
    data.qpos[2], data.qpos[3:7] = z, quat
    mujoco.mj_forward(model, data)
    return hydro.Readout(model).body(data, "b").volume, data


def _box_clip(data, half):
    """The box primitive's own clip at the geom's pose (a second implementation)."""
    hydro.load_plugin()
    lib = native.library()
    lib.huauv_hydro_clip.restype = ctypes.c_double
    d3 = ctypes.c_double * 3
    rot = data.geom_xmat[0].reshape(3, 3)
    n_local = rot.T @ np.array([0.0, 0.0, 1.0])
    delta = -float(data.geom_xpos[0][2])
    return lib.huauv_hydro_clip(
        BOX, d3(*map(float, half)), d3(*n_local), ctypes.c_double(delta), d3()
    )


def test_an_open_mesh_is_refused_naming_the_geom_and_the_mesh():
    with pytest.raises(ValueError, match=r"geom 'lidless': mesh 'open_box' is not closed \(4 open"):
        _model(OPEN)


def test_a_closed_mesh_with_its_vertices_split_per_face_is_welded_and_floats_exactly():
    split = CORNERS[np.ravel(FACES)]  # 36 vertices, as an OBJ with face normals gives
    model = _model(np.arange(len(split)).reshape(-1, 3), split)
    assert model.mesh_vertnum[0] == 36
    volume, data = _volume(model, -2.0)
    assert volume == pytest.approx(VOLUME, rel=1e-9)
    assert data.qfrc_passive[2] == pytest.approx(RHO * G * VOLUME, rel=1e-9)


def test_a_face_that_welding_collapses_is_left_out_not_counted_open():
    """A sliver (0, 8, 2) whose vertex 8 sits on vertex 0: no area once welded, no volume."""
    vertices = np.vstack([CORNERS, CORNERS[:1]])
    volume, _ = _volume(_model([*FACES, (0, 8, 2)], vertices), -2.0)
    assert volume == pytest.approx(VOLUME, rel=1e-9)


def test_open_meshes_hull_floats_an_open_mesh_by_its_convex_hull():
    model = _model(OPEN, open_meshes="hull")
    volume, data = _volume(model, -2.0)
    assert volume == pytest.approx(VOLUME, rel=1e-9)  # the hull closes the lid
    assert data.qfrc_passive[2] == pytest.approx(RHO * G * VOLUME, rel=1e-9)
    # partly submerged and tilted, the hull is a box: clip for clip the box primitive's. (An
    # open mesh's own inertia is wrong; with inertia="convex" MuJoCo centres the mesh on its
    # hull, and a brick's axes are its principal axes.)
    brick = CORNERS * (1.0, 1.5, 2.0)
    model = _model(OPEN, brick, convex=True, open_meshes="hull")
    half = model.mesh_vert.max(0)
    np.testing.assert_allclose(sorted(half), (0.1, 0.15, 0.2), rtol=1e-6)
    np.testing.assert_allclose(model.mesh_vert.min(0), -half, rtol=1e-6)
    rng = np.random.default_rng(7)
    for _ in range(20):
        quat = rng.normal(size=4)
        volume, data = _volume(model, rng.uniform(-0.2, 0.2), quat / np.linalg.norm(quat))
        assert volume == pytest.approx(_box_clip(data, half), rel=1e-9, abs=1e-12)
    closed = _model(FACES, open_meshes="hull")  # a closed mesh keeps its own faces
    assert _volume(closed, -2.0)[0] == pytest.approx(VOLUME, rel=1e-9)


def test_a_visual_mesh_floats_by_the_projects_hull_or_by_mujocos_once_its_inertia_is_convex():
    """MuJoCo builds no hull for a mesh that does not collide: attach computes one (a custom
    numeric); with the mesh's inertia convex, MuJoCo's own is used and none is added."""
    model = _model(OPEN, collide=False, geoms="all", open_meshes="hull")
    assert model.nnumeric == 1 and model.mesh_graphadr[0] < 0
    assert _volume(model, -2.0)[0] == pytest.approx(VOLUME, rel=1e-9)
    model = _model(OPEN, collide=False, convex=True, geoms="all", open_meshes="hull")
    assert model.nnumeric == 0 and model.mesh_graphadr[0] >= 0
    assert _volume(model, -2.0)[0] == pytest.approx(VOLUME, rel=1e-9)


def test_an_unknown_open_meshes_value_is_refused():
    with pytest.raises(ValueError, match=r"open_meshes': unknown value 'maybe' \(known: refuse"):
        _model(FACES, open_meshes="maybe")
    assert issubclass(ParameterError, ValueError)


def test_dm_controls_dog_open_skeleton_meshes_are_refused_by_name():
    """dm_control's dog (installed with the package, nobody here wrote it): its visual skeleton
    meshes are open, so selecting every geom is refused, naming the first; with the meshes'
    inertia convex, open_meshes="hull" floats it by their hulls."""
    from pathlib import Path

    import dm_control

    path = str(Path(dm_control.__file__).parent / "suite" / "dog.xml")

    def dog(**config):
        spec = mujoco.MjSpec.from_file(path)
        spec.option.density = 0.0
        if config.pop("convex", False):
            for mesh in spec.meshes:
                mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX
        hydro.attach(spec, "torso", subtree=True, terms="buoyancy", **config)
        return spec.compile()

    with pytest.raises(ValueError, match=r"geom 'Ribcage': mesh 'Ribcage' is not closed"):
        dog(geoms="all")
    hulls = dog(geoms="all", open_meshes="hull", convex=True, surface=5.0)  # all under water
    data = mujoco.MjData(hulls)
    mujoco.mj_forward(hulls, data)
    readout = hydro.Readout(hulls)
    outputs = [readout.body(data, b) for b in readout.bodies()]
    assert len(outputs) > 50 and all(o.fraction == 1.0 for o in outputs)  # the whole dog
    assert sum(o.volume for o in outputs) > 0.01  # m^3: a dog of hulls displaces its volume
