"""One huauv task as a Gymnasium environment: a thin wrapper over its dm_control task.

The dynamics, the episode draws and the reward are the dm_control task's
(:mod:`huauv_mj.suite.huauv`); this class only translates:

* **observation**: a flat ``Box``, the task's fields in the order of
  :data:`~huauv_mj.suite.huauv.OBSERVATION` (and, in waves, ``surface`` last: 29 values), with
  the bounds of :data:`BOUNDS` but for
  ``target``'s, the box the task draws its targets in (so that each task has its own
  observation space and a policy trained for another task is refused on load);
  :func:`observation_table` writes the table of ``docs/suite.md``;
* **action**: ``Box(-1, 1, (size,), float32)`` of the task's action space ``action=``
  (:mod:`huauv_mj.suite.actions`): ``rotors`` (the default), the eight rotor commands
  (rotors 1-4 aerial, 5-8 screws) mapped linearly onto each rotor's thrust range; ``ctbr``,
  collective thrust and body rates (4); ``residual``, a bounded correction to a classical
  law's rotor commands (8; the law ``residual_law=``, robust backstepping by default);
* **terminated**: the vehicle left the world (|x|, |y| or z beyond 10 m) or flipped (its z
  axis below the horizon); **truncated**: the task's time limit;
* **info**: ``distance`` to the target [m] and ``success`` (within 5 cm of it);
* **seeding**: ``reset(seed=s)`` seeds the task's draws with ``RandomState(s)``; a reset
  without a seed continues the stream (the first one draws a seed from ``np_random``);
* **rendering**: ``render_mode="rgb_array"`` through MuJoCo's offscreen context (OSMesa
  with ``MUJOCO_GL=osmesa``), from the scene's ``surface_wide`` camera.
"""

from __future__ import annotations

import atexit
import os
import threading
import weakref
from typing import Any

import gymnasium
import mujoco
import numpy as np
from gymnasium import spaces

from huauv_mj import suite
from huauv_mj.suite import huauv
from huauv_mj.suite.actions import ACTIONS, check_action


def _close_at_exit(ref: weakref.ref) -> None:
    """Close an environment a script left open while the interpreter can still do it: at
    exit the thread pools shut down first, and dm_control, which renders on one, then
    prints tracebacks ("Exception ignored") freeing its context. Registered at its first
    frame with the threads' exit hooks, after the pools', so that it runs before them."""
    env = ref()
    if env is not None:
        env.close()


__all__ = ["BOUNDS", "FIELDS", "OBS_SIZE", "HuauvEnv", "flatten", "observation_size",
           "observation_space", "observation_table"]  # fmt: skip

OBS_SIZE = sum(n for _, n in huauv.OBSERVATION)  # the still-water tasks'
_ALL = (*huauv.OBSERVATION, huauv.SURFACE_FIELD)
_ENDS = np.cumsum([n for _, n in _ALL])
FIELDS = {  # each field's place in the flat observation (surface: in the tasks that have it)
    k: slice(int(end) - n, int(end)) for (k, n), end in zip(_ALL, _ENDS)
}
CAMERA = "surface_wide"
BOUNDS = {  # field: (low, high) of each of its values
    "to_target": (-2.0 * huauv.ARENA - 1.0, 2.0 * huauv.ARENA + 1.0),
    "velocity": (-100.0, 100.0),
    "orientation": (-1.0, 1.0),
    "angular_velocity": (-1000.0, 1000.0),
    "immersion": (0.0, 1.0),
    "surface": (-2.0 * huauv.ARENA - 1.0, 2.0 * huauv.ARENA + 1.0),
}
for _world in ("to_target", "velocity"):  # a body-frame component is at most the norm
    BOUNDS[f"{_world}_body"] = tuple(float(np.sqrt(3.0)) * b for b in BOUNDS[_world])


def observation_table() -> str:
    """The observation's fields as a Markdown table: slice, units, meaning and bounds."""
    waves = ", ".join(t for t in huauv.SUITE if huauv.SURFACE_FIELD in huauv.fields_of(t))
    rows = [f"Observation: `Box(({OBS_SIZE},), float64)`, in this order; in waves ({waves}) "
            f"`Box(({OBS_SIZE + huauv.SURFACE_FIELD[1]},), float64)`, with `surface` last.", "",
            "| field | slice | units | meaning | bounds |", "|---|---|---|---|---|"]  # fmt: skip
    for name, n in _ALL:
        units, meaning = huauv.FIELD_MEANINGS[name]
        where = FIELDS[name]
        low, high = BOUNDS.get(name, (None, None))
        bounds = f"[{low:g}, {high:g}]" if low is not None else "the task's target box"
        rows.append(f"| `{name}` | {where.start}:{where.stop} ({n}) | {units} | {meaning} "
                    f"| {bounds} |")  # fmt: skip
    return "\n".join(rows) + "\n"


