"""Is a model ready for the water? ``huauv fluid-check MODEL.xml BODY`` puts BODY and every
body below it in ``huauv.fluid`` (geometric immersion, still water at z = 0, MuJoCo's own
fluid and contacts off) and checks, against sources that are not the plugin's:

* volume: the plugin's displaced volume against MuJoCo's own (its mass of each selected geom
  at density 1, meshes included);
* buoyancy: fully submerged, the net buoyancy equals rho_w g V;
* partial immersion at tilted poses against points sampled inside the geoms
  (:mod:`huauv_mj.experiments.fluid_sampling`);
* a drop from 1 m: it floats or sinks as its mass against rho_w V says, and a floater comes
  to rest at Archimedes' volume;
* energy: with drag off, released half submerged and dropped from 1 m, the total energy
  (MuJoCo's kinetic and potential, the buoyancy's potential, the fluid's T_A) never ends
  above its start by more than 0.5 % of its potential swing;
* no MuJoCo warning in any of it;
* each body's mean density (its mass over the volume its selected geoms displace) within
  :data:`DENSITIES`, which a vehicle's are: a published model's bounding collision sphere
  (a 2.3 kg drone in a 0.41 m sphere is 8 kg/m^3, a balloon) or a missing mass shows here
  first (``CheckSettings.accept_density`` reports it and passes).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import mujoco

from huauv_mj.core.errors import ParameterError
from huauv_mj.experiments import fluid_declared, fluid_sampling
from huauv_mj.experiments.fluid_runs import Check, Runs
from huauv_mj.physics import geom_selection, hydro, mesh_hull, weld

__all__ = ["Check", "CheckSettings", "Report", "check_model", "in_the_water"]

G = 9.81
DENSITIES = (100.0, 10000.0)  # kg/m^3: a vehicle's mean density lies between
IMMERSIBLE = {
    int(t)
    for t in (
        fluid_sampling.SPHERE,
        fluid_sampling.CAPSULE,
        fluid_sampling.ELLIPSOID,
        fluid_sampling.CYLINDER,
        fluid_sampling.BOX,
        fluid_sampling.MESH,
    )
}


@dataclass(frozen=True)
class CheckSettings:
    """How the model is put in the water, and for how long each run lasts [s]."""

    geoms: str = (
        "collision"  # the plugin's ``geoms``: collision, all, group:N[,M], class:NAME, names
    )
    open_meshes: str = "refuse"  # or "hull"
    rho_water: float = 1000.0  # [kg/m^3]
    contacts: bool = False  # keep the model's contacts (a floor at z = 0 would hold it)
    settle: float = 30.0  # the drop's length [s]
    energy: float = 60.0  # each energy run's length [s]
    samples: int = 20000  # points per geom for the independent immersion
    timestep: float | None = None  # [s]; None: the model's own
    seed: int = 0
    accept_density: bool = False  # a mean density outside DENSITIES is reported, not failed


@dataclass(frozen=True)
class Report:
    model: str
    body: str
    bodies: int
    geoms: int
    volume: float  # [m^3]
    mass: float  # [kg]
    checks: tuple[Check, ...]
    notes: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def table(self) -> str:
        head = (
            f"{self.model}, body {self.body!r}: {self.bodies} bodies in the water, "
            f"{self.geoms} geoms displace {self.volume * 1e3:.4g} L; mass {self.mass:.4g} kg\n"
        )
        head += "".join(f"- {n}\n" for n in self.notes) + "\n"
        rows = ["| check | expected | found | |", "|---|---|---|---|"]
        rows += [
            f"| {c.name} | {c.expected} | {c.found} | {'ok' if c.ok else 'FAIL'} |"
            for c in self.checks
        ]
        verdict = "ready for the water" if self.ok else "NOT ready for the water"
        return head + "\n".join(rows) + f"\n\n{verdict}\n"

    def as_dict(self) -> dict:
        return asdict(self) | {"ok": self.ok}


class _Model:
    """The user's model with the fluid attached, recompiled per run's terms."""

    def __init__(self, path: Path, body: str, settings: CheckSettings) -> None:
        self.path, self.body, self.settings = path, body, settings
        if not path.is_file():
            raise ParameterError(f"model {str(path)!r}: no such file")
        self.freed, self.blend, self.declared = False, False, None
        spec = self._spec()
        names = [b.name for b in spec.bodies if b.name]
        if spec.body(body) is None:
            raise ParameterError(
                f"no body {body!r} in {str(path)!r} (bodies: {', '.join(names[1:])})"
            )
        self.notes = self._notes(spec)
        self.model = self.compile("all")
        b = self.model.body(body).id
        j = self.model.body_jntadr[b]
        if self.model.body_jntnum[b] < 1 or self.model.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE:
            raise ParameterError(
                f"body {body!r} has no free joint: the check releases it in the water"
            )
        self.root, self.qadr = b, int(self.model.jnt_qposadr[j])
        inst = next(int(p) for p in self.model.body_plugin if p >= 0)
        self.wet = weld.members(self.model, inst)
        # the plugin's rows: each moving body, its welded descendants folded in
        self.bodies = weld.rows(self.model, inst)

    def _notes(self, spec: mujoco.MjSpec) -> tuple[str, ...]:
        """What the check changes in the model, said in the report."""
        notes = []
        if self.freed:
            notes.append(f"{self.body!r} has no joint: the check gives it a free joint")
        if spec.option.disableflags & int(mujoco.mjtDisableBit.mjDSBL_GRAVITY):
            notes.append("gravity, off in the model, is on for the check")
        if spec.option.density or spec.option.viscosity:
            o = spec.option
            notes.append(
                f"MuJoCo's own fluid (density {o.density:g}, viscosity {o.viscosity:g}) is off"
            )
        if not self.settings.contacts:
            notes.append("contacts are off (--contacts keeps them)")
        if self.settings.timestep is not None:
            notes.append(
                f"timestep {self.settings.timestep:g} s (the model's: {spec.option.timestep:g} s)"
            )
        others = len(spec.bodies) - 1 - len(_subtree(spec.body(self.body)))
        if others:
            notes.append(
                f"{others} bodies outside {self.body!r}'s subtree are held by gravity compensation"
            )
        return tuple(notes)

    def _spec(self) -> mujoco.MjSpec:
        """The model as MuJoCo parses it (MJCF, or URDF through MuJoCo's URDF compiler with
        its static links kept as bodies); a body on the world with no joint (a URDF's base)
        gets a free joint, said in the notes."""
        hydro.load_plugin()  # a model may declare huauv.fluid itself
        try:
            spec = mujoco.MjSpec.from_file(str(self.path))
        except Exception as exc:  # MuJoCo raises ValueError for a parse or a missing asset
            raise ParameterError(f"model {str(self.path)!r} does not load: {exc}") from exc
        if self.path.suffix.lower() == ".urdf":
            spec.compiler.fusestatic = False
        root = spec.body(self.body)
        if root is not None and not len(root.joints) and root.parent.name == "world":
            root.add_freejoint()
            self.freed = True
        return spec

    def compile(self, terms: str, actuation: bool = True, fluid: bool = True) -> mujoco.MjModel:
        """The model in the fluid with these ``terms``; ``actuation=False`` turns its actuators
        off (a servo's spring holds energy that MuJoCo's energy does not count); ``fluid=False``
        takes the fluid out again (the same model and options, MuJoCo's own step)."""
        s = self.settings
        spec = self._spec()
        if not actuation:
            spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ACTUATION)
        spec.option.density = spec.option.viscosity = 0.0
        if s.timestep is not None:
            spec.option.timestep = s.timestep
        spec.option.wind = [0.0, 0.0, 0.0]
        spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
        spec.option.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
        for i, b in enumerate(spec.bodies):  # names, to tell the subtree's bodies apart
            b.name = b.name or f"huauv-check-body-{i}"
        inside = {b.name for b in _subtree(spec.body(self.body))}
        for b in spec.bodies[1:]:  # the rest of the model stays where it is
            if b.name not in inside:
                b.gravcomp = 1.0
        if not s.contacts:
            spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        own = fluid_declared.declared(spec, _subtree(spec.body(self.body)))
        if own is not None:  # the model's own instance, as written, with the check's terms
            config, declared_on = own
            self.declared = spec.body(declared_on[0]).plugin.name
            hydro.detach(spec)
            config["terms"] = fluid_declared.terms(terms, config.get("terms", "all"))
            self.geoms = geom_selection.class_geoms(
                spec, _subtree(spec.body(self.body)), config.pop("geoms", "collision")
            )
            self.blend = config.get("immersion") == "blend"
            config.update(rho_air="0", geoms=self.geoms)
            plugin = hydro.attach(spec, declared_on[0], **config)
            for name in declared_on[1:]:
                spec.body(name).plugin = plugin
            return self._compiled(spec, fluid)
        self.geoms = geom_selection.class_geoms(spec, _subtree(spec.body(self.body)), s.geoms)
        config = {"geoms": self.geoms, "open_meshes": s.open_meshes, "rho_water": s.rho_water}
        wet = [
            b for b in _subtree(spec.body(self.body)) if any(self._displaces(g) for g in b.geoms)
        ]
        if self.geoms not in ("collision", "all") and not self.geoms.startswith("group:"):
            known = {g.name for b in _subtree(spec.body(self.body)) for g in b.geoms}
            missing = [n for n in self.geoms.replace(",", " ").split() if n not in known]
            if missing:
                raise ParameterError(
                    f"model {str(self.path)!r}: no geom {missing[0]!r} on body {self.body!r} "
                    "or below it"
                )
        if not wet:
            groups = sorted({g.group for b in _subtree(spec.body(self.body)) for g in b.geoms})
            raise ParameterError(
                f"model {str(self.path)!r}: no geom of body {self.body!r} or below it displaces "
                f"water (geoms={s.geoms}; their groups: {', '.join(map(str, groups))})"
            )
        try:
            plugin = hydro.attach(spec, wet[0].name, terms=terms, rho_air=0.0, **config)
        except ParameterError as exc:
            raise ParameterError(f"model {str(self.path)!r}: {exc}") from exc
        for b in wet[1:]:  # the bodies without such a geom stay out of the water
            b.plugin = plugin
        return self._compiled(spec, fluid)

    def _compiled(self, spec: mujoco.MjSpec, fluid: bool = True) -> mujoco.MjModel:
        if not fluid:
            hydro.detach(spec)
        try:
            return hydro.compile_spec(spec)
        except ValueError as exc:
            raise ParameterError(
                f"model {str(self.path)!r} does not compile in the fluid: {exc}"
            ) from exc

    def _displaces(self, geom: mujoco.MjsGeom) -> bool:
        """The plugin's ``geoms`` selection, on the spec's geoms."""
        test = geom_selection.geom_selector(self.geoms)
        return int(geom.type) in IMMERSIBLE and test(
            geom.name, geom.group, geom.contype, geom.conaffinity
        )

    def mujoco_volumes(self) -> dict[int, float]:
        """Each selected geom's volume as MuJoCo computes its mass: the geom alone on a free
        body, at density 1 (a mesh from the compiled vertices and faces; by its convex hull
        where ``open_meshes="hull"`` floats it so)."""
        out: dict[int, float] = {}
        for g in self.selected():
            probe = mujoco.MjSpec()
            probe.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_TRUE
            out[g] = self._geom_volume(g, probe)
        return out

    def _geom_volume(self, g: int, probe: mujoco.MjSpec) -> float:
        m = self.model
        body = probe.worldbody.add_body()
        body.add_freejoint()
        kind = m.geom_type[g]
        geom = body.add_geom(type=kind, size=m.geom_size[g], density=1.0)
        if kind == fluid_sampling.MESH:
            vert, face = fluid_sampling.mesh_arrays(m, g)
            probe.add_mesh(name="m", uservert=vert.ravel().tolist(), userface=face.ravel().tolist())
            if self.settings.open_meshes == "hull" and fluid_sampling.mesh_is_open(m, g):
                probe.meshes[0].inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX
            geom.meshname = "m"
        return float(hydro.compile_spec(probe).body_mass[1])

    def selected(self) -> list[int]:
        m, test = self.model, geom_selection.geom_selector(self.geoms)
        out = []
        for b in self.wet:
            for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b]):
                name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g)
                if int(m.geom_type[g]) in IMMERSIBLE and test(
                    name, m.geom_group[g], m.geom_contype[g], m.geom_conaffinity[g]
                ):
                    out.append(g)
        return out


