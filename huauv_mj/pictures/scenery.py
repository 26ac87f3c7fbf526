"""What a picture of the vehicle shows beyond the model: the camera, the water's look, waves
drawn on the surface, and spinning rotors. Visual only, for the offscreen renderer
(:mod:`huauv_mj.pictures.render`) and the viewer (:mod:`huauv_mj.pictures.viewer`) alike.

* :class:`TrackingCamera` keeps the vehicle a set fraction of the frame's width and its eye on
  the vehicle's side of the surface, a little towards it (looking down on it from the air,
  up at it from below, so the surface stays in view), switching sides with hysteresis and
  easing over, so a vehicle that bobs at the surface does not make the picture flicker.
* :class:`Look` gives the water its fog while the eye is below the surface: fog from
  0.3 m to 12 m in blue-green, far stronger than the air's haze (models/common/ocean.xml).
* :class:`Surface` writes the surface the physics uses, eta(x, y, t) evaluated by the
  ``huauv.fluid`` plugin itself (:func:`huauv_mj.physics.hydro.surface`), into the scene's height
  field ``water_surface`` around the vehicle.
* :class:`Rotors` draws a two-bladed propeller on each rotor site, turning at a *visual* rate
  that follows the rotor's command: ``VISUAL_RATE * sqrt(|u| / u_max)`` rad/s (thrust goes
  as the square of the speed), slow enough not to alias at video frame rates. The rotor's
  own disc is made faint, a blur. Nothing here writes to the physics' ``MjData``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from huauv_mj.physics import hydro

__all__ = ["VISUAL_RATE", "WATER_FOG", "Look", "Rotors", "Surface", "TrackingCamera", "markers"]

VISUAL_RATE = 24.0  # rad/s of a drawn propeller at full command (the real one: ~500 rad/s)
WATER_FOG = (0.3, 12.0, (0.05, 0.3, 0.38, 1.0))  # start [m], end [m], colour in water


class TrackingCamera:
    """A free camera at ``azimuth`` that keeps the vehicle ``fraction`` of the frame width.

    The distance follows from the vehicle's drawn radius (its body's geoms) and the
    horizontal field of view at ``aspect`` (width / height). The eye sits ``rise`` metres
    above the vehicle while the camera is on the air side, below it on the water side; it
    goes to the water side when the vehicle is deeper than ``under`` and back above
    ``over`` (hysteresis), easing over with time constant ``ease`` seconds.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        body: str,
        aspect: float,
        fraction: float = 0.36,
        azimuth: float = 120.0,
        rise: float = 0.6,
        under: float = -0.35,
        over: float = 0.05,
        ease: float = 0.5,
    ) -> None:
        b = model.body(body).id
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == b]
        radius = max(float(np.linalg.norm(model.geom_pos[g])) + model.geom_rbound[g] for g in geoms)
        half_width = math.atan(math.tan(math.radians(model.vis.global_.fovy) / 2) * aspect)
        self.radius = radius
        self.distance = max(2.0 * radius / (fraction * 2.0 * math.tan(half_width)), 4.0 * radius)
        self.rise = min(rise, 0.8 * self.distance)
        self.under, self.over, self.ease = under, over, ease
        self.cam = mujoco.MjvCamera()
        self.cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.cam.azimuth = azimuth
        self.cam.distance = self.distance
        self._side: float | None = None  # +1 air side, -1 water side
        self._height = 0.0

    def aim(self, pos: np.ndarray, dt: float) -> np.ndarray:
        """Aim at the vehicle at ``pos`` after ``dt`` seconds; returns the eye's position."""
        z = float(pos[2])
        if self._side is None:
            self._side = 1.0 if z >= self.under else -1.0
            self._height = self._side * self.rise
        elif self._side > 0 and z < self.under:
            self._side = -1.0
        elif self._side < 0 and z > self.over:
            self._side = 1.0
        self._height += (self._side * self.rise - self._height) * (1 - math.exp(-dt / self.ease))
        elevation = -math.asin(self._height / self.distance)
        self.cam.lookat[:] = pos
        self.cam.elevation = math.degrees(elevation)
        return self.eye()

    def eye(self) -> np.ndarray:
        el, az = math.radians(self.cam.elevation), math.radians(self.cam.azimuth)
        forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        return np.asarray(self.cam.lookat) - self.cam.distance * forward


