"""Welded bodies in huauv.fluid: the plugin gives a row (its outputs, its immersion, drag
and added mass) to each moving body, its welded descendants folded in at their true poses
(hydro_create.c, README "Welded bodies"); a body welded to the world cannot move and is
left out. These are the same rules on a compiled model (:func:`row`, :func:`rows`) and on
a spec before it is compiled (:func:`moving`)."""

from __future__ import annotations

import warnings
from typing import Any

import mujoco

from huauv_mj.core.errors import ParameterError

__all__ = ["moving", "row", "rows", "welded_to_world"]


def row(model: mujoco.MjModel, body: int) -> tuple[int, int]:
    """The plugin's row for ``body`` (the moving body it is, or is welded to: the README's
    "Welded bodies") and the instance of that row (-1: not in the fluid)."""
    w = int(model.body_weldid[body])
    for b in range(w, model.nbody) if w > 0 else ():
        if int(model.body_weldid[b]) == w and model.body_plugin[b] >= 0:
            return w, int(model.body_plugin[b])
    return w, -1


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
        if len(b.joints):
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
