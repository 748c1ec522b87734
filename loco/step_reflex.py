"""The executive's stepping reflex: Stand → Walk in place when a push cannot be stood out.

A standing robot whose instantaneous capture point (Pratt et al. 2006, linear inverted
pendulum: ξ = p + v √(z / g)) lies outside its feet cannot stop without stepping, whatever
its ID-QP does; the planner cannot offer a step either, because no identified S holds
these sliding states (Walk's was identified from walking and walking-kick starts only).
Without the reflex, a large sideways kick that puts the capture point outside the feet
makes Stand slide to a joint stop; the fallback damps, the robot comes to rest on its
side and Land rolls it over.

The reflex is *not* certified: Walk starts outside its S. It is logged as such
(``step_reflex`` events) and can be turned off (``ExecutiveConfig.step_reflex_m = None``).
"""

from __future__ import annotations

import math

import numpy as np

from control.kinematics import quat_to_matrix, quat_to_rpy

GRAVITY_MPS2 = 9.81
#: Walk must run this long (about one trot period) before the reflex hands back (s).
MIN_STEP_S = 0.3
#: The reflex fires only below this tilt (rad): past it the robot is falling, not sliding.
MAX_TILT_RAD = math.radians(20.0)


def tilt_rad(q: np.ndarray) -> float:
    """Angle (rad) between the trunk's z axis and the world's (q: (19,), quaternion xyzw)."""
    c = 1.0 - 2.0 * (q[3] * q[3] + q[4] * q[4])
    return math.acos(max(-1.0, min(1.0, c)))


def capture_point_margin_m(
    q: np.ndarray, v: np.ndarray, foot_pos_world: np.ndarray, ground_z_m: float
) -> float:
    """Distance (m) of the capture point inside the feet's bounding box in the heading frame
    (negative: outside). q (19,) with quaternion xyzw, v (18,) with the base's linear
    velocity in the body frame, foot_pos_world (4, 3)."""
    R = quat_to_matrix(q[3], q[4], q[5], q[6])
    vw0 = R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2]  # world velocity, x and y
    vw1 = R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2]
    yaw = float(quat_to_rpy(q[3], q[4], q[5], q[6])[2])
    c, s = math.cos(yaw), math.sin(yaw)
    omega0 = math.sqrt(max(q[2] - ground_z_m, 0.05) / GRAVITY_MPS2)
    cp_f = omega0 * (c * vw0 + s * vw1)  # heading frame, relative to the base (m)
    cp_l = omega0 * (-s * vw0 + c * vw1)
    lo_f = lo_l = math.inf
    hi_f = hi_l = -math.inf
    for i in range(foot_pos_world.shape[0]):
        dx = foot_pos_world[i, 0] - q[0]
        dy = foot_pos_world[i, 1] - q[1]
        f = c * dx + s * dy
        lat = -s * dx + c * dy
        lo_f, hi_f = min(lo_f, f), max(hi_f, f)
        lo_l, hi_l = min(lo_l, lat), max(hi_l, lat)
    return float(min(hi_f - cp_f, cp_f - lo_f, hi_l - cp_l, cp_l - lo_l))
