"""Walk (Ξ = h, vx, vy, wz): trot with the ID-QP on the stance pair."""

from __future__ import annotations

import numpy as np

from control.controllers.walk import WALK_RAMP_S, WalkController
from control.kinematics import leg_inverse, quat_to_rpy, rpy_rows, world_velocity_rows
from control.model import Robot, default_robot
from control.plans import support_polygon
from control.primitives.base import (
    A1Primitive,
    contact_set,
    full_state,
    limits_set,
    rms,
    trunk_set,
)
from control.spline import cubic_hermite
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector
from mp_ompl.sets import Intersection


def sinc(u: Scalar, ops: Ops) -> Scalar:
    """sin(u)/u, smooth through 0."""
    small = ops.fabs(u) < 1e-4
    safe = ops.if_else(small, 1.0, u)
    return ops.if_else(small, 1.0 - u * u / 6.0, ops.sin(safe) / safe)


def walk_joints(robot: Robot, h: Scalar, ops: Ops) -> list[Scalar]:
    """Joints (12,) with the feet under the thigh joints, trunk level at height h (m)."""
    geom = robot.geometry
    nominal = geom.nominal_feet_base
    out: list[Scalar] = []
    for i in range(4):
        foot = (nominal[i, 0], nominal[i, 1], geom.foot_radius_m - h)
        out.extend(leg_inverse(i, foot, geom, ops))
    return out


class WalkPrimitive(A1Primitive):
    """Walk: trot at (vx, vy) (m/s, heading frame) turning at wz (rad/s), trunk at h (m).

    Setpoint x*(x0, ξ, t): level trunk, yaw0 + wz t, planar position x0 + the closed-form
    integral of the commanded velocity, height from x0's to h above the ground under x0's
    feet on the controller's 0.5 s cubic; joints at the nominal stance for h (the gait's
    mean), velocities the command. Deviation weights ignore the planar position, the
    quaternion (the trunk's tilt is bounded by S instead; the yaw lags the ramp) and
    the joints (they oscillate with the gait).

    Safe set C: joint limits ∩ both feet of one diagonal pair within 1 cm of the ground
    (the stance pair; the schedule's phase is not part of x).
    Safe RoA S (estimate): C ∩ tilt <= 0.2 rad, base velocity within 0.3 m/s of the
    command, |ω| <= 1 rad/s, joint speeds <= 8 rad/s, base height within h_min - 0.02 and
    h_max + 0.04 of the ground. Justification (measured, tests/control): from standing at
    rest (0.268 m) every tested command walks 10 s without a fall or QP failure.
    Convergence: α = 2 /s, M = 2 (the velocity settles within ~1 s of the 0.5 s ramp).
    """

    controller_class = WalkController
    controller_options = ("solver",)

    def tracking_errors(self, xi, controller, t_s, q, v) -> dict[str, float]:
        """h (m, above the controller's ground), vx, vy (m/s, heading frame), wz (rad/s)."""
        rpy = rpy_rows(q)
        cy, sy = np.cos(rpy[:, 2]), np.sin(rpy[:, 2])
        v_world = world_velocity_rows(q, v)
        v_head_x = cy * v_world[:, 0] + sy * v_world[:, 1]
        v_head_y = -sy * v_world[:, 0] + cy * v_world[:, 1]
        yaw_rate = np.gradient(np.unwrap(rpy[:, 2]), t_s)
        return {
            "h": rms(q[:, 2] - controller.ground_z_m - xi[0]),
            "vx": rms(v_head_x - xi[1]),
            "vy": rms(v_head_y - xi[2]),
            "wz": rms(yaw_rate - xi[3]),
        }

    def __init__(self, ground_z_m: float = 0.0, robot: Robot | None = None) -> None:
        robot = robot or default_robot()
        h_lo, h_hi = robot.walk_args.low[0], robot.walk_args.high[0]
        weights = [0.0] * robot.nx
        weights[2] = 1.0
        for i in range(robot.nq, robot.nq + 6):
            weights[i] = 1.0
        super().__init__(
            "walk",
            robot=robot,
            ground_z_m=ground_z_m,
            safe_set=Intersection(limits_set(robot), contact_set(robot, "pair", ground_z_m)),
            safe_roa=trunk_set(
                robot,
                max_tilt_rad=0.2,
                max_speed_mps=0.3,
                max_omega_radps=1.0,
                max_joint_speed_radps=8.0,
                height_range_m=(h_lo - 0.02, h_hi + 0.04),
                ground_z_m=ground_z_m,
                velocity_center=lambda xi, ops: (xi[1], xi[2], 0.0),
            ),
            convergence=ExponentialConvergence(m=2.0, alpha_per_s=2.0, epsilon=0.02),
            deviation_weights=weights,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        h, vx, vy, wz = xi[0], xi[1], xi[2], xi[3]
        _, _, yaw0 = quat_to_rpy(x0[3], x0[4], x0[5], x0[6], ops)
        half = 0.5 * wz * t
        mid = yaw0 + half
        ic = t * ops.cos(mid) * sinc(half, ops)  # ∫0^t cos(yaw0 + wz s) ds
        is_ = t * ops.sin(mid) * sinc(half, ops)  # ∫0^t sin(yaw0 + wz s) ds
        x = x0[0] + vx * ic - vy * is_
        y = x0[1] + vx * is_ + vy * ic
        yaw = yaw0 + wz * t
        ground = support_polygon(x0, self.robot.geometry, ops).ground_z
        z = cubic_hermite(x0[2], 0.0, ground + h, 0.0, WALK_RAMP_S, t, ops)
        cy, sy = ops.cos(yaw), ops.sin(yaw)
        vel = (cy * vx - sy * vy, sy * vx + cy * vy, z.vel)
        joints = walk_joints(self.robot, h, ops)
        return full_state(
            (x, y, z.pos), vel, (0.0, 0.0, yaw), (0.0, 0.0, wz), joints, [0.0] * 12, ops
        )
