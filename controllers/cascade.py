"""The cascade's middle step: a desired acceleration becomes a thrust and a tilt reference.

Both PID and backstepping produce, from their position/altitude loops, the accelerations that
the thrust must supply, (T_p, T_q, T_r) in the paper's notation (eq. 3 with T_r =
(T1/m) cos(alpha) cos(beta)). Inverting eq. 3:

    a_x cos(g) + a_y sin(g) = (T/m) cos(a) sin(b)
    a_x sin(g) - a_y cos(g) = (T/m) sin(a)
    a_z                     = (T/m) cos(a) cos(b)

gives beta_ref = atan((a_x cos g + a_y sin g) / a_z) and alpha_ref =
asin((a_x sin g - a_y cos g) / |a|). The tilt is computed for an upward thrust with
``a_z >= a_min`` and limited to ``max_tilt``. When the vertical demand falls below
``a_min`` the tilt is faded out, since a downward (screw) thrust would reverse the lateral
effect. The total thrust is m a_z / (cos(alpha) cos(beta)) with the *measured* angles, so
the altitude loop sees exactly the acceleration it asked for; it may be negative (the screws
are bidirectional; the allocation saturates what a layer cannot give).
"""

from __future__ import annotations

import math

from huauv_mj.core.jit import jitable

__all__ = ["A_MIN", "MAX_TILT_AIR", "MAX_TILT_WATER", "TILT_FLOOR", "thrust_and_tilt"]


A_MIN = 0.5  # m/s^2: the vertical demand below which the tilt fades out
TILT_FLOOR = 0.5  # the least cos(alpha) cos(beta) the thrust is divided by (60 deg of tilt)
MAX_TILT_AIR = math.radians(35.0)  # the tilt reference's limit in air
MAX_TILT_WATER = math.radians(20.0)  # and underwater, where lateral authority is small


@jitable
def thrust_and_tilt(
    ax: float,
    ay: float,
    az: float,
    yaw: float,
    alpha: float,
    beta: float,
    mass: float,
    max_tilt: float,
    a_min: float = A_MIN,
) -> tuple[float, float, float]:
    """Return (thrust [N], alpha_ref, beta_ref) for desired accelerations (ax, ay, az) at
    the measured roll ``alpha`` and pitch ``beta``."""
    fade = az / a_min
    fade = 0.0 if fade < 0.0 else (1.0 if fade > 1.0 else fade)
    az_up = az if az > a_min else a_min
    if yaw == 0.0:
        fwd, side = ax, -ay
    else:
        cg, sg = math.cos(yaw), math.sin(yaw)
        fwd, side = ax * cg + ay * sg, ax * sg - ay * cg
    b_ref = math.atan(fwd / az_up)
    # |side| < norm always, so asin's argument is in range
    a_ref = math.asin(side / math.sqrt(fwd * fwd + side * side + az_up * az_up))
    b_ref = fade * (max_tilt if b_ref > max_tilt else (-max_tilt if b_ref < -max_tilt else b_ref))
    a_ref = fade * (max_tilt if a_ref > max_tilt else (-max_tilt if a_ref < -max_tilt else a_ref))
    tilt = math.cos(alpha) * math.cos(beta)
    return mass * az / (tilt if tilt > TILT_FLOOR else TILT_FLOOR), a_ref, b_ref
