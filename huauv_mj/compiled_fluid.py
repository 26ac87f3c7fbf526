"""The fluid forces evaluated in C: :class:`CompiledFluid`, a drop-in :class:`FluidModel`."""

from __future__ import annotations

import mujoco

from huauv_mj import native
from huauv_mj.fluid import FluidModel
from huauv_mj.params import VehicleParams

__all__ = ["CompiledFluid"]


class CompiledFluid(FluidModel):
    """The same forces, evaluated by ``huauv_native.c`` (:mod:`huauv_mj.native`).

    :meth:`FluidModel.passive` stays the reference: the C code follows it term for term and
    ``tests/test_native.py`` compares the two. The logged outputs live in the C struct.
    """

    corrects_itself = True  # huauv_control applies command_changed in C

    def __init__(self, params: VehicleParams, model: mujoco.MjModel) -> None:
        self.struct = native.FluidStruct()
        super().__init__(params, model)
        p, st = params, self.struct
        st.qadr, st.vadr = self._qadr, self._vadr
        st.ctrl_ids[:] = self._ctrl_ids
        st.act_ids[:] = self._act_ids
        for name in ("buoyancy", "linear_drag", "angular_drag", "gyroscopic", "medium"):
            setattr(st, name, int(getattr(p.terms, name)))
        st.uncertainty = int(p.terms.uncertainty)
        st.dt, st.mass, st.volume, st.gravity = self._dt, p.mass, p.volume, p.gravity
        st.ix, st.iy, st.iz = p.inertia
        st.cob_offset, st.r_c, st.rho_air, st.rho_water = (
            p.cob_offset,
            p.r_c,
            p.rho_air,
            p.rho_water,
        )
        st.drag_linear[:] = p.drag_linear
        st.drag_angular[:] = p.drag_angular
        for i in range(8):
            st.rotors[i][:] = self._rotors[i]
            st.lo[i], st.hi[i] = self._ranges[i]
        st.yaw[:] = self._yaw
        st.gyro[:] = self._gyro
        st.gain[:] = self._gain
        st.reach, st.blend = self._reach, p.rotor_blend
        st.air_max, st.water_max = self._air_max, self._water_max
        st.unc_scale, st.unc_bias = p.uncertainty_scale, p.uncertainty_bias
        st.unc_amplitude, st.unc_frequency = p.uncertainty_amplitude, p.uncertainty_frequency

    @property  # type: ignore[override]
    def density(self) -> float:
        return self.struct.density

    @density.setter
    def density(self, value: float) -> None:
        self.struct.density = value

    @property  # type: ignore[override]
    def effective_thrust(self) -> list[float]:
        return self.struct.effective_thrust[:]

    @effective_thrust.setter
    def effective_thrust(self, value: list[float]) -> None:
        self.struct.effective_thrust[:] = value

    @property  # type: ignore[override]
    def disturbance(self) -> tuple[float, ...]:
        return (self.struct.disturbance,) * 6

    @disturbance.setter
    def disturbance(self, value: tuple[float, ...]) -> None:
        self.struct.disturbance = value[0]

    @property  # type: ignore[override]
    def _rot(self) -> tuple[float, ...]:
        return tuple(self.struct.rot)

    @_rot.setter
    def _rot(self, value: tuple[float, ...]) -> None:
        self.struct.rot[:] = value

    @property  # type: ignore[override]
    def _eff(self) -> tuple[float, ...]:
        return tuple(self.struct.eff)

    @_eff.setter
    def _eff(self, value: tuple[float, ...]) -> None:
        self.struct.eff[:] = value

    def command_changed(self, d: object, old: list[float], new: list[float]) -> None:
        """Nothing to do: ``huauv_control`` in C corrects the step after the control phase.

        It compares the rotor commands before and after the model's control callback and adds
        the same ``(e_i - 1)(new_i - old_i)`` terms as :meth:`FluidModel.command_changed`.
        """
