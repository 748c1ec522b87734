"""The argument boxes Ξ of Stand and Walk, with bounds derived from the leg kinematics.

Design choices fix the attitude and speed ranges; the height range then follows from
the kinematics: h is admitted when, at every corner of the other arguments' box, every
leg reaches its foot with joints at least ``JOINT_MARGIN_RAD`` inside their limits and a
hip-to-foot distance at most ``REACH_FRACTION`` of the leg's length (a straight leg is
singular and cannot push). The search is a scan in 1 mm steps from the nominal height
(the box is kinematically feasible everywhere inside, since the feasible heights at each
corner form one interval).
"""

from __future__ import annotations

import itertools
from functools import cache

import numpy as np

from control.kinematics import leg_inverse, mat_t_vec, rpy_to_matrix
from control.model import FOOT_RADIUS_M, LegGeometry, a1_model
from mp_ompl.arguments import ArgumentBox

#: Joint-limit margin every pose inside Ξ keeps (rad).
JOINT_MARGIN_RAD = 0.1
#: Largest hip-to-foot distance as a fraction of thigh + calf.
REACH_FRACTION = 0.9
#: Stand's attitude box (rad): design choice.
STAND_ROLL_RAD = 0.2
STAND_PITCH_RAD = 0.22
STAND_YAW_RAD = 0.2
#: Walk's command box: design choice (m/s, m/s, rad/s).
WALK_VX_MPS = 0.4
WALK_VY_MPS = 0.25
WALK_WZ_RADPS = 0.6
#: Walk's swing: foot lift (m) and the largest step offset from the hip (m), which the
#: Raibert law gives at the fastest command (see control.controllers.walk).
WALK_SWING_HEIGHT_M = 0.07
WALK_STEP_OFFSET_X_M = 0.10
WALK_STEP_OFFSET_Y_M = 0.07
#: Scan range and step of the height search (m).
_H_SCAN = (0.08, 0.45, 0.001)


def pose_feasible(
    geom: LegGeometry,
    q_min: np.ndarray,
    q_max: np.ndarray,
    base_pos: np.ndarray,
    rpy: tuple[float, float, float],
    feet_world: np.ndarray,
) -> bool:
    """Whether every foot (4, 3) (world, m) is reachable from the base pose with margins."""
    R = rpy_to_matrix(*rpy)
    reach = REACH_FRACTION * (geom.thigh_length_m + geom.calf_length_m)
    for i in range(4):
        fb = np.array(mat_t_vec(R, feet_world[i] - base_pos))
        rel = fb - np.array(geom.hip_offsets_base[i])
        d = geom.abduction_offsets_m[i]
        if rel[1] ** 2 + rel[2] ** 2 - d * d <= 0.0:
            return False
        sagittal = np.sqrt(rel[0] ** 2 + rel[1] ** 2 + rel[2] ** 2 - d * d)
        if sagittal > reach:
            return False
        q = np.array(leg_inverse(i, fb, geom))
        lo, hi = q_min[3 * i : 3 * i + 3], q_max[3 * i : 3 * i + 3]
        if (q < lo + JOINT_MARGIN_RAD).any() or (q > hi - JOINT_MARGIN_RAD).any():
            return False
    return True


def _height_interval(feasible_at) -> tuple[float, float]:
    lo, hi, step = _H_SCAN
    heights = np.arange(lo, hi + step / 2, step)
    ok = np.array([feasible_at(h) for h in heights])
    if not ok.any():
        raise RuntimeError("no feasible height: kinematic derivation failed")
    idx = np.flatnonzero(ok)
    # one interval: check contiguity, the box claim relies on it
    if idx[-1] - idx[0] + 1 != idx.size:
        raise RuntimeError("feasible heights are not one interval")
    return float(np.round(heights[idx[0]], 3)), float(np.round(heights[idx[-1]], 3))


@cache
def stand_height_range_m() -> tuple[float, float]:
    """[h_min, h_max] (m) of Stand: feasible at all 8 attitude corners, feet at the nominal
    stance footprint (under the thigh joints)."""
    robot = a1_model()
    geom = robot.geometry
    feet = np.zeros((4, 3))
    feet[:, :2] = geom.nominal_feet_base
    feet[:, 2] = FOOT_RADIUS_M
    corners = list(
        itertools.product(
            (-STAND_ROLL_RAD, STAND_ROLL_RAD),
            (-STAND_PITCH_RAD, STAND_PITCH_RAD),
            (-STAND_YAW_RAD, STAND_YAW_RAD),
        )
    )

    def feasible(h: float) -> bool:
        base = np.array([0.0, 0.0, h])
        return all(pose_feasible(geom, robot.q_min, robot.q_max, base, c, feet) for c in corners)

    return _height_interval(feasible)


@cache
def walk_height_range_m() -> tuple[float, float]:
    """[h_min, h_max] (m) of Walk: level trunk; every foot reachable at the step offsets
    (±x, ±y around the nominal footprint) on the ground and at the swing apex."""
    robot = a1_model()
    geom = robot.geometry
    nominal = geom.nominal_feet_base
    offsets = list(
        itertools.product(
            (-WALK_STEP_OFFSET_X_M, WALK_STEP_OFFSET_X_M),
            (-WALK_STEP_OFFSET_Y_M, WALK_STEP_OFFSET_Y_M),
            (0.0, WALK_SWING_HEIGHT_M),
        )
    )

    def feasible(h: float) -> bool:
        base = np.array([0.0, 0.0, h])
        for dx, dy, dz in offsets:
            feet = np.zeros((4, 3))
            feet[:, 0] = nominal[:, 0] + dx
            feet[:, 1] = nominal[:, 1] + dy
            feet[:, 2] = FOOT_RADIUS_M + dz
            if not pose_feasible(geom, robot.q_min, robot.q_max, base, (0.0, 0.0, 0.0), feet):
                return False
        return True

    return _height_interval(feasible)


def _stand_args() -> ArgumentBox:
    h_lo, h_hi = stand_height_range_m()
    return ArgumentBox(
        ("h", "theta_x", "theta_y", "theta_z"),
        (h_lo, -STAND_ROLL_RAD, -STAND_PITCH_RAD, -STAND_YAW_RAD),
        (h_hi, STAND_ROLL_RAD, STAND_PITCH_RAD, STAND_YAW_RAD),
        ("m", "rad", "rad", "rad"),
    )


def _walk_args() -> ArgumentBox:
    h_lo, h_hi = walk_height_range_m()
    return ArgumentBox(
        ("h", "vx", "vy", "wz"),
        (h_lo, -WALK_VX_MPS, -WALK_VY_MPS, -WALK_WZ_RADPS),
        (h_hi, WALK_VX_MPS, WALK_VY_MPS, WALK_WZ_RADPS),
        ("m", "m/s", "m/s", "rad/s"),
    )


#: Ξ of Stand: h (m), θx, θy, θz (rad).
STAND_ARGS: ArgumentBox = _stand_args()
#: Ξ of Walk: h (m), vx, vy (m/s, heading frame), wz (rad/s).
WALK_ARGS: ArgumentBox = _walk_args()
