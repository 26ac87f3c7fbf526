"""The huauv domain: hover, figure 8, dive, takeoff, cross-media and crossing-in-waves tasks
for dm_control.

The model is ``models/octorotor/scene.xml`` with :class:`~huauv_mj.core.params.VehicleParams`
applied; it carries its fluid (the ``huauv.fluid`` engine plugin), so copies and reloads of
the physics keep it and no callback is installed: the agent writes ``ctrl`` through the
action, between steps.

Actions are eight rotor commands in [-1, 1], mapped linearly onto each rotor's thrust range
(its ``ctrlrange``: ``VehicleParams.thrust_max_air`` for the aerial rotors, which only push,
and +-``thrust_max_water`` for the screws). The control timestep is 0.01 s (ten 1 ms physics
steps).

Reward, in [0, 1]: ``tolerance(|p - p*|, bounds=(0, 0.05), margin=0.5, gaussian)`` (1 within
5 cm of the target, 0.56 at 0.3 m, 0.1 at 0.55 m), times ``(3 + cos(tilt)) / 4`` so that an
upright vehicle earns up to a quarter more than one on its side.
"""

from __future__ import annotations

import collections
import math

import numpy as np
from dm_control import mujoco
from dm_control.mujoco.wrapper import core
from dm_control.rl import control
from dm_control.suite import base
from dm_control.utils import containers
from dm_env import specs
from mujoco import mju_euler2Quat

from huauv_mj.core.params import VehicleParams
from huauv_mj.experiments import scenarios, seas
from huauv_mj.physics import python_fluid
from huauv_mj.physics.model import load_model
from huauv_mj.suite import actions
from huauv_mj.suite.signals import (
    ARENA,
    FIELD_MEANINGS,
    OBSERVATION,
    SURFACE_FIELD,
    TARGET_BOUND,
    TARGET_MARGIN,
    distance,
    observation,
    reward,
    soft_immersion,
    terminal,
    to_body,
)

__all__ = ["ARENA", "FIELD_MEANINGS", "OBSERVATION", "SUITE", "SURFACE_FIELD", "TARGET_BOUND",
           "TARGET_MARGIN", "Physics", "distance", "fields_of", "make", "observation", "reward",
           "soft_immersion", "terminal", "to_body"]  # fmt: skip

CONTROL_TIMESTEP = 0.01  # s: ten physics steps
TIME_LIMITS = {  # s
    "hover_air": 10.0,
    "hover_water": 10.0,
    "figure8": 40.0,  # one lap
    "dive": 15.0,
    "takeoff": 15.0,
    "cross_media": 15.0,
    "cross_waves": 15.0,
}
# cross_waves: a takeoff in a seeded long-crested Pierson-Moskowitz sea of this significant
# height [m] (huauv_mj.experiments.seas: its peak period, 64 components), the octorotor
# immersed by its fluid geoms (Table 1's V, d_e and drag submerged), every rotor surface effect
# on
CROSS_WAVES_HS = 0.3
START_SPREAD = 0.5  # m: random start offset around a hover target
START_TILT = math.radians(10.0)  # random initial roll and pitch, each up to this
ALTITUDE = 2.0  # m: the air side; -ALTITUDE is the water side
SUITE = containers.TaggedTasks()


