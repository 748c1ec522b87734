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
from typing import TYPE_CHECKING

import numpy as np

from control.kinematics import leg_inverse, mat_t_vec, rpy_to_matrix
from control.model import LegGeometry
from mp_ompl.arguments import ArgumentBox
from mp_ompl.errors import SolverError

if TYPE_CHECKING:
    from control.model import Robot

#: Scan range and step of the height search (m).
_H_SCAN = (0.08, 0.45, 0.001)


def pose_feasible(
    robot: Robot,
    base_pos: np.ndarray,
    rpy: tuple[float, float, float],
    feet_world: np.ndarray,
) -> bool:
    """Whether every foot (4, 3) (world, m) is reachable from the base pose with margins
    (``robot.params.joint_margin_rad`` inside the limits, ``reach_fraction`` of the leg)."""
    geom: LegGeometry = robot.geometry
    margin = robot.params.joint_margin_rad
    R = rpy_to_matrix(*rpy)
    reach = robot.params.reach_fraction * (geom.thigh_length_m + geom.calf_length_m)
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
        lo, hi = robot.q_min[3 * i : 3 * i + 3], robot.q_max[3 * i : 3 * i + 3]
        if (q < lo + margin).any() or (q > hi - margin).any():
            return False
    return True


def _height_interval(feasible_at) -> tuple[float, float]:
    lo, hi, step = _H_SCAN
    heights = np.arange(lo, hi + step / 2, step)
    ok = np.array([feasible_at(h) for h in heights])
    if not ok.any():
        raise SolverError("height scan", "no feasible height: kinematic derivation failed")
    idx = np.flatnonzero(ok)
    # one interval: check contiguity, the box claim relies on it
    if idx[-1] - idx[0] + 1 != idx.size:
        raise SolverError("height scan", "feasible heights are not one interval")
    return float(np.round(heights[idx[0]], 3)), float(np.round(heights[idx[-1]], 3))


def stand_height_range_m(robot: Robot) -> tuple[float, float]:
    """[h_min, h_max] (m) of Stand: feasible at all 8 attitude corners, feet at the nominal
    stance footprint (under the thigh joints)."""
    geom = robot.geometry
    feet = np.zeros((4, 3))
    feet[:, :2] = geom.nominal_feet_base
    feet[:, 2] = robot.foot_radius_m
    r, p, y = robot.params.stand_attitude_rad
    corners = list(itertools.product((-r, r), (-p, p), (-y, y)))

    def feasible(h: float) -> bool:
        base = np.array([0.0, 0.0, h])
        return all(pose_feasible(robot, base, c, feet) for c in corners)

    return _height_interval(feasible)


def walk_height_range_m(robot: Robot) -> tuple[float, float]:
    """[h_min, h_max] (m) of Walk: level trunk; every foot reachable at the step offsets
    (±x, ±y around the nominal footprint) on the ground and at the swing apex."""
    nominal = robot.geometry.nominal_feet_base
    ox, oy = robot.params.walk_step_offset_m
    offsets = list(itertools.product((-ox, ox), (-oy, oy), (0.0, robot.params.walk_swing_height_m)))

    def feasible(h: float) -> bool:
        base = np.array([0.0, 0.0, h])
        for dx, dy, dz in offsets:
            feet = np.zeros((4, 3))
            feet[:, 0] = nominal[:, 0] + dx
            feet[:, 1] = nominal[:, 1] + dy
            feet[:, 2] = robot.foot_radius_m + dz
            if not pose_feasible(robot, base, (0.0, 0.0, 0.0), feet):
                return False
        return True

    return _height_interval(feasible)


def stand_args(robot: Robot) -> ArgumentBox:
    """Ξ of Stand: h (m), θx, θy, θz (rad) (use ``robot.stand_args``: cached)."""
    h_lo, h_hi = stand_height_range_m(robot)
    r, p, y = robot.params.stand_attitude_rad
    return ArgumentBox(
        ("h", "theta_x", "theta_y", "theta_z"),
        (h_lo, -r, -p, -y),
        (h_hi, r, p, y),
        ("m", "rad", "rad", "rad"),
    )


def walk_args(robot: Robot) -> ArgumentBox:
    """Ξ of Walk: h (m), vx, vy (m/s, heading frame), wz (rad/s) (``robot.walk_args``)."""
    h_lo, h_hi = walk_height_range_m(robot)
    vx, vy, wz = robot.params.walk_command
    return ArgumentBox(
        ("h", "vx", "vy", "wz"),
        (h_lo, -vx, -vy, -wz),
        (h_hi, vx, vy, wz),
        ("m", "m/s", "m/s", "rad/s"),
    )
