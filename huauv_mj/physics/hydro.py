"""Water for any MuJoCo model: the ``huauv.fluid`` engine plugin.

The plugin (C, ``huauv_mj/physics/native/hydro_*.c``) adds buoyancy, drag by medium, added mass,
currents, waves and rotor media to the bodies that opt in. A model declares it in MJCF::

    <extension>
      <plugin plugin="huauv.fluid">
        <instance name="hull"><config key="immersion" value="geometric"/></instance>
      </plugin>
    </extension>
    ...
    <body name="hull"><freejoint/><plugin instance="hull"/> ... </body>

or on a :class:`mujoco.MjSpec`, without editing its file::

    from huauv_mj.physics import hydro
    import mujoco

    hydro.load_plugin()
    spec = mujoco.MjSpec.from_file("any_model.xml")
    hydro.attach(spec, "box", immersion="geometric")   # water at z = 0, documented defaults
    model = hydro.compile_spec(spec)  # spec.compile(), a bad attribute's message once

Every attribute, its units and default, and every force's equation are in the plugin's
README (``huauv_mj/physics/native/README.md``). The plugin must be loaded
(:func:`load_plugin`) before a model that declares it is parsed. The outputs of the last
step are read per body with :class:`Readout`.
"""

from __future__ import annotations

import ctypes
from collections.abc import Iterable
from typing import Any

import mujoco
import numpy as np

from huauv_mj.core.errors import ParameterError
from huauv_mj.physics import mesh_hull, weld
from huauv_mj.physics.geom_selection import class_geoms
from huauv_mj.physics.plugin_lib import PLUGIN, attributes, layout, load_plugin
from huauv_mj.physics.plugin_lib import instance_config_of as _instance_config
from huauv_mj.physics.plugin_lib import lib as _lib
from huauv_mj.physics.readout import BodyOutputs, Readout

__all__ = [
    "PLUGIN",
    "BodyOutputs",
    "add_hulls",
    "Readout",
    "attach",
    "attributes",
    "coefficients",
    "compile_spec",
    "added_mass_matrix",
    "config_value",
    "detach",
    "layout",
    "instance_config",
    "load_plugin",
    "prepare",
    "surface",
]


