"""Lie (Ξ = ∅): joint PD along a cubic to the lying pose; C = limits ∩ some foot down."""

from __future__ import annotations

from control.controllers.lie import LieController, lie_duration_s
from control.kinematics import feet_base, quat_to_rpy
from control.model import Robot, default_robot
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


def lie_height_m(robot: Robot) -> float:
    """Base height (m) above the ground in the lying pose, level, lowest foot touching."""
    feet = feet_base(robot.lie_joints(), robot.geometry)
    return robot.foot_radius_m - min(float(f[2]) for f in feet)


class LiePrimitive(QuadrupedPrimitive):
    """Lie: rest low on folded legs (``robot.params.lie_leg_rad``).

    Setpoint: the joints follow the controller's cubic from x0's joints to the lying pose;
    the trunk keeps x0's planar position and yaw and levels out at :func:`lie_height_m`
    on the same cubic (the controller's duration :func:`lie_duration_s` and clock: t since
    reset); at rest afterwards. W: planar position 0 (a joint PD does not place the
    trunk); everything else 1.

    Safe set C: joint limits ∩ at least one foot within 1 cm of the ground.
    Safe RoA S and convergence (M, α, ε): identified in the simulator from the situations
    of :mod:`loco.roa.scenarios` (``control/data/roa/<robot>/lie.json``; see
    :class:`~control.primitives.base.QuadrupedPrimitive`).
    """

    controller_class = LieController

    def tracking_errors(self, xi, controller, t_s, q, v) -> dict[str, float]:
        """joints (rad, to the lying pose)."""
        return {"joints": rms(q[:, 7:] - controller.q_goal)}

    def __init__(
        self,
        ground_z_m: float = 0.0,
        robot: Robot | None = None,
        identified: bool | IdentifiedRoa = True,
    ) -> None:
        robot = robot or default_robot()
        self._h_lie = lie_height_m(robot)
        self._goal = tuple(float(g) for g in robot.lie_joints())
        super().__init__(
            "lie",
            robot=robot,
            ground_z_m=ground_z_m,
            safe_set=Intersection(limits_set(robot), contact_set(robot, "any", ground_z_m)),
            identified=identified,
            deviation_weights=[0.0, 0.0] + [1.0] * (robot.nx - 2),
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        goal = self._goal
        q0j = [x0[7 + i] for i in range(len(goal))]
        T = lie_duration_s(q0j, goal, self.robot.params.lie, ops)
        joints, joint_vel = [], []
        for i in range(12):
            s = cubic_hermite(q0j[i], 0.0, float(goal[i]), 0.0, T, t, ops)
            joints.append(s.pos)
            joint_vel.append(s.vel)
        roll0, pitch0, yaw0 = quat_to_rpy(x0[3], x0[4], x0[5], x0[6], ops)
        z = cubic_hermite(x0[2], 0.0, self.ground_z_m + self._h_lie, 0.0, T, t, ops)
        r = cubic_hermite(roll0, 0.0, 0.0, 0.0, T, t, ops)
        p = cubic_hermite(pitch0, 0.0, 0.0, 0.0, T, t, ops)
        sign = quat_sign_of(x0, (roll0, pitch0, yaw0), ops)
        return full_state(
            (x0[0], x0[1], z.pos),
            (0.0, 0.0, z.vel),
            (r.pos, p.pos, yaw0),
            (r.vel, p.vel, 0.0),
            joints,
            joint_vel,
            ops,
            quat_sign=sign,
        )
