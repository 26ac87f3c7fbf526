"""The library that registers ``huauv.fluid``: loading it, and its own records of the
plugin (its attributes, where its outputs sit) and of an instance's declared attributes."""

from __future__ import annotations

import ctypes

import mujoco

from huauv_mj.physics import native

__all__ = ["PLUGIN", "attributes", "instance_config_of", "layout", "lib", "load_plugin"]

PLUGIN = "huauv.fluid"
_LOADED = {"done": False}


def load_plugin() -> str:
    """Load (building first, if needed) the library that registers ``huauv.fluid``.

    Idempotent; returns the plugin's name. Raises :class:`huauv_mj.physics.native.BuildError`
    (an OSError) with instructions where the library cannot be built.
    """
    if not _LOADED["done"]:
        path = native.library_path()
        native.library()  # registers the plugin (its constructor runs on load)
        mujoco.mj_loadPluginLibrary(str(path))  # the same library: MuJoCo's own record of it
        _LOADED["done"] = True
    return PLUGIN


def lib() -> ctypes.CDLL:
    """The loaded library, for its exported functions."""
    load_plugin()
    return native.library()


def attributes() -> tuple[str, ...]:
    """The plugin's configuration attributes, from the library itself."""
    lib_ = lib()
    lib_.huauv_hydro_attribute.restype = ctypes.c_char_p
    names, i = [], 0
    while (name := lib_.huauv_hydro_attribute(i)) is not None:
        names.append(name.decode())
        i += 1
    return tuple(names)


def layout() -> dict[str, int]:
    """Where each output sits in a body's or a rotor's row of ``plugin_state``."""
    lib_ = lib()
    lib_.huauv_hydro_layout.restype = ctypes.c_char_p
    lib_.huauv_hydro_layout.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_int)]
    out, i, value = {}, 0, ctypes.c_int()
    while (name := lib_.huauv_hydro_layout(i, ctypes.byref(value))) is not None:
        out[name.decode()] = value.value
        i += 1
    return out


def instance_config_of(model: mujoco.MjModel, inst: int) -> dict[str, str]:
    """An instance's attributes as MuJoCo stores them (NUL-separated, in declaration order)."""
    start = int(model.plugin_attradr[inst])
    end = int(model.plugin_attradr[inst + 1]) if inst + 1 < model.nplugin else model.npluginattr
    text = bytes(model.plugin_attr[start:end]).decode(errors="replace")
    values = text.split("\0")
    return {k: v for k, v in zip(attributes(), values) if v}