class Physics(mujoco.Physics):
    """The vehicle scene (its fluid is the model's engine plugin); named readers only."""

    params: VehicleParams = VehicleParams()
    _thrust_range: tuple[np.ndarray, np.ndarray] | None = None
    _surface_index: int | None = None

    @classmethod
    def from_params(cls, params: VehicleParams | None = None) -> Physics:
        params = params or VehicleParams()
        physics = cls.from_model(core.MjModel(load_model(params=params)))
        physics.params = params
        return physics

    # --- named readers -------------------------------------------------------------------
    def position(self) -> np.ndarray:
        """World position of the centre of mass (z up, z = 0 the surface)."""
        return self.named.data.xipos["huauv"].copy()

    def altitude(self) -> float:
        return float(self.named.data.xipos["huauv", "z"])

    def velocity(self) -> np.ndarray:
        """World linear velocity of the centre of mass."""
        return self.named.data.qvel["root"][:3].copy()

    def angular_velocity(self) -> np.ndarray:
        """Body angular velocity."""
        return self.named.data.qvel["root"][3:].copy()

    def orientation(self) -> np.ndarray:
        """Body-to-world rotation matrix, flattened row-major."""
        return self.named.data.xmat["huauv"].copy()

    def quaternion(self) -> np.ndarray:
        return self.named.data.qpos["root"][3:].copy()

    def upright(self) -> float:
        """cos(tilt): the world-z component of the body z axis."""
        return float(self.named.data.xmat["huauv", "zz"])

    def immersion(self) -> float:
        """0 in air, 1 under water: eq. 5's blend s at the centre of mass."""
        p = self.params
        return (self.density() - p.rho_air) / (p.rho_water - p.rho_air)

    def density(self) -> float:
        return self.params.density(self.altitude())

    def soft_immersion(self) -> float:
        """:func:`soft_immersion` at the centre of mass."""
        return float(soft_immersion(self.altitude(), self.params.r_c))

    def surface_height(self) -> float:
        """The CoM's height above the local water surface, z - eta(x, y, t) [m]: the fluid
        plugin's reading at the last velocity stage (a step and a reset end with one), the
        same sensor as a simulation's ``State.surface``
        (:class:`~huauv_mj.physics.hydro.Readout`)."""
        return -float(self.data.plugin_state[self.surface_index()])

    def surface_index(self) -> int:
        """Where ``plugin_state`` holds the water's height above the CoM (read once)."""
        if self._surface_index is None:
            from huauv_mj.physics.hydro import Readout

            self._surface_index = Readout(self.model.ptr).index("huauv", "surface")
        return self._surface_index

    def thrust_range(self) -> tuple[np.ndarray, np.ndarray]:
        """Each rotor's (low, high) thrust [N]: the model's ctrlrange, read once (every step
        maps the action through it)."""
        if self._thrust_range is None:
            lo, hi = self.named.model.actuator_ctrlrange[
                list(python_fluid.ROTOR_ACTUATORS)
            ].T.copy()
            lo.flags.writeable = hi.flags.writeable = False
            self._thrust_range = (lo, hi)
        return self._thrust_range


