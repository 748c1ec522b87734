"""Analytic kinematics of a quadruped with 3-DOF legs, written once against ``ops``
(NumPy or CasADi).

Pinocchio has no CasADi bindings in this wheel, so the planner-side math (setpoints and
safe-set margins, which the refinement NLP differentiates) uses these closed forms; the
link offsets (:class:`LegGeometry`) come from the pinocchio model and the
tests check every function against pinocchio.

Conventions: rotations are nested 3×3 lists of scalars (so they work in both backends);
quaternions are (x, y, z, w); roll-pitch-yaw angles (θx, θy, θz) compose as
R = Rz(θz) Ry(θy) Rx(θx). Leg joint angles are (hip, thigh, calf) in rad.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mp_ompl.ops import NUMPY, Ops, Scalar

Mat3 = list[list[Any]]
Vec3 = tuple[Any, Any, Any]


@dataclass(frozen=True)
class LegGeometry:
    """Link offsets of a quadruped's 3-DOF legs (m), read from its pinocchio model by
    :class:`control.model.Robot`.

    Each leg: a hip (abduction) joint about the base x axis at ``hip_offsets_base[i]``; the
    thigh joint about y, ``abduction_offsets_m[i]`` along the hip frame's y; the calf
    joint about y, ``thigh_length_m`` below the thigh joint; the foot ``calf_length_m``
    below the calf joint.

    Attributes:
        hip_offsets_base: (4, 3) hip joint positions in the base frame, LEG_NAMES order.
        abduction_offsets_m: (4,) signed y offset of the thigh joint (+ left legs).
        thigh_length_m: thigh length.
        calf_length_m: calf length (to the foot sphere centre).
        foot_radius_m: radius of the foot sphere.
    """

    hip_offsets_base: tuple[tuple[float, float, float], ...]
    abduction_offsets_m: tuple[float, ...]
    thigh_length_m: float
    calf_length_m: float
    foot_radius_m: float

    @property
    def hips(self) -> np.ndarray:
        """(4, 3) hip positions in the base frame (m)."""
        return np.array(self.hip_offsets_base)

    @property
    def nominal_feet_base(self) -> np.ndarray:
        """(4, 2) xy of the feet straight under the thigh joints, base frame (m)."""
        out = self.hips[:, :2].copy()
        out[:, 1] += np.array(self.abduction_offsets_m)
        return out


def rpy_to_matrix(roll: Scalar, pitch: Scalar, yaw: Scalar, ops: Ops = NUMPY) -> Mat3:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (rad) as a nested 3×3 list."""
    cr, sr = ops.cos(roll), ops.sin(roll)
    cp, sp = ops.cos(pitch), ops.sin(pitch)
    cy, sy = ops.cos(yaw), ops.sin(yaw)
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


def quat_to_matrix(qx: Scalar, qy: Scalar, qz: Scalar, qw: Scalar) -> Mat3:
    """Rotation matrix of a unit quaternion (x, y, z, w) as a nested 3×3 list."""
    return [
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ]


def quat_to_rpy(qx: Scalar, qy: Scalar, qz: Scalar, qw: Scalar, ops: Ops = NUMPY) -> Vec3:
    """(roll, pitch, yaw) (rad) of a unit quaternion (x, y, z, w); pitch in [-π/2, π/2]."""
    roll = ops.atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    s = 2 * (qw * qy - qz * qx)
    pitch = ops.asin(ops.fmin(ops.fmax(s, -1.0), 1.0))
    yaw = ops.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    return roll, pitch, yaw


def rpy_to_quat(roll: Scalar, pitch: Scalar, yaw: Scalar, ops: Ops = NUMPY) -> tuple:
    """Quaternion (x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll) (rad)."""
    cr, sr = ops.cos(0.5 * roll), ops.sin(0.5 * roll)
    cp, sp = ops.cos(0.5 * pitch), ops.sin(0.5 * pitch)
    cy, sy = ops.cos(0.5 * yaw), ops.sin(0.5 * yaw)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def rpy_rates_to_body_omega(rpy: Sequence[Scalar], rpy_dot: Sequence[Scalar], ops: Ops = NUMPY):
    """Angular velocity in the base frame (rad/s) from roll-pitch-yaw rates (rad/s)."""
    roll, pitch = rpy[0], rpy[1]
    cr, sr = ops.cos(roll), ops.sin(roll)
    cp, sp = ops.cos(pitch), ops.sin(pitch)
    dr, dp, dy = rpy_dot
    return (dr - sp * dy, cr * dp + sr * cp * dy, -sr * dp + cr * cp * dy)


def matvec(R: Mat3, p: Sequence[Scalar]) -> Vec3:
    """R p."""
    return tuple(R[i][0] * p[0] + R[i][1] * p[1] + R[i][2] * p[2] for i in range(3))  # type: ignore[return-value]


def mat_t_vec(R: Mat3, p: Sequence[Scalar]) -> Vec3:
    """Rᵀ p."""
    return tuple(R[0][i] * p[0] + R[1][i] * p[1] + R[2][i] * p[2] for i in range(3))  # type: ignore[return-value]


