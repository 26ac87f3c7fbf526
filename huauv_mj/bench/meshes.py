"""What a mesh's face count costs in the fluid: part of ``huauv bench``.

A free body of one closed mesh geom, a UV sphere of radius 0.2 m with about 100, 1 k, 10 k
and 100 k faces, beside the same body as a box geom; geometric immersion, every term on,
contacts off; each case moving, its centre 2 m deep (wholly submerged: the plugin takes the
precomputed volume and centroid) and at the still surface (each step clips the mesh's
faces against the water plane), put back every 50 steps. Best of five, cases interleaved.
"""

from __future__ import annotations

import time

__all__ = ["FACES", "mesh_costs", "table", "uv_sphere"]

FACES = (100, 1000, 10000, 100000)
RINGS = {100: 6, 1000: 16, 10000: 50, 100000: 158}  # 4 n (n - 1) faces: 120 ... 99 224
RADIUS = 0.2
START_VEL = (0.05, -0.05, 0.02, 0.1, -0.1, 0.05)
CHUNK = 50  # steps from each start (0.1 s: the body stays deep, or at the surface)


def uv_sphere(n: int, r: float = RADIUS):
    """A closed, outward UV sphere: n rings of 2n vertices between two poles, 4 n (n - 1)
    triangles."""
    import numpy as np

    th = np.pi * np.arange(1, n) / n
    ph = np.pi * np.arange(2 * n) / n
    ring = np.stack(
        [np.outer(np.sin(th), np.cos(ph)), np.outer(np.sin(th), np.sin(ph)),
         np.outer(np.cos(th), np.ones_like(ph))], axis=-1,
    ).reshape(-1, 3)  # fmt: skip
    vert = np.concatenate([[[0, 0, 1]], ring, [[0, 0, -1]]]) * r
    faces, m = [], 2 * n
    ring_at = lambda i, j: 1 + i * m + j % m  # noqa: E731
    faces += [(0, ring_at(0, j), ring_at(0, j + 1)) for j in range(m)]
    for i in range(n - 2):
        for j in range(m):
            a, b = ring_at(i, j), ring_at(i, j + 1)
            c, d = ring_at(i + 1, j + 1), ring_at(i + 1, j)
            faces += [(a, d, c), (a, c, b)]
    south = len(vert) - 1
    faces += [(south, ring_at(n - 2, j + 1), ring_at(n - 2, j)) for j in range(m)]
    return vert, np.array(faces)


def _model(shape: str):
    import mujoco

    from huauv_mj.physics import hydro

    spec = mujoco.MjSpec()
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    if shape == "box":
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[RADIUS] * 3, density=500.0)
    else:
        vert, face = uv_sphere(RINGS[int(shape)])
        spec.add_mesh(name="m", uservert=vert.ravel().tolist(), userface=face.ravel().tolist())
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="m", density=500.0)
    hydro.attach(spec, "b", geoms="all")
    return spec.compile()


def mesh_costs(steps: int = 2000, repeats: int = 5) -> dict:
    """µs per step of the box and of each mesh, deep and at the surface, and the ratios the
    cost table reads (``mesh_100000_over_1000_surface``, ``mesh_N_over_box_deep``)."""
    import mujoco

    from huauv_mj.bench.fluid import best_of

    shapes = ["box", *map(str, FACES)]
    models = {s: _model(s) for s in shapes}

    def case(shape: str, where: str) -> float:
        model = models[shape]
        data = mujoco.MjData(model)
        n = max(CHUNK, steps // 10 if shape == "100000" and where == "surface" else steps)
        t = time.perf_counter()
        for _ in range(n // CHUNK):  # back to the start every CHUNK steps: it rises
            data.qpos[:7] = (0.0, 0.0, -2.0 if where == "deep" else 0.0, 1.0, 0.0, 0.0, 0.0)
            data.qvel[:6] = START_VEL
            mujoco.mj_step(model, data, nstep=CHUNK)
        return (time.perf_counter() - t) / (n // CHUNK * CHUNK) * 1e6

    best = best_of([(s, z) for z in ("deep", "surface") for s in shapes], repeats, case)
    out: dict = {}
    for (shape, where), us in best.items():
        name = "box" if shape == "box" else f"mesh_{shape}"
        out[f"{name}_{where}_us_per_step"] = us
    for f in FACES:
        out[f"mesh_{f}_faces"] = int(models[str(f)].mesh_facenum[0])
        out[f"mesh_{f}_over_box_deep"] = best[str(f), "deep"] / best["box", "deep"]
        out[f"mesh_{f}_over_box_surface"] = best[str(f), "surface"] / best["box", "surface"]
    out["mesh_100000_over_1000_surface"] = best["100000", "surface"] / best["1000", "surface"]
    return out


def table(m: dict) -> str:
    """The cost table: µs per step deep and at the surface, each against the box."""
    head = "`huauv bench --profile meshes`"
    if "date" in m:
        head += f", {m['date']}, {m['machine']}, mujoco {m['mujoco']}"
    lines = [head, "", "| geom | faces | deep, µs/step | x box | surface, µs/step | x box |",
             "|---|---|---|---|---|---|",
             f"| box | 12 | {m['box_deep_us_per_step']:.2f} | 1 | "
             f"{m['box_surface_us_per_step']:.2f} | 1 |"]  # fmt: skip
    for f in FACES:
        lines.append(
            f"| UV sphere | {m[f'mesh_{f}_faces']} | {m[f'mesh_{f}_deep_us_per_step']:.2f} | "
            f"{m[f'mesh_{f}_over_box_deep']:.2f} | {m[f'mesh_{f}_surface_us_per_step']:.2f} | "
            f"{m[f'mesh_{f}_over_box_surface']:.2f} |"
        )
    lines += ["", f"At the surface, 100 k faces cost {m['mesh_100000_over_1000_surface']:.2f}x "
              "1 k faces."]  # fmt: skip
    return "\n".join(lines)
