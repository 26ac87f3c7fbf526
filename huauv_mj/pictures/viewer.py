"""``huauv view``: a scenario live in MuJoCo's interactive viewer, with its fluid and controller.

The simulation is the one :func:`huauv_mj.experiments.runs.run` runs (the same
:func:`~huauv_mj.experiments.runs.simulation`), stepped in slices of whole control periods inside
:func:`mujoco.viewer.launch_passive`. Between slices the viewer is synced, which also hands
its mouse perturbations (Ctrl + right drag pushes the vehicle) to the physics through
``xfrc_applied``, so a pushed vehicle recovers under its own controller. While the viewer is
paused (space bar) nothing is stepped and it keeps drawing. The clock keeps the simulation
at ``speed`` x real time; after a stall it goes on in real time rather than racing to catch
up. What the viewer draws beyond the model is :mod:`huauv_mj.pictures.scenery`'s waves (the plugin's
eta), spinning rotors and the reference as a green ball, with the camera tracking the
vehicle (the viewer's fog stays the model's: it cannot be set per frame there). It changes
only visual fields of the model (materials, the surface height field), never the state:
without a push, the log is the log of ``huauv run``.

It needs a display (GLFW): on a headless machine run it under Xvfb (``xvfb-run -a huauv
view ...``), or render offscreen instead (``huauv render --gl osmesa|egl``).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.water import Water
from huauv_mj.experiments import metrics
from huauv_mj.experiments import runs as experiments
from huauv_mj.pictures import scenery
from huauv_mj.sim.log import Log

__all__ = ["ViewerError", "ViewResult", "view"]

SLICE_PERIODS = 2  # control periods stepped between two syncs (20 ms at 100 Hz)


class ViewerError(RuntimeError):
    """The viewer cannot open (no display); the message says what to do instead."""


@dataclass
class ViewResult:
    log: Log
    metrics: list[metrics.Metrics]
    wall_s: float
    closed_by_user: bool


def require_display() -> None:
    """Raise :class:`ViewerError` unless there is a display a GLFW window can open on (and,
    with Xlib at hand, unless the X display named in $DISPLAY answers)."""
    how = (
        "On a headless machine run it under Xvfb: `xvfb-run -a huauv view ...` (Debian: sudo "
        "apt-get install xvfb), or render offscreen: `huauv render SCENARIO --gl osmesa`."
    )
    name = os.environ.get("DISPLAY")
    if not name and not os.environ.get("WAYLAND_DISPLAY"):
        raise ViewerError(
            f"huauv view opens a window and there is no display ($DISPLAY is not set). {how}"
        )
    found = ctypes.util.find_library("X11")
    if name and found:
        x11 = ctypes.CDLL(found)
        x11.XOpenDisplay.restype = ctypes.c_void_p
        x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        handle = x11.XOpenDisplay(name.encode())
        if not handle:
            raise ViewerError(f"cannot open the X display {name!r} ($DISPLAY). {how}")
        x11.XCloseDisplay(handle)


class _Pause:
    """The space bar pauses and resumes (passive mode leaves pausing to the caller: MuJoCo's
    own Run/Pause state is honoured too where the viewer sets it)."""

    SPACE = 32  # GLFW_KEY_SPACE

    def __init__(self) -> None:
        self.on = False

    def key(self, key: int) -> None:
        if key == self.SPACE:
            self.on = not self.on

    def __call__(self, handle) -> bool:
        sim = handle._get_sim()
        return self.on or (sim is not None and not sim.run)


def _join_viewer_threads(timeout: float = 10.0) -> None:
    """Wait for the viewer's own thread to tear its window down: an interpreter that exits
    under it crashes."""
    for thread in threading.enumerate():
        if thread is not threading.current_thread() and "_launch_internal" in thread.name:
            thread.join(timeout)


def _concat(logs: list[Log]) -> Log:
    arrays = {k: np.concatenate([lg.arrays[k] for lg in logs]) for k in logs[0].arrays}
    return Log(arrays, dict(logs[0].meta))


def view(
    scenario: str,
    controller: str = "robust",
    duration: float | None = None,
    speed: float = 1.0,
    water: Water | None = None,
    vehicle: str = "octorotor",
    uncertainty: bool = True,
    on_sync: Callable[[object, mujoco.MjData], None] | None = None,
    show_ui: bool = False,
) -> ViewResult:
    """Run ``scenario`` live in the passive viewer until its end (or ``duration``) or until
    the window is closed; returns the log and the metrics of what ran.

    ``on_sync(handle, data)`` is called after every sync (scripting, tests)."""
    if not (math.isfinite(speed) and speed > 0):
        raise ParameterError(f"--speed must be positive, got {speed!r}")
    import mujoco.viewer

    sc, sim = experiments.simulation(
        scenario, controller, duration, uncertainty=uncertainty, water=water, vehicle=vehicle
    )
    model, data, names = sim.model, sim.data, sim.vehicle
    surface = scenery.Surface(model, data, names.body)
    rotors = scenery.Rotors(model, names.rotors)
    rotors.blur_discs(model)
    body = model.body(names.body).id
    periods = int(round(sc.duration * sim.rate))
    if periods < 1:
        raise ParameterError(f"--duration must be at least one control period, got {sc.duration!r}")
    require_display()
    slices = [SLICE_PERIODS] * (periods // SLICE_PERIODS) + [periods % SLICE_PERIODS] * (
        periods % SLICE_PERIODS > 0
    )
    rotor_ids = [model.actuator(name).id for name in names.rotors]
    paused = _Pause()
    logs: list[Log] = []
    closed = False
    try:
        handle = mujoco.viewer.launch_passive(
            model, data, key_callback=paused.key, show_left_ui=show_ui, show_right_ui=show_ui
        )
    except Exception as exc:  # GLFW could not open a window on this display
        raise ViewerError(
            f"the viewer could not open a window ({type(exc).__name__}: {exc}); on a headless "
            "machine run it under Xvfb (`xvfb-run -a huauv view ...`) or use `huauv render --gl`"
        ) from exc
    start = time.perf_counter()
    try:
        with handle:
            camera = scenery.TrackingCamera(model, names.body, 16 / 9)
            with handle.lock():
                handle.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
                handle.cam.trackbodyid = body
                handle.cam.distance = camera.distance
                handle.cam.azimuth, handle.cam.elevation = camera.cam.azimuth, -12.0
            due = time.perf_counter()
            for n in slices:
                while handle.is_running() and paused(handle):  # hold the state, keep drawing
                    held = time.perf_counter()
                    handle.sync()
                    if on_sync is not None:
                        on_sync(handle, data)
                    time.sleep(1 / 60)
                    due += time.perf_counter() - held
                if not handle.is_running():
                    closed = True
                    break
                step = n / sim.rate
                logs.append(sim.run(step))
                rotors.advance(data.ctrl[rotor_ids], step / speed)
                if surface.update(data.time, data.xpos[body]):
                    handle.update_hfield(surface.hfield)
                with handle.lock():
                    handle.user_scn.ngeom = 0
                    rotors.draw(handle.user_scn, data)
                    scenery.markers(handle.user_scn, logs[-1]["ref_pos"][-1], data.xpos[body], None)
                handle.sync()
                if on_sync is not None:
                    on_sync(handle, data)
                due += step / speed
                lag = time.perf_counter() - due
                if lag < 0:
                    time.sleep(-lag)
                elif lag > step / speed:  # fell behind (a stall): go on in real time from here
                    due = time.perf_counter()
    finally:
        _join_viewer_threads()
    wall = time.perf_counter() - start
    if not logs:
        raise ViewerError("the viewer closed before the first step")
    log = _concat(logs)
    ran = sc.truncated(float(log["t"][-1] + 1 / sim.rate)) if closed else sc
    return ViewResult(log, experiments.segment_metrics(ran, log, controller), wall, closed)
