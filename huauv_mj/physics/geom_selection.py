"""Which geoms the ``huauv.fluid`` plugin immerses: its ``geoms`` attribute as a test on one
geom (:func:`geom_selector`, as the plugin parses it in C, hydro_create.c), and a default
class's geoms as names (:func:`class_geoms`, for ``hydro.attach`` and ``huauv fluid-check``:
the compiled model keeps no classes)."""

from __future__ import annotations

import re
from typing import Any

import mujoco

from huauv_mj.core.errors import ParameterError

__all__ = ["class_geoms", "geom_label", "geom_selector"]


def geom_selector(how: str):
    """The plugin's ``geoms`` attribute as a test on one geom, ``test(name, group, contype,
    conaffinity)``: ``collision`` (contype or conaffinity set), ``all``, ``group:N[,M...]``
    or names (the plugin's README), parsed as the plugin parses it in C (hydro_create.c:
    the same separators, groups as ASCII digits 0-31; the tests compare the two)."""
    if how.startswith("group:"):
        tokens = [t for t in re.split(r"[ \t,\n]+", how[6:]) if t]
        if not tokens or not all(re.fullmatch(r"[0-9]{1,2}", t) and int(t) <= 31 for t in tokens):
            raise ParameterError(f"geoms {how!r}: a geom group is a whole number from 0 to 31")
        groups = {int(t) for t in tokens}
        return lambda name, group, contype, conaffinity: int(group) in groups
    if how == "all":
        return lambda name, group, contype, conaffinity: True
    if how == "collision" or not how:
        return lambda name, group, contype, conaffinity: bool(contype or conaffinity)
    names = {t for t in re.split(r"[ \t,\n]+", how) if t}
    return lambda name, group, contype, conaffinity: name in names


def class_geoms(spec: mujoco.MjSpec, bodies: list[Any], how: str) -> str:
    """``geoms="class:NAME"`` as the plugin takes it: the names of the geoms of ``bodies``
    whose default class is NAME (the compiled model keeps no classes, so the selection is
    made on the spec). An unnamed one is named ``body/index`` (its index among the body's
    geoms). Any other ``how`` is returned as it is."""
    if not how.startswith("class:"):
        return how
    wanted = how[6:].strip()
    names, taken = [], {g.name for g in spec.geoms if g.name}
    for b in bodies:
        for i, g in enumerate(b.geoms):
            if g.classname is None or g.classname.name != wanted:
                continue
            if not g.name:
                name = f"{b.name or 'body'}/{i}"
                if name in taken:
                    raise ParameterError(f"geom {name!r}: the name for an unnamed geom is taken")
                g.name = name
                taken.add(name)
            names.append(g.name)
    if not names:
        classes = sorted({g.classname.name for b in bodies for g in b.geoms if g.classname})
        raise ParameterError(
            f"geoms {how!r}: no geom of class {wanted!r} on body {bodies[0].name!r} or below "
            f"(their classes: {', '.join(c or 'main' for c in classes) or 'none'})"
        )
    return " ".join(names)


def geom_label(model: mujoco.MjModel, g: int) -> str:
    """Geom ``g`` as a message names it: its name, or ``body/index (mesh name)`` for an
    unnamed one (its index among its body's geoms)."""
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
    if name:
        return repr(name)
    b = int(model.geom_bodyid[g])
    label = f"{model.body(b).name or f'#{b}'}/{g - int(model.body_geomadr[b])}"
    if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
        mesh = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_MESH, int(model.geom_dataid[g]))
        label += f" ({mesh or 'unnamed mesh'})"
    return label