def leg_forward(leg: int, q_leg: Sequence[Scalar], geom: LegGeometry, ops: Ops = NUMPY) -> Vec3:
    """Foot position (m) in the base frame of leg ``leg`` (LEG_NAMES index) at joints q_leg."""
    q0, q1, q2 = q_leg[0], q_leg[1], q_leg[2]
    l1, l2 = geom.thigh_length_m, geom.calf_length_m
    d = geom.abduction_offsets_m[leg]
    hx, hy, hz = geom.hip_offsets_base[leg]
    # Sagittal-plane position of the foot in the hip frame (after the abduction offset).
    x_s = -l1 * ops.sin(q1) - l2 * ops.sin(q1 + q2)
    z_s = -l1 * ops.cos(q1) - l2 * ops.cos(q1 + q2)
    c0, s0 = ops.cos(q0), ops.sin(q0)
    return (hx + x_s, hy + d * c0 - z_s * s0, hz + d * s0 + z_s * c0)


def leg_inverse(leg: int, foot_base: Sequence[Scalar], geom: LegGeometry, ops: Ops = NUMPY) -> Vec3:
    """Joints (hip, thigh, calf) (rad) placing leg ``leg``'s foot at ``foot_base`` (m).

    The A1's working branch: knee backward (calf < 0) and the foot below the thigh joint
    in the leg's plane (every stance and swing pose; a foot raised above its hip has a
    second solution this does not return). Out-of-reach targets are projected onto
    the reachable shell (the arguments of sqrt/acos are clamped) so that the result stays
    finite and smooth inside the workspace; callers that need exactness check reach first.
    """
    l1, l2 = geom.thigh_length_m, geom.calf_length_m
    d = geom.abduction_offsets_m[leg]
    hx, hy, hz = geom.hip_offsets_base[leg]
    px, py, pz = foot_base[0] - hx, foot_base[1] - hy, foot_base[2] - hz
    # Abduction: (py, pz) = Rx(q0) (d, z_s) with z_s < 0 the sagittal height.
    z_s = -ops.sqrt(ops.fmax(py * py + pz * pz - d * d, 1e-8))
    q0 = ops.atan2(pz, py) - ops.atan2(z_s, d)
    q0 = ops.atan2(ops.sin(q0), ops.cos(q0))  # the difference of two angles: wrap it
    # Sagittal 2-link: a = -x_s, b = -z_s measured from the downward axis.
    a, b = -px, -z_s
    r_sq = a * a + b * b
    cos_knee = (r_sq - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    q2 = -ops.acos(ops.fmin(ops.fmax(cos_knee, -1.0 + 1e-9), 1.0 - 1e-9))
    q1 = ops.atan2(a, b) - ops.atan2(l2 * ops.sin(q2), l1 + l2 * ops.cos(q2))
    return q0, q1, q2


def feet_base(q_joints: Sequence[Scalar], geom: LegGeometry, ops: Ops = NUMPY) -> list[Vec3]:
    """Foot positions (4 × 3, m) in the base frame for the 12 joint angles (rad)."""
    return [leg_forward(i, q_joints[3 * i : 3 * i + 3], geom, ops) for i in range(4)]


def feet_world(q: Sequence[Scalar], geom: LegGeometry, ops: Ops = NUMPY) -> list[Vec3]:
    """Foot positions (4 × 3, m) in the world for the full configuration q (19,)."""
    R = quat_to_matrix(q[3], q[4], q[5], q[6])
    out = []
    for i in range(4):
        fb = leg_forward(i, [q[7 + 3 * i], q[8 + 3 * i], q[9 + 3 * i]], geom, ops)
        r = matvec(R, fb)
        out.append((q[0] + r[0], q[1] + r[1], q[2] + r[2]))
    return out


def rpy_rows(q: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw (n, 3) (rad) of the base quaternions (x, y, z, w) of q rows (n, nq):
    :func:`quat_to_rpy`, vectorised."""
    return np.stack(quat_to_rpy(q[:, 3], q[:, 4], q[:, 5], q[:, 6]), axis=1)


def world_velocity_rows(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Base linear velocity in the world (n, 3) (m/s) from pinocchio's base-frame v rows."""
    R = np.moveaxis(np.array(quat_to_matrix(q[:, 3], q[:, 4], q[:, 5], q[:, 6])), 2, 0)
    return np.einsum("nij,nj->ni", R, v[:, 0:3])


def tilt_rows(q: np.ndarray) -> np.ndarray:
    """Angle (n,) between the trunk's z axis and the world's (rad), of q rows (n, nq)."""
    return np.arccos(np.clip(1.0 - 2.0 * (q[:, 3] ** 2 + q[:, 4] ** 2), -1.0, 1.0))


def heading_speed_rows(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Forward speed (n,) in the heading frame (m/s), of q rows (n, nq) and base-frame v
    rows (n, nv)."""
    v_world = world_velocity_rows(q, v)
    yaw = rpy_rows(q)[:, 2]
    return np.cos(yaw) * v_world[:, 0] + np.sin(yaw) * v_world[:, 1]