def observation_size(task: str) -> int:
    """The number of values in the flat observation of the task ``task``."""
    return sum(n for _, n in huauv.fields_of(task))


def observation_space(task: huauv.Reach) -> spaces.Box:
    """The Box of :data:`BOUNDS` over ``task``'s fields, with its own target box."""
    low, high = task.target_bounds()
    lo = [np.full(n, BOUNDS[k][0]) if k in BOUNDS else low for k, n in task.fields]
    hi = [np.full(n, BOUNDS[k][1]) if k in BOUNDS else high for k, n in task.fields]
    return spaces.Box(np.concatenate(lo), np.concatenate(hi), dtype=np.float64)


def flatten(observation: dict) -> np.ndarray:
    """The dm_control observation as one flat vector, its fields in the order of
    :data:`FIELDS` (ValueError for a field that is not one of them)."""
    keys = [k for k in FIELDS if k in observation]
    if len(keys) != len(observation):
        extra = sorted(set(observation) - set(FIELDS))
        raise ValueError(f"unknown observation fields {extra}; known: {', '.join(FIELDS)}")
    return np.concatenate([np.ravel(observation[k]) for k in keys])


class HuauvEnv(gymnasium.Env):
    """The dm_control task ``task`` of the huauv domain (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / huauv.CONTROL_TIMESTEP)}

    def __init__(
        self,
        task: str,
        render_mode: str | None = None,
        time_limit: float | None = None,
        uncertainty: bool = True,
        width: int = 480,
        height: int = 270,
        action: str = "rotors",
        residual_law: str = "robust",
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        check_action(action, residual_law)
        kwargs: dict[str, Any] = {"random": 0, "uncertainty": uncertainty, "action": action,
                                  "residual_law": residual_law}  # fmt: skip
        if time_limit is not None:
            kwargs["time_limit"] = time_limit
        self.task_name = task
        self.dm_env = suite.load(task, task_kwargs=kwargs)
        self.render_mode, self.width, self.height = render_mode, width, height
        self.observation_space = observation_space(self.dm_env.task)
        self.step_limit = self.dm_env._step_limit  # dm_control's: time limit / control step
        self.action, self.residual_law = action, residual_law
        self.action_space = spaces.Box(-1.0, 1.0, (ACTIONS[action],), np.float32)
        self._seeded = False
        self._closes_at_exit = False

    @property
    def physics(self) -> huauv.Physics:
        return self.dm_env.physics

    def _outcome(self) -> tuple[bool, dict]:
        physics = self.dm_env.physics
        target = self.dm_env.task.target(physics)
        distance = float(huauv.distance(target, physics.position()))
        done = bool(huauv.terminal(physics.position(), physics.upright()))
        return done, {"distance": distance, "success": distance <= huauv.TARGET_BOUND}

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        if seed is not None or not self._seeded:
            draw = seed if seed is not None else int(self.np_random.integers(2**31 - 1))
            self.dm_env.task.reseed(draw)
            self._seeded = True
        ts = self.dm_env.reset()
        return flatten(ts.observation), self._outcome()[1]

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        ts = self.dm_env.step(np.asarray(action, dtype=np.float64))
        terminated, info = self._outcome()
        truncated = bool(ts.last()) and not terminated
        return flatten(ts.observation), float(ts.reward), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        try:
            frame = self.dm_env.physics.render(self.height, self.width, camera_id=CAMERA)
        except mujoco.FatalError as exc:  # no GL context: say which, and how to choose one
            raise RuntimeError(
                f"cannot render with MUJOCO_GL={os.environ.get('MUJOCO_GL')!r} ({exc}): set "
                "MUJOCO_GL=osmesa (needs libosmesa6) or egl before mujoco is imported"
            ) from exc
        if not self._closes_at_exit:
            ref = weakref.ref(self)
            try:  # before the thread pools shut down, which dm_control renders on
                threading._register_atexit(_close_at_exit, ref)
            except (AttributeError, RuntimeError):
                atexit.register(_close_at_exit, ref)
            self._closes_at_exit = True
        return frame

    def close(self) -> None:
        if self.dm_env is not None:
            self.dm_env.physics.free()
            self.dm_env = None
