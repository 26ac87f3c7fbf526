"""Loading the MJCF scene and making it agree with a :class:`VehicleParams`."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco

from huauv_mj import callbacks
from huauv_mj.fluid import ROTOR_ACTUATORS, VEHICLE_BODY
from huauv_mj.params import ParameterError, VehicleParams

__all__ = ["MODELS_DIR", "SCENE_XML", "VEHICLE_XML", "apply_params", "load_model"]

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
SCENE_XML = MODELS_DIR / "scene.xml"
VEHICLE_XML = MODELS_DIR / "huauv.xml"


def load_model(
    path: str | Path | None = None, params: VehicleParams | None = None
) -> mujoco.MjModel:
    """Compile the scene (default ``models/scene.xml``).

    With ``params``, the model's mass, inertia, rotor geometry, ranges, yaw ratios, timestep
    and gravity are overwritten from them (see :func:`apply_params`); without, the MJCF's own
    numbers stand.
    """
    path = Path(path) if path is not None else SCENE_XML
    if not path.is_file():
        raise FileNotFoundError(f"model file not found: {path}")
    with callbacks.suspended():  # compiling with a Python callback installed fails
        if params is not None and any(params.rotor_lags()):
            model = _compile_with_lag(path, params)
        else:
            model = mujoco.MjModel.from_xml_path(str(path))
        if params is not None:
            apply_params(model, params)
    return model


def _compile_with_lag(path: Path, params: VehicleParams) -> mujoco.MjModel:
    """Rotors with a lag become first-order filters (an activation state each): a change of
    the model's structure, so it is made in the spec, before compiling."""
    spec = mujoco.MjSpec.from_file(str(path))
    for name, tau in zip(ROTOR_ACTUATORS, params.rotor_lags()):
        if tau > 0:
            actuator = spec.actuator(name)
            actuator.dyntype = mujoco.mjtDyn.mjDYN_FILTER
            actuator.dynprm[0] = tau
    return spec.compile()


def apply_params(model: mujoco.MjModel, params: VehicleParams) -> None:
    """Write ``params`` into a compiled model in place."""
    try:
        body = model.body(VEHICLE_BODY)
    except KeyError as exc:
        raise ParameterError(f"model has no body named {VEHICLE_BODY!r}") from exc
    body.mass[0] = params.mass
    body.inertia[:] = params.inertia
    model.opt.timestep = params.timestep
    model.opt.gravity[:] = (0.0, 0.0, -params.gravity)
    model.site("cob").pos[:] = (0.0, 0.0, params.cob_offset)
    positions = params.rotor_positions()
    ranges = params.thrust_ranges()
    yaw = params.yaw_ratios()
    for i, name in enumerate(ROTOR_ACTUATORS):
        actuator = model.actuator(name)
        model.site(name).pos[:] = positions[i]
        actuator.ctrlrange[:] = ranges[i]
        actuator.gear[:] = (0.0, 0.0, 1.0, 0.0, 0.0, yaw[i])
        actuator.gainprm[0] = params.rotor_gain[i]  # a weakened rotor delivers k u
    if not math.isclose(float(model.opt.timestep), params.timestep):
        raise ParameterError(f"timestep could not be set to {params.timestep}")
    mujoco.mj_setConst(model, mujoco.MjData(model))