def _subtree(body: mujoco.MjsBody) -> list[mujoco.MjsBody]:
    out, todo = [], [body]
    while todo:
        b = todo.pop()
        out.append(b)
        todo.extend(b.bodies)
    return out


def check_model(path: str | Path, body: str, settings: CheckSettings | None = None) -> Report:
    """Run every check on ``body`` of the model at ``path``; raises ParameterError for a
    missing file, an unknown body, a model that does not compile in the fluid."""
    s = settings or CheckSettings()
    fm = _Model(Path(path), body, s)
    m = fm.model
    data = mujoco.MjData(m)
    mujoco.mj_forward(m, data)
    coef = [hydro.coefficients(m, data, b) for b in fm.bodies]
    volume = sum(c["volume"] for c in coef)
    mass = float(m.body_subtreemass[fm.root])
    geoms = fm.selected()
    own = fm.mujoco_volumes()
    v_mj = sum(own.values())
    runs = Runs(fm, s)
    if fm.blend:  # the volume is declared, and immersion is the CoM's blend, not the geoms'
        checks = [runs.full_buoyancy(volume)]
    else:
        checks = [
            Check(
                "volume (MuJoCo's own)",
                f"{v_mj * 1e3:.6g} L",
                f"{volume * 1e3:.6g} L",
                math.isclose(volume, v_mj, rel_tol=1e-6),
            ),
            runs.full_buoyancy(v_mj),
            runs.partial(geoms, own),
        ]
    floats = mass < s.rho_water * volume
    checks.append(runs.drop(floats, mass / s.rho_water, volume))
    for start in ("half_submerged", "dropped_1m"):
        checks.append(runs.energy(start))
    checks.extend(_densities(m, fm.bodies, [c["volume"] for c in coef], s))
    checks.append(runs.warnings())
    notes = fm.notes + _hull_notes(m, geoms) if s.open_meshes == "hull" else fm.notes
    if fm.declared:
        notes += (f"its own huauv.fluid instance {fm.declared!r}, with the attributes it "
                  "declares (terms as each run needs; its disturbance off, no force of the "
                  "water's)",)  # fmt: skip
    if fm.blend:
        notes += ("blend immersion: the volume is the declared one, and no geom-by-geom "
                  "immersion is checked",)  # fmt: skip
    return Report(str(path), body, len(fm.bodies), len(geoms), volume, mass, tuple(checks), notes)


