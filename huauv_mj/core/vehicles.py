"""The vehicles: which model file, body, joint and rotor actuators each layout has, and the
second vehicle's parameters.

* ``octorotor``: the paper's two-layer vehicle, ``models/octorotor/octorotor.xml`` (Table 1: the
  defaults of :class:`~huauv_mj.core.params.VehicleParams`);
* ``quadrotor``: ``models/quadrotor/``, a quadrotor whose four propellers work in air and in
  water with a thrust coefficient per medium (its model card, ``models/quadrotor/README.md``,
  gives every number below with its source).

Standard library only: the controllers' nominal model may use it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.files import data_dir
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.water import Water

__all__ = ["QUADROTOR", "VEHICLES", "VehicleInfo", "info", "params_for"]

MODELS_DIR = data_dir("models")  # one folder per vehicle, and common/ for the ocean


@dataclass(frozen=True)
class VehicleInfo:
    scene: Path  # the scene to load
    vehicle: Path  # the vehicle's own MJCF
    body: str  # the free body
    joint: str  # its free joint
    rotors: tuple[str, ...]  # rotor actuators, in the order of VehicleParams' rotor methods


VEHICLES = {
    "octorotor": VehicleInfo(
        MODELS_DIR / "octorotor" / "scene.xml",
        MODELS_DIR / "octorotor" / "octorotor.xml",
        "huauv",
        "root",
        ("rotor1", "rotor2", "rotor3", "rotor4", "screw5", "screw6", "screw7", "screw8"),
    ),
    "quadrotor": VehicleInfo(
        MODELS_DIR / "quadrotor" / "scene.xml",
        MODELS_DIR / "quadrotor" / "quadrotor.xml",
        "quadrotor",
        "root",
        ("prop1", "prop2", "prop3", "prop4"),
    ),
}

# The quadrotor (models/quadrotor/README.md derives each number). Its propellers are the
# paper's: one propeller with the paper's aerial coefficients in air and its screw's in
# water; its hull is sized so that it sinks slowly, as the paper's vehicle does.
QUADROTOR = VehicleParams(
    layout="quadrotor",
    mass=1.2,
    arm_length=0.2 * 2**0.5,  # rotors at (+-0.2, +-0.2)
    layer_height=0.05,  # propeller discs 5 cm above the CoM
    volume=1.12469710044e-3,  # the collision geoms' volume (models/quadrotor/README.md)
    inertia=(0.01387505, 0.01387505, 0.02627058),  # the mass budget's, about its CoM
    cob_offset=0.00289607153958,  # the geoms' centroid above the CoM
    drag_linear=(0.024626, 0.024626, 0.027005),  # C_d A of the collision geoms, C_d = 1
    drag_angular=(4.929e-4, 4.929e-4, 1.807e-4),  # the plugin's strip estimate for them
    rotor_gain=(1.0,) * 4,
    water=Water(immersion="geometric"),
)


def info(params: VehicleParams) -> VehicleInfo:
    """The model file, body, joint and rotor names for ``params.layout``."""
    return VEHICLES[params.layout]


def params_for(name: str) -> VehicleParams:
    """The nominal parameters of vehicle ``name`` ("octorotor" or "quadrotor")."""
    if name == "octorotor":
        return VehicleParams()
    if name == "quadrotor":
        return QUADROTOR
    raise ParameterError(f"unknown vehicle {name!r}; known: {', '.join(VEHICLES)}")
