"""What the huauv.fluid plugin of an mjData has worked out afresh rather than kept
(``huauv_hydro_afresh``, the library's export for tests)."""

import ctypes

import mujoco

from huauv_mj.physics.plugin_lib import lib


def afresh(data: mujoco.MjData, instance: int = 0) -> tuple[int, int, int]:
    """(its sea's evaluations, the added-mass rows it blended, the lone bodies' systems it
    factored), counted since the data was made."""
    fn = lib().huauv_hydro_afresh
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_long)]
    out = (ctypes.c_long * 3)()
    assert fn(data._address, instance, out) == 0
    return out[0], out[1], out[2]