def config_value(key: str, value: Any) -> str:
    """One attribute value as MJCF text: numbers exactly (repr), sequences space-separated."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool) or value is None:
        raise ParameterError(f"attribute {key!r} takes numbers or text, got {value!r}")
    if isinstance(value, int | float | np.floating | np.integer):
        return repr(float(value))
    if isinstance(value, Iterable):
        return " ".join(config_value(key, v) for v in value)
    raise ParameterError(f"attribute {key!r} takes numbers or text, got {value!r}")


def _bodies(spec: mujoco.MjSpec, body: str, subtree: bool) -> list[Any]:
    root = spec.body(body)
    if root is None:
        raise ParameterError(f"the spec has no body named {body!r}")
    out, todo = [], [root]
    while todo:
        b = todo.pop(0)
        out.append(b)
        if subtree:
            todo.extend(b.bodies)
    return out


def attach(
    spec: mujoco.MjSpec, body: str, *, subtree: bool = False, name: str | None = None, **config: Any
) -> Any:
    """Put ``body`` (and with ``subtree``, every body below it) in the water.

    ``config`` takes the plugin's attributes (numbers, sequences or text); anything left out
    keeps its documented default (water at z = 0, geometric immersion of the collision
    geoms). ``geoms`` also takes ``class:NAME``, the geoms of a default class
    (:func:`class_geoms`); ``open_meshes="hull"`` computes the convex hull of each open mesh
    MuJoCo made none for (:func:`add_hulls`). All bodies share one instance, named
    ``name`` (default: the body's name); each moving body gets its own immersion, drag and
    added mass from its own geoms and its welded descendants' (a body welded to the world
    cannot move and is left out, with a warning).
    Returns the spec's plugin instance. Raises :class:`ParameterError` (a ValueError) naming
    the body and the attribute for an unknown key; a bad value fails ``spec.compile()`` the
    same way.
    """
    load_plugin()
    known = attributes()
    for key in config:
        if key not in known:
            raise ParameterError(
                f"{PLUGIN}: body {body!r}, attribute {key!r}: unknown (known: {', '.join(known)})"
            )
    targets = weld.moving(_bodies(spec, body, subtree), body)
    if isinstance(config.get("geoms"), str):
        config["geoms"] = class_geoms(spec, targets, config["geoms"])
    for b in targets:
        if b.plugin is not None and b.plugin.active and b.plugin.name:
            raise ParameterError(f"body {b.name!r} already has plugin instance {b.plugin.name!r}")
    if config.get("open_meshes") == "hull":
        add_hulls(spec)
    taken = {p.name for p in spec.plugins}
    name = name or body
    if name in taken:
        name = next(f"{body}:{i}" for i in range(1, len(taken) + 2) if f"{body}:{i}" not in taken)
    spec.activate_plugin(PLUGIN)
    plugin = spec.add_plugin(name=name, plugin_name=PLUGIN, active=True)
    plugin.config = {k: config_value(k, v) for k, v in config.items()}
    for b in targets:
        b.plugin = plugin
    return plugin


def compile_spec(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """``spec.compile()``, with its error's lines each once: MuJoCo's compiler appends the
    warning a plugin's ``init`` fails with to its error twice (``mjCModel::Compile``), and a
    bad attribute of ``huauv.fluid`` is such a warning. Raises the same ValueError."""
    try:
        return spec.compile()
    except ValueError as exc:
        lines = str(exc).split("\n")
        once = list(dict.fromkeys(lines))
        if once == lines:
            raise
        raise ValueError("\n".join(once)) from None


def add_hulls(spec: mujoco.MjSpec) -> list[str]:
    """Give every open mesh of ``spec`` that MuJoCo makes no hull for the project's convex
    hull (:mod:`~huauv_mj.physics.mesh_hull`), for ``open_meshes="hull"``; for a model that
    declares the plugin in its MJCF, call it on the spec before compiling. Returns the
    meshes given one."""
    probe = spec.copy()
    detach(probe)
    try:
        model = compile_spec(probe)
    except ValueError as exc:
        raise ParameterError(f"the model does not compile: {exc}") from exc
    return mesh_hull.add_hulls(spec, model)


def prepare(spec: mujoco.MjSpec) -> mujoco.MjSpec:
    """Make a spec whose MJCF declares ``huauv.fluid`` ready to compile: each instance's
    ``geoms="class:NAME"`` becomes the names of its bodies' geoms of that class (the
    compiled model keeps no classes), and with ``open_meshes="hull"`` its open meshes get
    their convex hulls (:func:`add_hulls`). Returns ``spec``, changed in place."""
    hulls = False
    for p in spec.plugins:
        if p.plugin_name != PLUGIN:
            continue
        config = dict(p.config)
        if config.get("geoms", "").startswith("class:"):
            bodies = [b for b in spec.bodies if b.plugin is not None and b.plugin.name == p.name]
            bodies += [w for b in bodies for w in weld.welded_below(b)]
            config["geoms"] = class_geoms(spec, bodies, config["geoms"])
            p.config = config
        hulls |= config.get("open_meshes") == "hull"
    if hulls:
        add_hulls(spec)
    return spec


def detach(spec: mujoco.MjSpec) -> int:
    """Take every ``huauv.fluid`` instance out of ``spec``; returns how many bodies had one."""
    ours = {p.name for p in spec.plugins if p.plugin_name == PLUGIN}
    count = 0
    for b in spec.bodies:
        if b.plugin is not None and b.plugin.name in ours:
            b.plugin.active = False
            b.plugin.name = ""
            count += 1
    for p in [p for p in spec.plugins if p.plugin_name == PLUGIN]:
        spec.delete(p)
    return count


def coefficients(model: mujoco.MjModel, data: mujoco.MjData, body: str) -> dict[str, Any]:
    """The coefficients ``body`` is simulated with, its defaults filled in from its geoms:
    ``volume`` [m^3], ``centre_of_buoyancy`` (blend) or the volume's centroid (geometric) in
    the inertial frame [m], ``drag_water``/``drag_air`` [m^2], ``angular_drag_water``/
    ``angular_drag_air`` [m^5], ``added_mass`` [kg] and ``added_inertia`` [kg m^2] (in water,
    the diagonal of :func:`added_mass_matrix`), and whether the drag and the added mass work
    geom by geom (``geom_drag``, ``geom_added_mass``: geometric immersion without the
    explicit attributes) or with these per-axis numbers."""
    v = _body_numbers("huauv_hydro_coefficients", model, data, body, 24)
    return {
        "volume": v[0],
        "centre_of_buoyancy": tuple(v[1:4]),
        "drag_water": tuple(v[4:7]),
        "drag_air": tuple(v[7:10]),
        "angular_drag_water": tuple(v[10:13]),
        "angular_drag_air": tuple(v[13:16]),
        "added_mass": tuple(v[16:19]),
        "added_inertia": tuple(v[19:22]),
        "geom_drag": bool(v[22]),
        "geom_added_mass": bool(v[23]),
    }


def added_mass_matrix(model: mujoco.MjModel, data: mujoco.MjData, body: str) -> np.ndarray:
    """``body``'s 6 x 6 added-mass matrix [kg, kg m, kg m^2] as the last step used it: in its
    inertial frame, for its twist ``[v, omega]`` at the CoM, blended by the immersion then
    found (geom by geom in geometric immersion; see the plugin's README). The fluid's kinetic
    energy is ``0.5 * nu @ M_A @ nu``."""
    return np.array(_body_numbers("huauv_hydro_added_matrix", model, data, body, 36)).reshape(6, 6)


def _body_numbers(
    name: str, model: mujoco.MjModel, data: mujoco.MjData, body: str | int, n: int
) -> list[float]:
    """The ``n`` numbers the library's ``name(data, instance, body, out)`` gives for ``body``."""
    fn = getattr(_lib(), name)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.POINTER(ctypes.c_double)]
    b, instance = weld.row(model, int(model.body(body).id))
    out = (ctypes.c_double * n)()
    if instance < 0 or fn(data._address, instance, b, out) != 0:
        raise ParameterError(f"body {body!r} is not in the fluid")
    return list(out)