def _hull_notes(m: mujoco.MjModel, geoms: list[int]) -> tuple[str, ...]:
    """A line per geom floated by its convex hull: the hull's volume, and what it adds to
    the volume the mesh's own faces enclose seen from the hull's centroid (the pyramids on
    its openings)."""
    out = []
    for g in geoms:
        if not fluid_sampling.mesh_is_open(m, g):
            continue
        vert, face = fluid_sampling.mesh_arrays(m, g)
        hv, centre = mesh_hull.hull_volume(vert, mesh_hull.convex_hull(vert))
        own, _ = mesh_hull.hull_volume(vert - centre, face)
        out.append(
            f"geom {geom_selection.geom_label(m, g)}: its mesh is open, floated by its convex "
            f"hull of {hv * 1e3:.4g} L, which adds {(hv - own) * 1e3:.4g} L to what its own "
            "faces enclose"
        )
    return tuple(out)


def _densities(m: mujoco.MjModel, bodies: list[int], volumes: list[float],
               s: CheckSettings) -> list[Check]:  # fmt: skip
    """A row per body in the water (``volumes``: what each displaces): its mean density, and
    why it would be outside :data:`DENSITIES`."""
    lo, hi = DENSITIES
    out = []
    for b, volume in zip(bodies, volumes, strict=True):
        name = m.body(b).name or f"#{b}"
        welded = [c for c in range(1, m.nbody) if m.body_weldid[c] == b]
        mass = float(sum(m.body_mass[c] for c in welded))
        rho = mass / volume
        found = f"{rho:.4g} kg/m^3 ({mass:.4g} kg in {volume * 1e3:.4g} L)"
        if len(welded) > 1:
            found += f", with {len(welded) - 1} welded bodies"
        ok = lo <= rho <= hi
        if not ok:
            why = ("lighter than any vehicle: its selected geoms are a bounding shape larger "
                   "than it (select the shapes of its hull: --geoms group:N or names) or its "
                   "mass is missing") if rho < lo else (
                   "denser than any vehicle: geoms are missing from the selection (--geoms "
                   "all, group:N) or its mass is too large")  # fmt: skip
            found += f": {why}; --accept-density if it is meant"
            ok = s.accept_density
        out.append(Check(f"mean density, body {name!r}", f"{lo:g} to {hi:g} kg/m^3", found, ok))
    return out


def in_the_water(
    path: str | Path,
    body: str,
    settings: CheckSettings | None = None,
    terms: str = "all",
    *,
    fluid: bool = True,
) -> tuple[mujoco.MjModel, int]:
    """The model at ``path`` as the check runs it (``body`` and its subtree in the fluid with
    ``terms``), and the qpos address of ``body``'s free joint. ``fluid=False``: the same model
    and options with the fluid taken out (MuJoCo's own step, nothing of the plugin's)."""
    fm = _Model(Path(path), body, settings or CheckSettings())
    return fm.compile(terms, fluid=fluid), fm.qadr
