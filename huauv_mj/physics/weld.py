"""Welded bodies in huauv.fluid: the plugin gives a row (its outputs, its immersion, drag
and added mass) to each moving body, its welded descendants folded in at their true poses
(hydro_create.c, README "Welded bodies"); a body welded to the world cannot move and is
left out. These are the same rules on a compiled model (:func:`row`, :func:`rows`) and on
a spec before it is compiled (:func:`moving`)."""

from __future__ import annotations

import functools
import warnings
from typing import Any

import mujoco

from huauv_mj.core.errors import ParameterError

__all__ = ["welded_below", "members", "moving", "row", "rows", "welded_to_world"]


def row(model: mujoco.MjModel, body: int) -> tuple[int, int]:
    """The plugin's row for ``body`` (the moving body it is, or is welded to: the README's
    "Welded bodies") and the instance of that row (-1: not in the fluid)."""
    w = int(model.body_weldid[body])
    ours = _slot()
    for b in range(w, model.nbody) if w > 0 else ():
        inst = int(model.body_plugin[b])
        if int(model.body_weldid[b]) == w and inst >= 0 and int(model.plugin[inst]) == ours:
            return w, inst
    return w, -1


@functools.cache
def _slot() -> int:
    """MuJoCo's slot of the huauv.fluid plugin (another plugin on a body is not ours)."""
    from huauv_mj.physics.plugin_lib import lib

    fn = lib().huauv_hydro_slot
    return int(fn())


def members(model: mujoco.MjModel, instance: int) -> list[int]:
    """The bodies whose geoms ``instance`` immerses: those that use it, and those that use
    none and are welded to a moving body of one of its rows (hydro_member in C)."""
    out = []
    for b in range(1, model.nbody):
        w, inst = row(model, b)
        if w > 0 and (
            model.body_plugin[b] == instance or (model.body_plugin[b] < 0 and inst == instance)
        ):
            out.append(b)
    return out


def rows(model: mujoco.MjModel, instance: int) -> list[int]:
    """The bodies with a row in ``instance``'s outputs, in order: each moving body that is,
    or has a welded descendant that is, in the instance (one welded to the world is left
    out: it cannot move)."""
    return [
        w
        for w in range(1, model.nbody)
        if int(model.body_weldid[w]) == w and row(model, w)[1] == instance
    ]


def welded_to_world(b: Any) -> bool:
    """No joint on ``b`` or on any body above it: it cannot move."""
    while b is not None and b.name != "world":
        if len(b.joints) or b.mocap:  # a mocap body moves (MuJoCo gives it its own weld)
            return False
        b = b.parent
    return True


def moving(targets: list[Any], body: str) -> list[Any]:
    """``targets`` less the bodies welded to the world, each left out with one line."""
    kept = [b for b in targets if not welded_to_world(b)]
    if not kept:
        raise ParameterError(
            f"body {body!r} is welded to the world (no joint on it or above it), so it cannot "
            f"move in the water: give it one (spec.body({body!r}).add_freejoint())"
        )
    for b in targets:
        if b not in kept and b.name != "world":
            warnings.warn(
                f"huauv.fluid: body {b.name!r} is welded to the world (no joint on it or above "
                "it): it cannot move and is left out of the water",
                stacklevel=3,
            )
    return kept


def welded_below(body: Any) -> list[Any]:
    """The spec bodies welded to ``body`` (no joint between) that use no plugin: the bodies
    whose geoms count for it (:func:`members` on the compiled model)."""
    out, todo = [], list(body.bodies)
    while todo:
        b = todo.pop(0)
        if len(b.joints) or (b.plugin is not None and b.plugin.active and b.plugin.name):
            continue
        out.append(b)
        todo.extend(b.bodies)
    return out
