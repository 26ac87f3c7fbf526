"""A vehicle's fluid body: the geoms that the ``huauv.fluid`` plugin immerses in geometric mode,
solved so that fully submerged they are the vehicle of its parameters.

Each bundled vehicle carries, beside its visual and collision geoms, a class of fluid geoms
(group :data:`FLUID_GROUP`, no contacts, no mass) shaped after it: a hull, a dome on the
hull's top face, arms, masts. None overlaps another, so no water is counted twice. Their
shapes are chosen after the vehicle; then one size and one offset are solved in closed form
(:func:`solve`): the hull's half-height ``h`` for the volume V, and the hull's height ``z``
(the dome riding on its top face) for the centre of buoyancy d_e above the CoM:

    V = V_rest + V_dome + 2 pi R^2 h
    V d_e = M_rest + V_dome (z + h + h_dome) + 2 pi R^2 h z

with V_rest and M_rest the other geoms' volume and first moment along the body's z. The
vehicle's MJCF holds the solution for its nominal parameters; :func:`apply` writes the
solution for any other into a spec before it compiles (``load_model(params=...)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from huauv_mj.core.errors import ParameterError

__all__ = ["DOME", "FLUID_GROUP", "HULL", "Solution", "apply", "selector", "solve"]

FLUID_GROUP = 4  # the fluid geoms' MuJoCo group (2: visual, 3: collision, 5: sites)
HULL, DOME = "hull_fluid", "dome_fluid"  # the solved geom, and the one on its top face


def selector() -> str:
    """The plugin's ``geoms`` attribute that picks the fluid geoms."""
    return f"group:{FLUID_GROUP}"


@dataclass(frozen=True)
class Solution:
    half_height: float  # the hull's h [m]
    z: float  # the hull centre's height above the CoM [m]
    dome_z: float  # the dome centre's [m] (z + h + its own half-height)


def _volume_and_z(geom) -> tuple[float, float]:
    """A primitive's volume and the height of its centroid (its centre) in the body frame."""
    s, t = geom.size, geom.type
    if not math.isnan(geom.fromto[0]):
        a, b = np.asarray(geom.fromto[:3]), np.asarray(geom.fromto[3:])
        half, centre = 0.5 * float(np.linalg.norm(b - a)), 0.5 * (a + b)
    else:
        half, centre = float(s[1]), np.asarray(geom.pos)
    if t == mujoco.mjtGeom.mjGEOM_CYLINDER:
        vol = math.pi * s[0] ** 2 * 2.0 * half
    elif t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        vol = math.pi * s[0] ** 2 * (2.0 * half + 4.0 / 3.0 * s[0])
    elif t == mujoco.mjtGeom.mjGEOM_BOX:
        vol = 8.0 * s[0] * s[1] * s[2]
    elif t == mujoco.mjtGeom.mjGEOM_SPHERE:
        vol = 4.0 / 3.0 * math.pi * s[0] ** 3
    elif t == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        vol = 4.0 / 3.0 * math.pi * s[0] * s[1] * s[2]
    else:
        raise ParameterError(f"fluid geom {geom.name!r}: a {t.name} has no closed-form volume")
    return float(vol), float(centre[2])


def _fluid_geoms(spec: mujoco.MjSpec, body: str) -> dict:
    b = spec.body(body)
    if b is None:
        raise ParameterError(f"the model has no body {body!r}")
    geoms = {g.name: g for g in b.geoms if g.group == FLUID_GROUP}
    if HULL not in geoms:
        raise ParameterError(f"body {body!r} has no fluid geom {HULL!r} (group {FLUID_GROUP})")
    if geoms[HULL].type != mujoco.mjtGeom.mjGEOM_CYLINDER:
        raise ParameterError(f"{HULL!r} must be a cylinder, got {geoms[HULL].type.name}")
    return geoms


def solve(spec: mujoco.MjSpec, body: str, volume: float, cob: float) -> Solution:
    """The hull's half-height and height for which ``body``'s fluid geoms displace ``volume``
    [m^3] with their centroid ``cob`` [m] above the CoM (the body frame's origin)."""
    return _solve(_fluid_geoms(spec, body), body, volume, cob)


def _solve(geoms: dict, body: str, volume: float, cob: float) -> Solution:
    rest = [_volume_and_z(g) for n, g in geoms.items() if n not in (HULL, DOME)]
    v_rest = sum(v for v, _ in rest)
    m_rest = sum(v * z for v, z in rest)
    dome = geoms.get(DOME)
    v_dome, h_dome = (_volume_and_z(dome)[0], float(dome.size[1])) if dome else (0.0, 0.0)
    area = math.pi * float(geoms[HULL].size[0]) ** 2
    h = (volume - v_rest - v_dome) / (2.0 * area)
    if not h > 0.0:
        raise ParameterError(
            f"body {body!r}: its fluid geoms other than the hull already displace "
            f"{v_rest + v_dome:.6g} m^3, no less than the volume {volume:.6g} m^3"
        )
    v_hull = 2.0 * area * h
    z = (volume * cob - m_rest - v_dome * (h + h_dome)) / (v_hull + v_dome)
    return Solution(h, z, z + h + h_dome)


def apply(spec: mujoco.MjSpec, body: str, volume: float, cob: float) -> Solution:
    """Solve (:func:`solve`) and write the hull's and the dome's size and height into
    ``spec``."""
    geoms = _fluid_geoms(spec, body)
    sol = _solve(geoms, body, volume, cob)
    geoms[HULL].size[1] = sol.half_height
    geoms[HULL].pos[2] = sol.z
    if DOME in geoms:
        geoms[DOME].pos[2] = sol.dome_z
    return sol
