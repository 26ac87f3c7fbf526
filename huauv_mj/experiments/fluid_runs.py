"""The simulated checks of :mod:`huauv_mj.experiments.fluid_check`: each compiles the user's
model with the terms it needs, poses it, runs it, and returns one
:class:`~huauv_mj.experiments.fluid_check.Check`. MuJoCo's warnings are counted over all."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from huauv_mj.experiments import fluid_sampling
from huauv_mj.physics import hydro

__all__ = ["Check", "Runs", "place", "total_energy"]

G = 9.81
TILTS = ((0.0, 0.0, 0.0), (30.0, 0.0, 0.0), (0.0, 55.0, 20.0), (70.0, -35.0, 10.0))  # [deg]


@dataclass(frozen=True)
class Check:
    """One line of the report: what was expected, what was found, and whether it holds."""

    name: str
    expected: str
    found: str
    ok: bool

    def __post_init__(self) -> None:
        object.__setattr__(self, "ok", bool(self.ok))  # numpy's bool, as JSON's


def place(model: mujoco.MjModel, data: mujoco.MjData, qadr: int, z_of: str, height: float) -> None:
    """Shift the free root (its qpos at ``qadr``) vertically so that the geoms' lowest point
    (``z_of="bottom"``), their highest (``"top"``) or the whole's CoM (``"com"``) is at
    ``height``."""
    mujoco.mj_forward(model, data)
    if z_of == "com":
        now = float(data.subtree_com[0][2])
    else:
        tops = data.geom_xpos[:, 2] + model.geom_rbound
        bottoms = data.geom_xpos[:, 2] - model.geom_rbound
        now = float(bottoms.min()) if z_of == "bottom" else float(tops.max())
    data.qpos[qadr + 2] += height - now
    mujoco.mj_forward(model, data)


def total_energy(
    model: mujoco.MjModel, data: mujoco.MjData, bodies: list[int], rho: float
) -> tuple[float, float]:
    """(total, potential) [J]: MuJoCo's kinetic and gravitational energy (mjENBL_ENERGY),
    the buoyancy's potential -g rho_w sum V_sub z_sub (still water at z = 0, no air) and the
    fluid's kinetic energy sum 1/2 nu' M_A nu, each body's twist in its inertial frame."""
    read = hydro.Readout(model)
    buoy, fluid = 0.0, 0.0
    vel = np.zeros(6)
    for b in bodies:
        out = read.body(data, b)
        buoy -= G * rho * out.volume * out.buoyancy_centre[2]
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, b, vel, 0)
        rot = data.ximat[b].reshape(3, 3)
        nu = np.concatenate([rot.T @ vel[3:], rot.T @ vel[:3]])
        fluid += 0.5 * nu @ hydro.added_mass_matrix(model, data, b) @ nu
    potential = float(data.energy[0]) + buoy
    return potential + float(data.energy[1]) + fluid, potential


