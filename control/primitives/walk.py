"""Walk (Ξ = h, vx, vy, wz): trot with the ID-QP on the stance pair."""

from __future__ import annotations

import numpy as np

from control.controllers.walk import WalkController
from control.kinematics import leg_inverse, quat_to_rpy, rpy_rows, world_velocity_rows
from control.model import Robot, default_robot
from control.plans import stance_ground_z
from control.primitives.base import (
    QuadrupedPrimitive,
    contact_set,
    full_state,
    limits_set,
    quat_sign_of,
    rms,
)
from control.spline import cubic_hermite
from mp_ompl.identify.result import IdentifiedRoa
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector
from mp_ompl.sets import Intersection


def sinc(u: Scalar, ops: Ops) -> Scalar:
    """sin(u)/u, smooth through 0."""
    small = ops.fabs(u) < 1e-4
    safe = ops.if_else(small, 1.0, u)
    return ops.if_else(small, 1.0 - u * u / 6.0, ops.sin(safe) / safe)


def ramp_factor(t: Scalar, ramp_s: float, ops: Ops) -> Scalar:
    """The controller's command ramp r(t) = 3τ² - 2τ³, τ = t / ramp_s clamped to [0, 1]."""
    tau = ops.fmin(ops.fmax(t / ramp_s, 0.0), 1.0)
    return tau * tau * (3.0 - 2.0 * tau)


def ramp_integral_s(t: Scalar, ramp_s: float, ops: Ops) -> Scalar:
    """S(t) = ∫0^t r(u) du (s): T (τ³ - τ⁴/2) on the ramp, then + (t - T) (T = ramp_s)."""
    tau = ops.fmin(ops.fmax(t / ramp_s, 0.0), 1.0)
    tau3 = tau * tau * tau
    return ramp_s * (tau3 - 0.5 * tau3 * tau) + ops.fmax(t - ramp_s, 0.0)


def walk_joints(robot: Robot, h: Scalar, ops: Ops) -> list[Scalar]:
    """Joints (12,) with the feet under the thigh joints, trunk level at height h (m)."""
    geom = robot.geometry
    nominal = geom.nominal_feet_base
    out: list[Scalar] = []
    for i in range(4):
        foot = (nominal[i, 0], nominal[i, 1], geom.foot_radius_m - h)
        out.extend(leg_inverse(i, foot, geom, ops))
    return out


#: Weight of q_z and q_w in W: the pair moves by about |Δyaw| / 2 for a level trunk, so
#: 2 makes the yaw count in rad.
WALK_YAW_WEIGHT = 2.0


class WalkPrimitive(QuadrupedPrimitive):
    """Walk: trot at (vx, vy) (m/s, heading frame) turning at wz (rad/s), trunk at h (m).

    Setpoint x*(x0, ξ, t): the controller's own trunk reference. Its commands ramp up as
    r(t) = 3τ² - 2τ³ over the controller's ramp_s (τ = t / ramp_s): yaw = yaw0 + wz S(t) with
    S(t) = ∫0^t r, yaw rate r(t) wz, world velocity r(t) R(yaw) (vx, vy), planar position
    x0 + ∫ R(yaw) (vx, vy) dS (closed form); height from x0's to h above the ground under
    x0's lower diagonal pair (the standing one) on the same cubic; level trunk; joints at
    the nominal stance for h (the gait's mean), joint velocities 0.

    Deviation weights W (0 = not regulated by Walk, so not part of its error):
    - planar position 0: the reference leads the trunk by at most 5 cm and is pulled
      back when it lags, so the position drifts with the gait's velocity error;
    - q_x, q_y 0: roll and pitch sway with the trot (the tilt is bounded by S instead);
      q_z, q_w 2 (≈ the yaw error in rad): the yaw is regulated;
    - joints and joint velocities 0: the legs swing through the gait cycle (several rad/s);
    - ω_x, ω_y 0: the trot rocks the trunk at ±0.2 rad/s each step;
    - height, base linear velocity, yaw rate 1.

    Safe set C: joint limits ∩ both feet of one diagonal pair within 1 cm of the ground
    (the stance pair; the schedule's phase is not part of x).
    Safe RoA S and convergence (M, α, ε): identified in the simulator from the situations
    of :mod:`loco.roa.scenarios` (``control/data/roa/<robot>/walk.json``; see
    :class:`~control.primitives.base.QuadrupedPrimitive`).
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

    def __init__(
        self,
        ground_z_m: float = 0.0,
        robot: Robot | None = None,
        identified: bool | IdentifiedRoa = True,
    ) -> None:
        robot = robot or default_robot()
        nq = robot.nq
        weights = [0.0] * robot.nx
        weights[2] = 1.0  # height: regulated to h
        weights[5] = weights[6] = WALK_YAW_WEIGHT  # q_z, q_w: the yaw (level trunk)
        for i in range(nq, nq + 3):
            weights[i] = 1.0  # base linear velocity: regulated to the ramped command
        weights[nq + 5] = 1.0  # yaw rate: regulated to ramp · wz
        super().__init__(
            "walk",
            robot=robot,
            ground_z_m=ground_z_m,
            safe_set=Intersection(limits_set(robot), contact_set(robot, "pair", ground_z_m)),
            identified=identified,
            deviation_weights=weights,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        h, vx, vy, wz = xi[0], xi[1], xi[2], xi[3]
        roll0, pitch0, yaw0 = quat_to_rpy(x0[3], x0[4], x0[5], x0[6], ops)
        ramp_s = self.robot.params.walk.ramp_s
        ramp = ramp_factor(t, ramp_s, ops)
        # The controller's references integrate ramp(t)·command, so the yaw advanced by
        # wz·S(t) and the path is ∫ R(yaw) (vx, vy) dS: the constant-rate integral at S(t).
        s_t = ramp_integral_s(t, ramp_s, ops)
        half = 0.5 * wz * s_t
        mid = yaw0 + half
        ic = s_t * ops.cos(mid) * sinc(half, ops)  # ∫0^S cos(yaw0 + wz u) du
        is_ = s_t * ops.sin(mid) * sinc(half, ops)  # ∫0^S sin(yaw0 + wz u) du
        x = x0[0] + vx * ic - vy * is_
        y = x0[1] + vx * is_ + vy * ic
        yaw = yaw0 + wz * s_t
        ground = stance_ground_z(x0, self.robot.geometry, ops)
        z = cubic_hermite(x0[2], 0.0, ground + h, 0.0, ramp_s, t, ops)
        cy, sy = ops.cos(yaw), ops.sin(yaw)
        vel = (ramp * (cy * vx - sy * vy), ramp * (sy * vx + cy * vy), z.vel)
        joints = walk_joints(self.robot, h, ops)
        sign = quat_sign_of(x0, (roll0, pitch0, yaw0), ops)
        return full_state(
            (x, y, z.pos),
            vel,
            (0.0, 0.0, yaw),
            (0.0, 0.0, ramp * wz),
            joints,
            [0.0] * 12,
            ops,
            quat_sign=sign,
        )