def _instance(model: mujoco.MjModel, body: str) -> int:
    instance = weld.row(model, int(model.body(body).id))[1]
    if instance < 0:
        raise ParameterError(f"body {body!r} is not in the fluid")
    return instance


def instance_config(model: mujoco.MjModel, body: str) -> dict[str, str]:
    """The attributes of the fluid instance ``body`` is in, as declared (unset ones absent)."""
    return _instance_config(model, _instance(model, body))


def surface(
    model: mujoco.MjModel, data: mujoco.MjData, body: str, xy: np.ndarray, t: float
) -> tuple[np.ndarray, np.ndarray]:
    """The water's height eta [m] and its slope (d eta/dx, d eta/dy) at the points ``xy``
    (shape (..., 2), world frame) at time ``t``, as the fluid instance of ``body`` computes
    them for its physics (the still level plus its waves): the plugin's own function."""
    fn = _lib().huauv_hydro_surface
    if fn.argtypes is None:  # once: renderers call this every frame
        fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_void_p]
        fn.argtypes += [ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p]
    points = np.ascontiguousarray(xy, dtype=np.float64)
    if points.shape[-1:] != (2,):
        raise ParameterError(f"xy must have shape (..., 2), got {points.shape}")
    eta = np.empty(points.shape[:-1])
    grad = np.empty(points.shape)
    args = (points.ctypes.data, float(t), eta.ctypes.data, grad.ctypes.data)
    if fn(data._address, _instance(model, body), points.size // 2, *args) != 0:
        raise ParameterError(f"body {body!r} is not in the fluid")
    return eta, grad
