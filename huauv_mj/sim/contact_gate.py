"""Skip MuJoCo's collision pass while the vehicle is far from everything it could touch.

The collision pass costs about 1 µs of a 2-3 µs step of the vehicle model even with no
contact at all: a plane is never culled by the broad phase. In our scene the only static
collider is the seabed, a horizontal plane, so contact is impossible while the vehicle's
bounding sphere is more than a margin above it, with room for twice its speed over the time
ahead. :class:`ContactGate` switches ``mjDSBL_CONTACT`` on there and off near the floor:
once per log row in an open-loop run, once per table of control updates in a closed-loop
run (:func:`huauv_mj.sim.run_loops.loop_rows`), per part and table in a batch
(:mod:`huauv_mj.sim.batch_parts`: a part's model off while every live vehicle on it is far,
by the same :meth:`ContactGate.far`). No contact is ever missed
(``tests/test_hydro_paper.py``: sinking from -8 m, the vehicle comes to rest on the seabed).
For any other scene (obstacles, tilted planes, a second collidable body) the gate stays open
and never touches the flag.
"""

from __future__ import annotations

import math

import mujoco

__all__ = ["ContactGate"]

_CONTACT = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)


class ContactGate:
    """Disable contacts while ``body`` is higher than ``margin`` above every floor plane."""

    def __init__(self, model: mujoco.MjModel, body: str, margin: float = 0.5) -> None:
        self.model = model
        self.margin = margin
        self.floor: float | None = None
        self.radius = 0.0
        self._user_disabled = bool(model.opt.disableflags & _CONTACT)
        vehicle = model.body(body).id
        floors = []
        for g in range(model.ngeom):
            if not (model.geom_contype[g] or model.geom_conaffinity[g]):
                continue
            owner = int(model.geom_bodyid[g])
            if owner == vehicle:
                centre = math.sqrt(sum(float(c) ** 2 for c in model.geom_pos[g]))
                self.radius = max(self.radius, centre + float(model.geom_rbound[g]))
            elif owner == 0 and self._is_horizontal_plane(model, g):
                floors.append(float(model.geom_pos[g][2]))
            else:
                return  # something else could be touched: stay open
        if floors and self.radius > 0.0:
            self.floor = max(floors)

    @staticmethod
    def _is_horizontal_plane(model: mujoco.MjModel, g: int) -> bool:
        w, x, y, z = (float(v) for v in model.geom_quat[g])
        return int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_PLANE) and (
            abs(x) < 1e-12 and abs(y) < 1e-12 and abs(z) < 1e-12 and w > 0.0
        )

    @property
    def active(self) -> bool:
        """Whether the gate may ever switch contacts off for this model."""
        return self.floor is not None and not self._user_disabled

    def far(self, z: float, speed: float, horizon: float) -> bool:
        """Whether the vehicle at height ``z`` moving at ``speed`` cannot reach the floor
        within ``horizon`` s (the one rule, for one vehicle and for a batch's part)."""
        clearance = z - self.radius - self.floor  # type: ignore[operator]
        return clearance > self.margin + 2.0 * speed * horizon

    def allow(self, contacts: bool) -> bool:
        """Contacts on (``contacts``) or off in the model's flags; whether the flags changed."""
        opt = self.model.opt
        before = int(opt.disableflags)
        if contacts:
            opt.disableflags &= ~_CONTACT
        else:
            opt.disableflags |= _CONTACT
        return int(opt.disableflags) != before

    def update(self, z: float, speed: float, horizon: float) -> None:
        """Allow contacts if the vehicle at ``z`` could reach the floor within ``horizon`` s."""
        if self.active:
            self.allow(not self.far(z, speed, horizon))

    def restore(self) -> None:
        """Put the flag back as the model had it."""
        if self.active:
            self.model.opt.disableflags &= ~_CONTACT