class Reach(base.Task):
    """Reach and hold a target: the shared episode logic of every huauv task.

    Each episode draws a start height in ``start_z``, a target height in ``target_z`` and a
    target x, y in +-``target_xy``; the start x, y lie within +-0.5 m of the origin.
    """

    def __init__(
        self,
        start_z: tuple[float, float],
        target_z: tuple[float, float],
        target_xy: float = 1.0,
        random=None,
    ) -> None:
        self._start_z = start_z
        self._target_z = target_z
        self._target_xy = target_xy
        self._target = np.zeros(3)
        super().__init__(random=random)

    def reseed(self, seed: int) -> None:
        """Draw the following episodes from a fresh ``RandomState(seed)``."""
        self._random = np.random.RandomState(seed)

    action, residual_law = "rotors", "robust"  # the action space (huauv_mj.suite.actions)
    fields = OBSERVATION  # the observation's fields, in order
    _actuation: actions.Actuation | None = None

    def use_action(self, action: str = "rotors", residual_law: str = "robust") -> None:
        """Take actions of the space ``action`` (:mod:`huauv_mj.suite.actions`)."""
        actions.check_action(action, residual_law)
        self.action, self.residual_law, self._actuation = action, residual_law, None

    def action_spec(self, physics: Physics) -> specs.BoundedArray:
        size = actions.ACTIONS[self.action]
        return specs.BoundedArray((size,), np.float64, -1.0, 1.0, name=f"{self.action}_commands")

    def actuation(self, physics: Physics) -> actions.Actuation:
        if self._actuation is None:
            low, high = physics.thrust_range()
            self._actuation = actions.Actuation(self.action, physics.params, low, high, 1,
                                                self.residual_law)  # fmt: skip
        return self._actuation

    def before_step(self, action, physics: Physics) -> None:
        data = physics.named.data
        thrusts = self.actuation(physics).thrusts(
            0, action, data.qpos["root"], data.qvel["root"], physics.position(),
            self.target(physics), float(physics.data.time),
        )  # fmt: skip
        physics.set_control(thrusts)

    def target(self, physics: Physics) -> np.ndarray:
        return self._target

    def target_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The box every target of this task lies in (low, high): the task's own
        observation bounds for ``target``."""
        xy = self._target_xy
        return np.array([-xy, -xy, min(self._target_z)]), np.array([xy, xy, max(self._target_z)])

    def _draw(self) -> None:
        """This episode's start height range and target (overridden by cross_media)."""
        r = self.random
        self._target = np.array(
            [*r.uniform(-self._target_xy, self._target_xy, 2), r.uniform(*self._target_z)]
        )

    def _start(self, physics: Physics) -> None:
        r = self.random
        xy = r.uniform(-START_SPREAD, START_SPREAD, 2)
        z = r.uniform(*self._start_z)
        roll, pitch = r.uniform(-START_TILT, START_TILT, 2)
        yaw = r.uniform(-math.pi, math.pi)
        quat = np.zeros(4)  # Z-Y-X: yaw, then pitch, then roll, about the moving axes
        mju_euler2Quat(quat, np.array([yaw, pitch, roll]), "zyx")
        physics.named.data.qpos["root"] = (*xy, z, *quat)
        physics.named.data.qvel["root"] = 0.0
        physics.data.ctrl[:] = 0.0

    def initialize_episode(self, physics: Physics) -> None:
        self._draw()
        self._start(physics)
        self.actuation(physics).reset(0)
        super().initialize_episode(physics)

    def get_observation(self, physics: Physics) -> collections.OrderedDict:
        surface = physics.surface_height() if SURFACE_FIELD in self.fields else None
        return observation(self.target(physics), physics.position(), physics.velocity(),
                           physics.orientation(), physics.angular_velocity(),
                           physics.params.r_c, surface)  # fmt: skip

    def get_reward(self, physics: Physics) -> float:
        return float(reward(distance(self.target(physics), physics.position()), physics.upright()))


class Figure8(Reach):
    """Track the aerial lemniscate of :mod:`huauv_mj.experiments.scenarios` (the target moves).

    Each episode shifts the figure by a random offset: x, y within +-``target_xy`` and the
    altitude within ``target_z``; the vehicle starts near the figure's centre.
    """

    _offset = np.zeros(3)  # until the first episode draws one

    def target(self, physics: Physics) -> np.ndarray:
        return np.array(scenarios.figure8(physics.data.time).pos) + self._offset

    def _draw(self) -> None:
        super()._draw()
        self._offset = self._target - (0.0, 0.0, scenarios.FIGURE8_ALTITUDE)

    def target_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        low, high = super().target_bounds()
        reach = np.array([scenarios.FIGURE8_AMPLITUDE, scenarios.FIGURE8_AMPLITUDE / 2, 0.0])
        return low - reach, high + reach

    def _start(self, physics: Physics) -> None:
        self._start_z = (self._target[2], self._target[2])
        super()._start(physics)
        physics.named.data.qpos["root"][:2] += self._offset[:2]


class CrossMedia(Reach):
    """A random start on one side of the surface and a random target on the other."""

    def target_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        xy = self._target_xy
        return np.array([-xy, -xy, -3.0]), np.array([xy, xy, 3.0])

    def _draw(self) -> None:
        side = 1.0 if self.random.uniform() < 0.5 else -1.0  # the start's side
        self._start_z = (1.0, 3.0) if side > 0 else (-3.0, -1.0)
        self._target_z = (-3.0, -1.0) if side > 0 else (1.0, 3.0)
        super()._draw()


