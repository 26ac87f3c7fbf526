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

__all__ = ["thrust_and_tilt"]


def thrust_and_tilt(
    acc: tuple[float, float, float],
    yaw: float,
    euler: tuple[float, float, float],
    mass: float,
    max_tilt: float,
    a_min: float = 0.5,
) -> tuple[float, float, float]:
    """Return (thrust [N], alpha_ref, beta_ref) for desired accelerations ``acc``."""
    ax, ay, az = acc
    fade = az / a_min
    fade = 0.0 if fade < 0.0 else (1.0 if fade > 1.0 else fade)
    az_up = az if az > a_min else a_min
    if yaw == 0.0:
        fwd, side = ax, -ay
    else:
        cg, sg = math.cos(yaw), math.sin(yaw)
        fwd, side = ax * cg + ay * sg, ax * sg - ay * cg
    beta = math.atan(fwd / az_up)
    # |side| < norm always, so asin's argument is in range
    alpha = math.asin(side / math.sqrt(fwd * fwd + side * side + az_up * az_up))
    beta = fade * (max_tilt if beta > max_tilt else (-max_tilt if beta < -max_tilt else beta))
    alpha = fade * (max_tilt if alpha > max_tilt else (-max_tilt if alpha < -max_tilt else alpha))
    a, b, _ = euler
    tilt = math.cos(a) * math.cos(b)
    return mass * az / (tilt if tilt > 0.5 else 0.5), alpha, beta
