"""Convex hulls for meshes that enclose no volume as shipped (visual meshes, open shells):
``open_meshes="hull"`` floats such a mesh by its convex hull, and MuJoCo builds one only
for a mesh that collides or whose inertia is ``convex``. :func:`add_hulls` computes the
hull of each such mesh with scipy's Qhull (scipy comes with dm-control), cached by the
mesh's content, and records it in the spec as a custom numeric
``huauv_hull:MESH``: the hull's outward triangles as indices into the compiled mesh's
vertices, the format of MuJoCo's own hull (``mesh_graph``), which the plugin reads first
(hydro_create.c)."""

from __future__ import annotations

import hashlib

import mujoco
import numpy as np

from huauv_mj.core.errors import ParameterError

__all__ = ["HULL_PREFIX", "add_hulls", "convex_hull", "hull_volume", "mesh_is_open"]

HULL_PREFIX = "huauv_hull:"
_CACHE: dict[str, np.ndarray] = {}  # the hull's faces by the vertices' content (sha256)


def mesh_is_open(vert: np.ndarray, face: np.ndarray) -> bool:
    """Whether a mesh fails to close after welding its vertices by position (each directed
    edge needs exactly one opposite, none repeated), as the plugin decides (hydro_mesh.c)."""
    _, weld = np.unique(vert, axis=0, return_inverse=True)
    f = weld.ravel()[face]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    fwd = {tuple(e) for e in edges}
    counts: dict[tuple, int] = {}
    for e in map(tuple, edges):
        counts[e] = counts.get(e, 0) + 1
    return any(c != 1 or (e[1], e[0]) not in fwd for e, c in counts.items())


def convex_hull(vert: np.ndarray, name: str = "mesh") -> np.ndarray:
    """The convex hull of ``vert`` (n x 3) as outward-oriented triangles (m x 3 indices into
    ``vert``), from scipy's Qhull; cached by the vertices' bytes. Raises ParameterError
    naming ``name`` for vertices that span no volume (fewer than 4, or all in a plane)."""
    vert = np.ascontiguousarray(vert, dtype=np.float64)
    key = hashlib.sha256(vert.tobytes()).hexdigest()
    if key not in _CACHE:
        from scipy.spatial import ConvexHull, QhullError

        try:
            hull = ConvexHull(vert)
        except (QhullError, ValueError) as exc:
            raise ParameterError(
                f"mesh {name!r}: its {len(vert)} vertices span no volume (in a plane, or "
                f"fewer than 4), so it has no convex hull to float by"
            ) from exc
        faces = hull.simplices.astype(np.int32)
        a, b, c = vert[faces[:, 0]], vert[faces[:, 1]], vert[faces[:, 2]]
        inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), hull.equations[:, :3]) < 0
        faces[inward] = faces[inward][:, [0, 2, 1]]
        _CACHE[key] = faces
    return _CACHE[key].copy()


def hull_volume(vert: np.ndarray, faces: np.ndarray) -> tuple[float, np.ndarray]:
    """Volume and centroid of the closed, outward-oriented triangles ``faces`` over ``vert``
    (the divergence theorem, tetrahedra from the origin)."""
    a, b, c = (np.asarray(vert, float)[faces[:, i]] for i in range(3))
    six = np.einsum("ij,ij->i", a, np.cross(b, c))
    volume = six.sum() / 6.0
    return float(volume), (six[:, None] * (a + b + c)).sum(axis=0) / (24.0 * volume)


def add_hulls(spec: mujoco.MjSpec, model: mujoco.MjModel) -> list[str]:
    """Record a convex hull (``huauv_hull:MESH``) in ``spec`` for every mesh of ``model`` (the
    spec compiled without the plugin: :func:`huauv_mj.physics.hydro.add_hulls`) that a geom
    uses, that is open and that MuJoCo made no hull for, so that ``open_meshes="hull"``
    floats it; returns the meshes given one. Meshes already recorded are kept."""
    have = {n.name for n in spec.numerics}
    mesh_type = mujoco.mjtGeom.mjGEOM_MESH
    used = {
        int(model.geom_dataid[g]) for g in range(model.ngeom) if model.geom_type[g] == mesh_type
    }
    added = []
    for mesh in sorted(used):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_MESH, mesh)
        if not name or HULL_PREFIX + name in have or model.mesh_graphadr[mesh] >= 0:
            continue
        v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        f0, nf = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
        vert, face = model.mesh_vert[v0 : v0 + nv], model.mesh_face[f0 : f0 + nf]
        if nf == 0 or not mesh_is_open(vert, face):
            continue
        g = next(g for g in range(model.ngeom) if model.geom_type[g] == mesh_type
                 and model.geom_dataid[g] == mesh)  # fmt: skip
        b = int(model.geom_bodyid[g])
        where = f"body {model.body(b).name or f'#{b}'!r}, geom {g - int(model.body_geomadr[b])}"
        try:
            faces = convex_hull(vert, name)
        except ParameterError as exc:
            raise ParameterError(f"{where}: {exc}") from exc
        spec.add_numeric(name=HULL_PREFIX + name, data=faces.ravel().astype(float).tolist())
        added.append(name)
    return added
