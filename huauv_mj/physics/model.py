"""Loading the MJCF scene and making it agree with a :class:`VehicleParams`.

The vehicle's fluid is the ``huauv.fluid`` engine plugin, declared in
``models/octorotor/octorotor.xml``;
:func:`fluid_config` is the one place where the paper's numbers (``VehicleParams``) become
the plugin's attributes, and :func:`load_model` writes them into the spec before compiling.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import VehicleParams
from huauv_mj.core.vehicles import VEHICLES, info
from huauv_mj.physics import dispatch, fluid_body, hydro

__all__ = [
    "SCENE_XML",
    "VEHICLE_XML",
    "apply_params",
    "fluid_config",
    "load_model",
]

SCENE_XML = VEHICLES["octorotor"].scene
VEHICLE_XML = VEHICLES["octorotor"].vehicle


def fluid_config(params: VehicleParams) -> dict[str, str]:
    """The vehicle's ``huauv.fluid`` attributes for ``params`` (and ``params.water``).

    Blend immersion is the paper's model, term for term as :mod:`huauv_mj.physics.python_fluid`:
    eq. 5 at the CoM, Table 1's volume, drag and centre of buoyancy, the rotors' media and
    gyroscopic effect, and the matched uncertainty. Geometric immersion keeps the rotors and the
    uncertainty and immerses the vehicle's fluid geoms (:mod:`huauv_mj.physics.fluid_body`:
    the same volume and centre of buoyancy when submerged), with the vehicle's drag per body
    axis (``water.drag`` "vehicle") or C_d = 1 on the geoms' projected areas, geom by geom
    ("geoms"), their added mass, the heave radiation damping and the waves' inertia force.
    """
    p, t, w = params, params.terms, params.water
    terms = [
        name
        for name, on in (
            ("buoyancy", t.buoyancy),
            ("linear_drag", t.linear_drag),
            ("angular_drag", t.angular_drag),
            ("added_mass", w.immersion == "geometric"),
            ("radiation", w.immersion == "geometric"),
            ("gyroscopic", t.gyroscopic),
            ("medium", t.medium),
            ("disturbance", t.uncertainty),
        )
        if on
    ]
    config = {
        "immersion": w.immersion,
        "terms": " ".join(terms) or "none",
        "rho_air": p.rho_air,
        "rho_water": p.rho_water,
        "disturbance": (
            p.uncertainty_bias,
            p.uncertainty_amplitude,
            p.uncertainty_frequency,
            p.uncertainty_scale,
            p.uncertainty_phase,
        ),
        "rotors": " ".join(info(p).rotors),
        "rotor_air": [air for air, _ in p.rotor_media()],
        "rotor_water": [water for _, water in p.rotor_media()],
        "rotor_blend": p.rotor_blend,
        "current": w.current,
        "current_shear": w.current_shear,
        "wind": w.wind,
        "waves": [
            x for wave in w.waves for x in (wave.amplitude, wave.period, wave.heading, wave.phase)
        ],
    }
    if p.layout == "octorotor":  # the quadrotor's propeller gyroscopic torque is left out
        n = p.n_rotors // 2
        config["rotor_inertia"] = (p.rotor_inertia_air,) * n + (p.rotor_inertia_water,) * n
        config["rotor_thrust_coef"] = (p.b_air,) * n + (p.b_water,) * n
    if w.immersion == "blend":
        config.update(
            volume=p.volume,
            cob=(0.0, 0.0, p.cob_offset),
            blend_width=p.r_c,
            drag_water=p.drag_linear,
            drag_air=p.drag_linear,
            angular_drag_water=p.drag_angular,
            angular_drag_air=p.drag_angular,
        )
    if w.immersion == "geometric":
        config["geoms"] = fluid_body.selector()
        if w.drag == "vehicle":
            config.update(
                drag_water=p.drag_linear,
                drag_air=p.drag_linear,
                angular_drag_water=p.drag_angular,
                angular_drag_air=p.drag_angular,
            )
        if w.wave_inertia != 1.0:
            config["wave_inertia"] = w.wave_inertia
    if not config["waves"]:
        del config["waves"]
    fx = w.rotor_effects
    if fx.on:
        config["rotor_effects"] = " ".join(fx.effects)
        if fx.radius is not None:
            if len(fx.radius) not in (1, p.n_rotors):
                raise ParameterError(
                    f"rotor radius needs 1 or {p.n_rotors} values, got {len(fx.radius)}"
                )
            config["rotor_radius"] = fx.radius
        if "near_water" in fx.effects:
            config["near_water"] = fx.near_water
        if "ventilation" in fx.effects:
            config["ventilation"] = fx.ventilation
    return {k: hydro.config_value(k, v) for k, v in config.items()}


def load_model(
    path: str | Path | None = None,
    params: VehicleParams | None = None,
    plugin: bool = True,
    textures: bool = True,
    userdata: int = 0,
    fluid: dict | None = None,
) -> mujoco.MjModel:
    """Compile the scene (default: the vehicle's, ``models/octorotor/scene.xml`` for the octorotor).

    With ``params``, the model's mass, inertia, rotor geometry, ranges, yaw ratios, timestep,
    gravity and fluid attributes are overwritten from them (see :func:`apply_params` and
    :func:`fluid_config`); without, the MJCF's own numbers stand. ``plugin=False`` takes
    the plugin out, for the Python fluid (:func:`huauv_mj.physics.python_fluid.install`).
    ``textures=False`` leaves the textures out (materials keep their colours): the same
    physics, compiled in well under a millisecond instead of about 17 ms, and 24 kB instead
    of 5 MB, for headless batches. ``userdata``: that many more ``userdata`` slots in
    MjData (zero at reset; MuJoCo's physics never reads them). ``fluid``: plugin attributes
    set over those of ``params`` (an empty string unsets one), for a variant of the fluid
    (``huauv bench --profile surface`` switches its terms one by one).
    """
    if not isinstance(plugin, bool):
        raise ParameterError(f"plugin must be True or False, got {plugin!r}")
    if isinstance(userdata, bool) or not isinstance(userdata, int) or userdata < 0:
        raise ParameterError(f"userdata must be a whole number of slots >= 0, got {userdata!r}")
    if path is None:
        path = info(params).scene if params is not None else SCENE_XML
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"model file not found: {path}")
    hydro.load_plugin()
    with dispatch.suspended():  # compiling with a Python callback installed fails
        spec = mujoco.MjSpec.from_file(str(path))
        if params is not None:
            _spec_params(spec, params)
        if fluid:
            body = spec.body(info(params).body)
            instance = next(p for p in spec.plugins if p.name == body.plugin.name)
            instance.config = dict(instance.config) | {
                k: hydro.config_value(k, v) for k, v in fluid.items()
            }
        if not plugin:
            hydro.detach(spec)
        spec.nuserdata += int(userdata)
        if not textures:
            for texture in list(spec.textures):
                spec.delete(texture)
            for material in spec.materials:
                material.textures = [""] * len(material.textures)
        model = hydro.compile_spec(spec)
        if params is not None:
            apply_params(model, params)
    return model


def _spec_params(spec: mujoco.MjSpec, params: VehicleParams) -> None:
    """What must be set before compiling: the fluid's attributes and, for rotors with a lag,
    first-order filter dynamics (an activation state each: a change of structure)."""
    vehicle = info(params)
    body = spec.body(vehicle.body)
    if body is None or body.plugin is None or not body.plugin.name:
        raise ParameterError(f"body {vehicle.body!r} does not declare a {hydro.PLUGIN} instance")
    instance = next(p for p in spec.plugins if p.name == body.plugin.name)
    instance.config = fluid_config(params)
    if params.water.immersion == "geometric":  # the fluid geoms: this vehicle's V and d_e
        fluid_body.apply(spec, vehicle.body, params.volume, params.cob_offset)
    for name, tau in zip(vehicle.rotors, params.rotor_lags()):
        if tau > 0:
            actuator = spec.actuator(name)
            actuator.dyntype = mujoco.mjtDyn.mjDYN_FILTER
            actuator.dynprm[0] = tau


def apply_params(model: mujoco.MjModel, params: VehicleParams) -> None:
    """Write ``params`` into a compiled model in place."""
    vehicle = info(params)
    try:
        body = model.body(vehicle.body)
    except KeyError as exc:
        raise ParameterError(f"model has no body named {vehicle.body!r}") from exc
    body.mass[0] = params.mass
    body.inertia[:] = params.inertia
    model.opt.timestep = params.timestep
    model.opt.gravity[:] = (0.0, 0.0, -params.gravity)
    if params.layout == "octorotor":
        model.site("cob").pos[:] = (0.0, 0.0, params.cob_offset)
    positions = params.rotor_positions()
    ranges = params.thrust_ranges()
    yaw = params.yaw_ratios()
    for i, name in enumerate(vehicle.rotors):
        actuator = model.actuator(name)
        model.site(name).pos[:] = positions[i]
        actuator.ctrlrange[:] = ranges[i]
        actuator.gear[:] = (0.0, 0.0, 1.0, 0.0, 0.0, yaw[i])
        actuator.gainprm[0] = params.rotor_gain[i]  # a weakened rotor delivers k u
    if not math.isclose(float(model.opt.timestep), params.timestep):
        raise ParameterError(f"timestep could not be set to {params.timestep}")
    mujoco.mj_setConst(model, mujoco.MjData(model))
