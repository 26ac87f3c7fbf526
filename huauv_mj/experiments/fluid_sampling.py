"""An independent measure of what a model's geoms displace: points drawn uniformly inside each
geom (rejection sampling in its bounding box; a mesh by the parity of a ray's crossings, or
inside its convex hull), counted below a plane. It shares nothing with the plugin's exact
clipping, so :mod:`huauv_mj.experiments.fluid_check` compares the two."""

from __future__ import annotations

import mujoco
import numpy as np

from huauv_mj.physics import mesh_hull

__all__ = ["GeomSamples", "mesh_arrays", "mesh_is_open", "sample_geom", "submerged"]

SPHERE, CAPSULE, ELLIPSOID = (
    mujoco.mjtGeom.mjGEOM_SPHERE,
    mujoco.mjtGeom.mjGEOM_CAPSULE,
    mujoco.mjtGeom.mjGEOM_ELLIPSOID,
)
CYLINDER, BOX, MESH = (
    mujoco.mjtGeom.mjGEOM_CYLINDER,
    mujoco.mjtGeom.mjGEOM_BOX,
    mujoco.mjtGeom.mjGEOM_MESH,
)


class GeomSamples:
    """Points inside one geom, in its own frame, and the volume they stand for."""

    def __init__(self, geom: int, points: np.ndarray, volume: float) -> None:
        self.geom, self.points, self.volume = geom, points, volume


def mesh_arrays(model: mujoco.MjModel, g: int) -> tuple[np.ndarray, np.ndarray]:
    mesh = int(model.geom_dataid[g])
    v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    f0, nf = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
    return model.mesh_vert[v0 : v0 + nv].astype(float), model.mesh_face[f0 : f0 + nf]


def _inside_mesh(points: np.ndarray, vert: np.ndarray, face: np.ndarray) -> np.ndarray:
    """Ray parity along a fixed skew direction (Moller-Trumbore), chunked."""
    d = np.array([0.5773, 0.5774, 0.5775])
    d /= np.linalg.norm(d)
    a, b, c = vert[face[:, 0]], vert[face[:, 1]], vert[face[:, 2]]
    e1, e2 = b - a, c - a
    h = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > 1e-15
    a, e1, e2, h, det = a[ok], e1[ok], e2[ok], h[ok], det[ok]
    out = np.zeros(len(points), bool)
    step = max(1, int(2e6 // max(len(a), 1)))
    for i in range(0, len(points), step):
        p = points[i : i + step, None, :]
        s = p - a[None]
        u = np.einsum("pfj,fj->pf", s, h) / det
        q = np.cross(s, e1[None])
        v = np.einsum("pfj,j->pf", q, d) / det
        t = np.einsum("pfj,fj->pf", q, e2) / det
        hit = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        out[i : i + step] = hit.sum(1) % 2 == 1
    return out


def _inside_hull(points: np.ndarray, vert: np.ndarray) -> np.ndarray:
    from scipy.spatial import Delaunay

    return Delaunay(vert).find_simplex(points) >= 0


def _inside(
    model: mujoco.MjModel, g: int, p: np.ndarray, hull: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Which of p (geom frame) lie inside geom g, and the half extents of its bounding box."""
    s, kind = model.geom_size[g], model.geom_type[g]
    if kind == SPHERE:
        return np.sum(p**2, 1) <= s[0] ** 2, np.full(3, s[0])
    if kind == ELLIPSOID:
        return np.sum((p / s) ** 2, 1) <= 1.0, s.copy()
    if kind == BOX:
        return np.all(np.abs(p) <= s, 1), s.copy()
    if kind == CYLINDER:
        inside = (p[:, 0] ** 2 + p[:, 1] ** 2 <= s[0] ** 2) & (np.abs(p[:, 2]) <= s[1])
        return inside, np.array([s[0], s[0], s[1]])
    if kind == CAPSULE:
        z = np.clip(p[:, 2], -s[1], s[1])
        inside = p[:, 0] ** 2 + p[:, 1] ** 2 + (p[:, 2] - z) ** 2 <= s[0] ** 2
        return inside, np.array([s[0], s[0], s[1] + s[0]])
    vert, face = mesh_arrays(model, g)
    inside = _inside_hull(p, vert) if hull else _inside_mesh(p, vert, face)
    return inside, np.abs(vert).max(0)


def sample_geom(
    model: mujoco.MjModel, g: int, count: int, rng: np.random.Generator, hull: bool = False
) -> GeomSamples:
    """About ``count`` points inside geom g (its own frame), and its volume by the same count."""
    _, half = _inside(model, g, np.zeros((1, 3)), hull)
    box = rng.uniform(-1.0, 1.0, size=(count, 3)) * half
    inside, _ = _inside(model, g, box, hull)
    return GeomSamples(g, box[inside], float(inside.mean() * 8.0 * np.prod(half)))


def submerged(
    data: mujoco.MjData, samples: list[GeomSamples], volumes: dict[int, float], surface: float
) -> float:
    """The volume below the still surface z = ``surface``: each geom's share of points below
    it (posed as ``data`` has them) times that geom's volume from ``volumes``."""
    total = 0.0
    for s in samples:
        world = s.points @ data.geom_xmat[s.geom].reshape(3, 3).T + data.geom_xpos[s.geom]
        if len(world):
            total += volumes[s.geom] * float(np.mean(world[:, 2] < surface))
    return total


def mesh_is_open(model: mujoco.MjModel, g: int) -> bool:
    """Whether geom g's mesh fails to close, as the plugin decides
    (:func:`huauv_mj.physics.mesh_hull.mesh_is_open`)."""
    if model.geom_type[g] != MESH:
        return False
    return mesh_hull.mesh_is_open(*mesh_arrays(model, g))