class Runs:
    """The runs on one model (a ``fluid_check._Model``) under its settings."""

    def __init__(self, fm: Any, settings: Any) -> None:
        self.fm, self.s = fm, settings
        self.warnings_seen: dict[str, int] = {}

    def _data(self, model: mujoco.MjModel) -> mujoco.MjData:
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        return data

    def _count(self, data: mujoco.MjData) -> None:
        for i in range(int(mujoco.mjtWarning.mjNWARNING)):
            n = int(data.warning[i].number)
            if n:
                name = mujoco.mjtWarning(i).name
                self.warnings_seen[name] = self.warnings_seen.get(name, 0) + n

    def full_buoyancy(self, volume: float) -> Check:
        """Buoyancy alone, wholly under water: the free root's vertical passive force (gravity
        is in MuJoCo's bias force) is the whole's buoyancy, against rho_w g ``volume``."""
        model = self.fm.compile("buoyancy")
        data = self._data(model)
        place(model, data, self.fm.qadr, "top", -0.5)
        force = float(data.qfrc_passive[model.jnt_dofadr[model.body_jntadr[self.fm.root]] + 2])
        want = self.s.rho_water * -model.opt.gravity[2] * volume
        self._count(data)
        ok = abs(force - want) <= 1e-6 * max(want, 1e-12)
        return Check("buoyancy, fully submerged", f"rho_w g V = {want:.6g} N", f"{force:.6g} N", ok)

    def partial(self, geoms: list[int], volumes: dict[int, float]) -> Check:
        """At four tilts with the whole's CoM at the surface: the plugin's submerged volume
        against the points sampled inside the geoms (4 standard errors, or 0.5 %)."""
        model = self.fm.compile("buoyancy")
        rng = np.random.default_rng(self.s.seed)
        hull = self.s.open_meshes == "hull"
        samples = [
            fluid_sampling.sample_geom(
                model, g, self.s.samples, rng, hull=hull and fluid_sampling.mesh_is_open(model, g)
            )
            for g in geoms
        ]
        read = hydro.Readout(model)
        worst, ok = 0.0, True
        total = sum(volumes.values())
        for tilt in TILTS:
            data = mujoco.MjData(model)
            quat = np.zeros(4)
            mujoco.mju_euler2Quat(quat, np.radians(tilt), "xyz")
            data.qpos[self.fm.qadr + 3 : self.fm.qadr + 7] = quat
            place(model, data, self.fm.qadr, "com", 0.0)
            found = sum(read.body(data, b).volume for b in self.fm.bodies)
            want = fluid_sampling.submerged(data, samples, volumes, 0.0)
            sigma = np.sqrt(
                sum(volumes[s.geom] ** 2 * 0.25 / max(len(s.points), 1) for s in samples)
            )
            worst = max(worst, abs(found - want) / total)
            ok &= abs(found - want) <= max(4.0 * sigma, 5e-3 * total)
            self._count(data)
        return Check(
            "partial immersion, 4 tilts",
            "sampled points (4 sigma)",
            f"worst {100 * worst:.2f} % of V",
            ok,
        )

    def drop(self, floats: bool, archimedes: float, volume: float) -> Check:
        """Every term on, released 1 m above the water: a floater is at rest (|qvel| < 1e-2
        and its mean submerged volume over the last 5 s within 1 % of m / rho_w) at the end;
        a sinker is wholly under and going down."""
        model = self.fm.compile("all")
        data = self._data(model)
        place(model, data, self.fm.qadr, "bottom", 1.0)
        steps = round(self.s.settle / model.opt.timestep)
        tail = round(5.0 / model.opt.timestep)
        read = hydro.Readout(model)
        vols = []
        for i in range(steps):
            mujoco.mj_step(model, data)
            if i >= steps - tail:
                vols.append(sum(read.body(data, b).volume for b in self.fm.bodies))
        self._count(data)
        dofs = [
            v
            for b in self.fm.bodies
            for v in range(model.body_dofadr[b], model.body_dofadr[b] + model.body_dofnum[b])
        ]
        speed = float(np.abs(data.qvel[dofs]).max())
        mean = float(np.mean(vols))
        if floats:
            err = (mean - archimedes) / archimedes
            ok = speed < 1e-2 and abs(err) <= 0.01 and np.isfinite(data.qpos).all()
            found = f"max qvel {speed:.3g}, V_sub {100 * err:+.2f} % off"
            return Check(
                f"drop 1 m: floats, at rest in {self.s.settle:g} s",
                "max qvel < 0.01, V_sub = m / rho_w",
                found,
                ok,
            )
        end = vols[-1]
        ok = (
            end >= 0.999 * volume
            and data.qvel[model.jnt_dofadr[model.body_jntadr[self.fm.root]] + 2] < 0
        )
        return Check(
            "drop 1 m: sinks",
            "wholly under, going down",
            f"V_sub {end / volume:.3f} V at the end",
            bool(ok),
        )

    def energy(self, start: str) -> Check:
        """Drag off (buoyancy and added mass), actuators off, from rest: the energy at the end
        is at most its start plus 0.5 % of its potential swing."""
        model = self.fm.compile("buoyancy added_mass", actuation=False)
        data = self._data(model)
        if start == "half_submerged":
            place(model, data, self.fm.qadr, "com", 0.0)
        else:
            place(model, data, self.fm.qadr, "bottom", 1.0)
        every = max(1, round(0.05 / model.opt.timestep))
        totals, pots = [], []
        for _ in range(round(self.s.energy / model.opt.timestep / every)):
            e, u = total_energy(model, data, self.fm.bodies, self.s.rho_water)
            totals.append(e)
            pots.append(u)
            mujoco.mj_step(model, data, nstep=every)
        self._count(data)
        swing = max(pots) - min(pots)
        gain = totals[-1] - totals[0]
        ok = bool(np.isfinite(totals).all()) and gain <= 0.005 * swing
        label = "released half submerged" if start == "half_submerged" else "dropped from 1 m"
        share = f", {100 * abs(gain) / swing:.2f} % of its potential swing" if swing > 0 else ""
        found = f"{'gained' if gain > 0 else 'lost'} {abs(gain):.4g} J{share}"
        name = f"energy, drag and actuators off, {label}"
        expected = ("gains at most 0.5 % of its potential swing (losses are the added mass's "
                    "water entry, which damps)")  # fmt: skip
        return Check(name, expected, found, ok)

    def warnings(self) -> Check:
        seen = ", ".join(f"{k} x{v}" for k, v in sorted(self.warnings_seen.items())) or "none"
        return Check("MuJoCo warnings", "none", seen, not self.warnings_seen)