class Look:
    """Fog for the medium the eye is in: the model's own (air) or :data:`WATER_FOG`.

    MuJoCo's classic renderer sets OpenGL's linear fog once, when its context is made
    (``mjrContext.fogStart`` and friends are copies, but for the colour, which it restores from
    ``fogRGBA`` after its shadow pass); :meth:`apply` sets it on the GL context itself before
    a frame, so it must run with that context current."""

    def __init__(self, model: mujoco.MjModel) -> None:
        extent = model.stat.extent
        rgba = tuple(float(v) for v in model.vis.rgba.fog)
        self.air = (model.vis.map.fogstart * extent, model.vis.map.fogend * extent, rgba)

    def apply(
        self, context: mujoco.MjrContext, scene: mujoco.MjvScene, underwater: bool, eye: np.ndarray
    ) -> None:
        """Set the fog (after ``mjv_updateScene``). Under water, a sphere around the eye past
        the fog's end closes the water off: the sky is not seen through it, as in the sea."""
        from OpenGL import GL

        start, end, rgba = WATER_FOG if underwater else self.air
        GL.glFogi(GL.GL_FOG_MODE, GL.GL_LINEAR)
        GL.glFogf(GL.GL_FOG_START, start)
        GL.glFogf(GL.GL_FOG_END, end)
        GL.glFogfv(GL.GL_FOG_COLOR, rgba)
        context.fogRGBA[:] = rgba  # mjr_render restores this colour after its shadow pass
        scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = True
        scene.flags[mujoco.mjtRndFlag.mjRND_CULL_FACE] = not underwater
        scene.flags[mujoco.mjtRndFlag.mjRND_HAZE] = not underwater  # haze: the sky's colour
        if underwater:
            _add(scene, mujoco.mjtGeom.mjGEOM_SPHERE, (2.5 * end, 0, 0), eye, rgba)


class Surface:
    """The sea surface height field, following the plugin's eta(x, y, t) of ``body``'s fluid.

    The patch is re-centred on the vehicle in whole texture tiles (the texture stays put on
    the water); the height field spans 1.2 x the waves' summed amplitude either side of the
    still level. Without waves it is left flat, as compiled. A MuJoCo height field is drawn
    as a solid, its flat base ``size[3]`` below it: the base is put below the seabed, so an
    eye under water sees the waves' underside, not a flat base in front of them.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, body: str) -> None:
        self.model, self.data, self.body = model, data, body
        self.geom = model.geom("water_surface").id
        self.hfield = int(model.geom_dataid[self.geom])
        config = hydro.instance_config(model, body)
        waves = [float(v) for v in config.get("waves", "").split()]
        self.level = float(config.get("surface", 0.0))
        self.band = 1.2 * sum(abs(a) for a in waves[0::4])
        nrow, ncol = int(model.hfield_nrow[self.hfield]), int(model.hfield_ncol[self.hfield])
        rx, ry = (float(v) for v in model.hfield_size[self.hfield][:2])
        self._x = np.linspace(-rx, rx, ncol)
        self._y = np.linspace(-ry, ry, nrow)
        mat = int(model.geom_matid[self.geom])
        repeat = model.mat_texrepeat[mat] if mat >= 0 else np.array([1.0, 1.0])
        self.tile = 2.0 * rx / max(float(repeat[0]), 1e-9)
        floor = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE]
        lowest = min((float(model.geom_pos[g][2]) for g in floor), default=self.level - 10.0)
        self.base = self.level - self.band - lowest + 1.0  # from the troughs to below the floor

    @property
    def active(self) -> bool:
        return self.band > 0.0

    def update(self, t: float, centre: np.ndarray) -> bool:
        """Write eta at time ``t`` around ``centre``; True if the field changed (upload it)."""
        if not self.active:
            return False
        cx, cy = (round(float(c) / self.tile) * self.tile for c in centre[:2])
        xx, yy = np.meshgrid(cx + self._x, cy + self._y)  # row i is y_i, column j is x_j
        eta, _ = hydro.surface(self.model, self.data, self.body, np.stack([xx, yy], -1), t)
        m, h = self.model, self.hfield
        bottom = self.level - self.band
        m.geom_pos[self.geom] = (cx, cy, bottom)
        self.data.geom_xpos[self.geom] = (cx, cy, bottom)  # a world geom: kinematics skips it
        m.hfield_size[h][2] = 2.0 * self.band
        m.hfield_size[h][3] = self.base
        adr, n = int(m.hfield_adr[h]), eta.size
        m.hfield_data[adr : adr + n] = np.clip((eta - bottom) / (2 * self.band), 0, 1).ravel()
        return True

    def height(self, xy: np.ndarray, t: float) -> float:
        """The water's height at one point (the plugin's eta)."""
        eta, _ = hydro.surface(self.model, self.data, self.body, np.asarray(xy[:2], float), t)
        return float(eta)


class Rotors:
    """Drawn propellers on the rotor sites of ``actuators``, turning at the visual rate."""

    def __init__(self, model: mujoco.MjModel, actuators: tuple[str, ...]) -> None:
        self.sites, self.umax, self.sense, self.size, self.rgba, self.discs = [], [], [], [], [], []
        for name in actuators:
            a = model.actuator(name)
            site = int(a.trnid[0])
            body = int(model.site_bodyid[site])
            self.sites.append(site)
            self.umax.append(max(abs(float(v)) for v in a.ctrlrange) or 1.0)
            # gear[5] is the reaction yaw torque on the body per newton: the rotor turns the
            # other way (Newton's third law)
            self.sense.append(-1.0 if a.gear[5] >= 0 else 1.0)
            disc = next(
                (
                    g
                    for g in range(model.ngeom)
                    if model.geom_bodyid[g] == body
                    and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
                    and model.geom_contype[g] == 0
                    and np.linalg.norm(model.geom_pos[g] - model.site_pos[site]) < 1e-3
                ),
                -1,
            )
            self.discs.append(disc)
            radius, half = model.geom_size[disc][:2] if disc >= 0 else (0.1, 0.003)
            self.size.append((float(radius), 0.12 * float(radius), max(float(half), 0.004)))
            mat = int(model.geom_matid[disc]) if disc >= 0 else -1
            colour = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[max(disc, 0)]
            self.rgba.append((*(float(c) for c in colour[:3]), 1.0))
        self.angle = np.zeros(len(self.sites))

    def blur_discs(self, model: mujoco.MjModel, alpha: float = 0.18) -> None:
        """Make the rotors' own discs faint (a visual field: the physics does not read it)."""
        for disc, rgba in zip(self.discs, self.rgba):
            if disc >= 0:
                model.geom_matid[disc] = -1
                model.geom_rgba[disc] = (*rgba[:3], alpha)

    def advance(self, ctrl: np.ndarray, dt: float) -> None:
        """Turn the blades for ``dt`` seconds *of picture* (clip or wall time, not simulated
        time: a clip at 4x speed still turns them no faster than the eye can follow)."""
        frac = np.clip(np.abs(np.asarray(ctrl, float)) / np.asarray(self.umax), 0.0, 1.0)
        omega = VISUAL_RATE * np.sqrt(frac) * np.sign(ctrl) * np.asarray(self.sense)
        self.angle = np.mod(self.angle + omega * dt, 2 * math.pi)

    def draw(self, scene: mujoco.MjvScene, data: mujoco.MjData) -> None:
        """Append the blades to ``scene`` (after ``mjv_updateScene``)."""
        for k, site in enumerate(self.sites):
            c, s = math.cos(self.angle[k]), math.sin(self.angle[k])
            spin = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            mat = data.site_xmat[site].reshape(3, 3) @ spin
            box = mujoco.mjtGeom.mjGEOM_BOX
            _add(scene, box, self.size[k], data.site_xpos[site], self.rgba[k], mat)