class CrossWaves(Reach):
    """A takeoff in waves: :class:`Reach` from under water to the air, with the start and the
    target shifted together along the waves' direction (x) by up to half a peak wavelength,
    so that each episode meets the (seeded, fixed) sea at a different phase. It observes the
    height above the local surface too (:data:`SURFACE_FIELD`)."""

    fields = (*OBSERVATION, SURFACE_FIELD)

    def __init__(self, *args, shift: float = 0.0, **kwargs) -> None:
        self._shift, self._dx = shift, 0.0
        super().__init__(*args, **kwargs)

    def target_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        low, high = super().target_bounds()
        return low - (self._shift, 0.0, 0.0), high + (self._shift, 0.0, 0.0)

    def _draw(self) -> None:
        super()._draw()
        self._dx = self.random.uniform(-self._shift, self._shift)
        self._target[0] += self._dx

    def _start(self, physics: Physics) -> None:
        super()._start(physics)
        physics.named.data.qpos["root"][0] += self._dx


def cross_waves_params(sea_seed: int = 0) -> VehicleParams:
    """The cross_waves plant: the octorotor immersed by its fluid geoms in the seeded sea of
    significant height :data:`CROSS_WAVES_HS`, every rotor surface effect on."""
    return VehicleParams(water=seas.sea_water(CROSS_WAVES_HS, sea_seed))


def _half_wavelength() -> float:
    return seas.peak_wavelength(CROSS_WAVES_HS) / 2.0


A, W = ALTITUDE, 0.5  # the nominal height of each side, and the spread around it
_TASKS = {
    "hover_air": lambda random: Reach((A - W, A + W), (A - W, A + W), 1.0, random),
    "hover_water": lambda random: Reach((-A - W, -A + W), (-A - W, -A + W), 1.0, random),
    "figure8": lambda random: Figure8((A, A), (A - W, A + W), 1.0, random),
    "dive": lambda random: Reach((1.0, 3.0), (-A - W, -A + W), 1.0, random),
    "takeoff": lambda random: Reach((-3.0, -1.0), (A - W, A + W), 1.0, random),
    "cross_media": lambda random: CrossMedia((1.0, 3.0), (-3.0, -1.0), 1.0, random),
    "cross_waves": lambda random: CrossWaves(
        (-3.0, -1.0), (A - W, A + W), 1.0, random, shift=_half_wavelength()
    ),  # fmt: skip
}
_PLANTS = {"cross_waves": cross_waves_params}  # the tasks that are not in still water


def fields_of(name: str) -> tuple[tuple[str, int], ...]:
    """The observation's fields of the task ``name``, in order, with their sizes."""
    if name not in _TASKS:
        raise ValueError(f"unknown task {name!r}; valid names: {', '.join(_TASKS)}")
    return _TASKS[name](None).fields


def make(
    name: str,
    time_limit: float | None = None,
    random=None,
    uncertainty: bool = True,
    environment_kwargs: dict | None = None,
    action: str = "rotors",
    residual_law: str = "robust",
) -> control.Environment:
    """One environment of the domain; ``uncertainty`` switches the paper's Lambda(t);
    ``action`` is its action space and ``residual_law`` the residual's law
    (:mod:`huauv_mj.suite.actions`)."""
    params = _PLANTS[name]() if name in _PLANTS else VehicleParams()
    if not uncertainty:
        params = params.replace(terms=params.terms.without("uncertainty"))
    physics = Physics.from_params(params)
    task = _TASKS[name](random)
    task.use_action(action, residual_law)
    return control.Environment(
        physics,
        task,
        time_limit=TIME_LIMITS[name] if time_limit is None else time_limit,
        control_timestep=CONTROL_TIMESTEP,
        **(environment_kwargs or {}),
    )


def _register(name: str, tags: tuple[str, ...]) -> None:
    def factory(time_limit=None, random=None, uncertainty=True, environment_kwargs=None,
                action="rotors", residual_law="robust"):  # fmt: skip
        return make(name, time_limit, random, uncertainty, environment_kwargs, action,
                    residual_law)  # fmt: skip

    factory.__name__ = name
    factory.__doc__ = f"The huauv {name} task ({TIME_LIMITS[name]:g} s)."
    SUITE.add(*tags)(factory)


for _name in _TASKS:
    _register(_name, ("benchmarking",) if _name != "figure8" else ("benchmarking", "tracking"))
