"""The ctypes mirror of the C struct in ``huauv_controller.h``.

Its size is checked against the library's on load (``huauv_controller_abi``), so a field
added on one side only fails loudly.
"""

from __future__ import annotations

import ctypes

__all__ = ["DELAY_MAX", "LOG_WIDTH", "REF_MAX", "ControllerStruct"]

REF_MAX = 256  # HUAUV_REF_MAX: control updates one table holds
DELAY_MAX = 16  # HUAUV_DELAY_MAX: the longest control delay in periods
LOG_WIDTH = 50  # HUAUV_LOG_WIDTH: the columns of a log row


def _doubles(names: str) -> list[tuple[str, type]]:
    return [(name, ctypes.c_double) for name in names.split()]


class ControllerStruct(ctypes.Structure):
    """Mirror of ``huauv_controller`` in ``huauv_controller.h`` (checked on load)."""

    _fields_ = [
        *[(name, ctypes.c_int) for name in "kind drag_measured noise delay qadr vadr".split()],
        ("ctrl_ids", ctypes.c_int * 8),
        ("act_ids", ctypes.c_int * 8),
        ("fluid_density", ctypes.c_int),
        ("fluid_disturbance", ctypes.c_int),
        ("fluid_eff", ctypes.c_int * 8),
        ("rotor_gain", ctypes.c_double * 8),
        ("ctrl_lo", ctypes.c_double * 8),
        ("ctrl_hi", ctypes.c_double * 8),
        ("mass", ctypes.c_double),
        ("inertia", ctypes.c_double * 3),
        *_doubles("volume gravity cob_offset r_c rho_air rho_water"),
        ("drag_linear", ctypes.c_double * 3),
        ("drag_angular", ctypes.c_double * 3),
        ("rotors", (ctypes.c_double * 3) * 8),
        *_doubles("reach rotor_blend max_tilt max_tilt_water a_min"),
        ("noise_sigma", ctypes.c_double * 4),
        ("pid", ((ctypes.c_double * 3) * 6) * 2),
        ("pid_limit", (ctypes.c_double * 2) * 2),
        ("chan", (ctypes.c_double * 5) * 6),
        ("ref_rate_filter", ctypes.c_double),
        ("inv", ((ctypes.c_double * 4) * 4) * 2),
        ("unit", (ctypes.c_double * 4) * 2),
        ("room", ctypes.c_double * 2),
        ("lo", ctypes.c_double * 8),
        ("hi", ctypes.c_double * 8),
        *_doubles("handover min_eff"),
        *[(name, ctypes.c_int) for name in "has_t_prev has_att_prev npending error".split()],
        ("calls", ctypes.c_long),
        ("t_prev", ctypes.c_double),
        ("int_pos", ctypes.c_double * 3),
        ("int_att", ctypes.c_double * 3),
        ("lam", ctypes.c_double * 6),
        ("e2", ctypes.c_double * 6),
        ("att_ref_prev", ctypes.c_double * 3),
        ("att_rate_ref", ctypes.c_double * 3),
        ("pending", (ctypes.c_double * 8) * DELAY_MAX),
        ("ref_count", ctypes.c_int),
        ("ref_next", ctypes.c_int),
        ("ref_time", ctypes.c_double * REF_MAX),
        ("ref", (ctypes.c_double * 10) * REF_MAX),
        ("draws", (ctypes.c_double * 12) * REF_MAX),
        ("last_ref", ctypes.c_double * 10),
        ("last_att_ref", ctypes.c_double * 3),
        ("last_wrench", ctypes.c_double * 4),
        ("last_command", ctypes.c_double * 8),
        ("gate_active", ctypes.c_int),
        *_doubles("gate_floor gate_radius gate_margin gate_horizon"),
        *[(name, ctypes.c_int) for name in "log_every log_phase log_rows".split()],
        ("log", (ctypes.c_double * LOG_WIDTH) * REF_MAX),
    ]