def _add(scene: mujoco.MjvScene, kind: int, size, pos, rgba, mat=None) -> mujoco.MjvGeom | None:
    """Append a drawn geom (not a model object: segmentation leaves it out), if there is room."""
    if scene.ngeom >= scene.maxgeom:
        return None
    g = scene.geoms[scene.ngeom]
    frame = np.eye(3).ravel() if mat is None else np.asarray(mat, float).ravel()
    sizes, at = np.asarray(size, float), np.asarray(pos, float)
    mujoco.mjv_initGeom(g, kind, sizes, at, frame, np.asarray(rgba, np.float32))
    g.segid = -1
    scene.ngeom += 1
    return g


def markers(
    scene: mujoco.MjvScene, reference: np.ndarray, pos: np.ndarray, velocity: np.ndarray | None
) -> None:
    """The reference as a translucent green ball and, given, the vehicle's velocity as an
    arrow from it (0.4 m per m/s): where it is going, and which way it moves."""
    if np.all(np.isfinite(reference)):
        _add(scene, mujoco.mjtGeom.mjGEOM_SPHERE, (0.06, 0, 0), reference, (0.2, 1.0, 0.3, 0.6))
    if velocity is not None and float(np.linalg.norm(velocity)) > 0.05:
        g = _add(scene, mujoco.mjtGeom.mjGEOM_ARROW, (0.015, 0.015, 1), pos, (1.0, 0.85, 0.1, 0.9))
        if g is not None:
            tip = np.asarray(pos, float) + 0.4 * np.asarray(velocity, float)
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_ARROW, 0.015, pos, tip)
