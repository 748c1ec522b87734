"""Reference plans of the primitives, written once against ``ops``.

A controller evaluates its plan with NumPy at ``reset`` and samples it each tick; the
primitive's setpoint x*(x0, ξ, t) evaluates the same functions with either backend, so
what the planner predicts is what the controller tracks.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

from control.kinematics import LegGeometry, feet_world, matvec, quat_to_rpy, rpy_to_matrix
from control.model import GRAVITY_MPS2, Robot
from mp_ompl.ops import NUMPY, Ops, Scalar


def wrap_angle(a: Scalar, ops: Ops = NUMPY) -> Scalar:
    """a wrapped to (-π, π] (rad)."""
    return ops.atan2(ops.sin(a), ops.cos(a))


class SupportPolygon(NamedTuple):
    """The feet of a configuration: their centroid (m), heading (rad), ground height (m)."""

    centroid_x: Scalar
    centroid_y: Scalar
    heading: Scalar
    ground_z: Scalar


def support_polygon(q: Sequence[Scalar], geom: LegGeometry, ops: Ops = NUMPY) -> SupportPolygon:
    """Support polygon of configuration q (19,): feet centroid, the heading of the line from
    the rear feet's midpoint to the front feet's, and the ground under the feet (mean foot
    centre height minus the foot radius)."""
    feet = feet_world(q, geom, ops)
    cx = 0.25 * (feet[0][0] + feet[1][0] + feet[2][0] + feet[3][0])
    cy = 0.25 * (feet[0][1] + feet[1][1] + feet[2][1] + feet[3][1])
    gz = 0.25 * (feet[0][2] + feet[1][2] + feet[2][2] + feet[3][2]) - geom.foot_radius_m
    dx = 0.5 * (feet[0][0] + feet[1][0] - feet[2][0] - feet[3][0])
    dy = 0.5 * (feet[0][1] + feet[1][1] - feet[2][1] - feet[3][1])
    return SupportPolygon(cx, cy, ops.atan2(dy, dx), gz)


def diagonal_pair_heights(feet: Sequence[Sequence[Scalar]]) -> tuple[Scalar, Scalar]:
    """Mean foot centre height (m) of each diagonal pair, (FL + RR, FR + RL) / 2, from the
    feet's world positions (4 × 3, leg order)."""
    return 0.5 * (feet[0][2] + feet[3][2]), 0.5 * (feet[1][2] + feet[2][2])


def stance_ground_z(q: Sequence[Scalar], geom: LegGeometry, ops: Ops = NUMPY) -> Scalar:
    """The ground height (m) under the lower diagonal pair of configuration q (19,): that
    pair's mean foot centre height minus the foot radius.

    A trot has one pair in the air; the mean over all four feet (:func:`support_polygon`)
    would put the ground halfway up the swinging feet.
    """
    pair_a, pair_b = diagonal_pair_heights(feet_world(q, geom, ops))
    return ops.fmin(pair_a, pair_b) - geom.foot_radius_m


class TrunkPlan(NamedTuple):
    """A cubic trunk motion from rest at (p0, rpy0) to rest at (p1, rpy1) in ``duration_s``.

    Positions world (m), roll-pitch-yaw (rad), duration (s).
    """

    p0: tuple[Any, Any, Any]
    rpy0: tuple[Any, Any, Any]
    p1: tuple[Any, Any, Any]
    rpy1: tuple[Any, Any, Any]
    duration_s: Scalar


def stand_plan(
    q0: Sequence[Scalar], xi: Sequence[Scalar], robot: Robot, ops: Ops = NUMPY
) -> TrunkPlan:
    """Stand's trunk plan from configuration q0 (19,) for ξ = (h, θx, θy, θz).

    The goal: base origin h (m) above the ground under the feet, roll θx and pitch θy (rad),
    yaw θz (rad) relative to the support polygon's heading, and the centre of mass above
    the feet's centroid; the feet stay where they are.
    """
    h, th_x, th_y, th_z = xi[0], xi[1], xi[2], xi[3]
    poly = support_polygon(q0, robot.geometry, ops)
    roll0, pitch0, yaw0 = quat_to_rpy(q0[3], q0[4], q0[5], q0[6], ops)
    yaw1 = yaw0 + wrap_angle(poly.heading + th_z - yaw0, ops)
    R1 = rpy_to_matrix(th_x, th_y, yaw1, ops)
    com = matvec(R1, robot.com_offset_base)
    p1 = (poly.centroid_x - com[0], poly.centroid_y - com[1], poly.ground_z + h)
    p0 = (q0[0], q0[1], q0[2])
    timing = robot.params.stand
    duration = timing.min_duration_s
    for a, b in zip(p0, p1, strict=True):
        duration = ops.fmax(duration, ops.fabs(b - a) / timing.linear_speed_mps)
    for a, b in zip((roll0, pitch0, yaw0), (th_x, th_y, yaw1), strict=True):
        duration = ops.fmax(duration, ops.fabs(b - a) / timing.angular_speed_radps)
    return TrunkPlan(p0, (roll0, pitch0, yaw0), p1, (th_x, th_y, yaw1), duration)


def ballistic_touchdown_s(z0: Scalar, vz0: Scalar, z_td: Scalar, ops: Ops = NUMPY) -> Scalar:
    """Time (s) for a body at height z0 (m) moving up at vz0 (m/s) to fall to z_td (m);
    about 0 when it starts below z_td at rest. The 1e-12 (m²/s²) under the root keeps its
    gradient finite there (a resting robot: vz0 = 0, no drop); it shifts the time by
    at most 1e-7 s."""
    drop = ops.fmax(z0 - z_td, 0.0)
    return (vz0 + ops.sqrt(vz0 * vz0 + 2.0 * GRAVITY_MPS2 * drop + 1e-12)) / GRAVITY_MPS2
