"""The ``huauv.fluid`` plugin's outputs of the last step, read by name from a model's
``plugin_state``: a row per moving body (its welded descendants read its row) and per rotor,
as the library's own layout (:func:`huauv_mj.physics.hydro.layout`) places them."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import mujoco

from huauv_mj.core.errors import ParameterError
from huauv_mj.physics import weld
from huauv_mj.physics.plugin_lib import instance_config_of, layout, lib

__all__ = ["BodyOutputs", "Readout"]


@dataclass(frozen=True)
class BodyOutputs:
    """A body's fluid outputs for the last step (world frame, SI units)."""

    density: float  # mean density around the body [kg/m^3]
    fraction: float  # submerged fraction
    volume: float  # submerged volume [m^3]
    buoyancy_centre: tuple[float, float, float]  # centroid of the submerged volume [m]
    disturbance: float  # the matched disturbance Lambda(t)
    surface: float  # water height above the body's CoM [m]
    fraction_rate: float  # the submerged fraction's rate [1/s] (bodies with added mass)


class Readout:
    """Named readers of the plugin's outputs in a model's ``plugin_state``.

    ``index(body, field)`` and ``rotor_index(actuator, field)`` give absolute indices into
    ``data.plugin_state`` (for compiled readers); :meth:`body` and :meth:`rotor` read them.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        lib_ = lib()
        lib_.huauv_hydro_slot.restype = ctypes.c_int
        slot, lay = lib_.huauv_hydro_slot(), layout()
        self.layout = lay
        self._body: dict[int, int] = {}
        self._rotor: dict[int, int] = {}
        self._names: dict[str, int] = {}
        self._welded: dict[int, int] = {}
        for inst in range(model.nplugin):
            if int(model.plugin[inst]) != slot:
                continue
            adr = int(model.plugin_stateadr[inst])
            bodies = weld.rows(model, inst)
            for k, b in enumerate(bodies):
                self._body[b] = adr + k * lay["body_width"]
            for b in range(1, model.nbody):  # a welded body reads its moving body's row
                if int(model.body_weldid[b]) in bodies:
                    self._welded[b] = int(model.body_weldid[b])
                    if model.body(b).name:
                        self._names[model.body(b).name] = int(model.body_weldid[b])
            rotors = (int(model.plugin_statenum[inst]) - len(bodies) * lay["body_width"]) // lay[
                "rotor_width"
            ]
            start = adr + len(bodies) * lay["body_width"]
            config = instance_config_of(model, inst)
            for k, act in enumerate(config.get("rotors", "").replace(",", " ").split()[:rotors]):
                self._rotor[int(model.actuator(act).id)] = start + k * lay["rotor_width"]

    def bodies(self) -> list[int]:
        """Ids of the bodies in the fluid."""
        return sorted(self._body)

    def index(self, body: int | str, field: str) -> int:
        b = self._welded.get(body, body) if isinstance(body, int) else self._id(body)
        if b not in self._body:
            raise ParameterError(f"body {body!r} is not in the fluid")
        return self._body[b] + self.layout[field]

    def rotor_index(self, actuator: int, field: str) -> int:
        if actuator not in self._rotor:
            raise ParameterError(f"actuator {actuator} is not a rotor of the fluid")
        return self._rotor[actuator] + self.layout[field]

    def body(self, data: mujoco.MjData, body: int | str) -> BodyOutputs:
        s = data.plugin_state
        i = self.index(body, "density") - self.layout["density"]
        cb = self.layout["buoyancy_centre"]
        lay = self.layout
        return BodyOutputs(
            float(s[i + lay["density"]]),
            float(s[i + lay["fraction"]]),
            float(s[i + lay["volume"]]),
            (float(s[i + cb]), float(s[i + cb + 1]), float(s[i + cb + 2])),
            float(s[i + lay["disturbance"]]),
            float(s[i + lay["surface"]]),
            float(s[i + lay["fraction_rate"]]),
        )

    def rotor(self, data: mujoco.MjData, actuator: int) -> tuple[float, float]:
        """(effectiveness, delivered force) of one rotor in the last step."""
        s = data.plugin_state
        return (
            float(s[self.rotor_index(actuator, "effectiveness")]),
            float(s[self.rotor_index(actuator, "thrust")]),
        )

    def rotor_surface(self, data: mujoco.MjData, actuator: int) -> tuple[float, float, bool]:
        """(height of its disc's centre above the local surface [m], the part of its disc in
        air, whether it ventilates) of one rotor in the last step (README: "Rotors at the
        surface"; in waves, a disc beyond the reach of the effects, or of the medium blend
        where they are off, reports its height above the surface at its body's CoM)."""
        s = data.plugin_state
        return (
            float(s[self.rotor_index(actuator, "height")]),
            float(s[self.rotor_index(actuator, "air")]),
            bool(s[self.rotor_index(actuator, "ventilated")]),
        )

    def _id(self, name: str) -> int:
        if name not in self._names:
            raise ParameterError(f"body {name!r} is not in the fluid")
        return self._names[name]
