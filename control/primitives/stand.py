"""Stand (Ξ = h, θx, θy, θz): ID-QP trunk tracking on four fixed feet."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from control.controllers.stand import StandController
from control.kinematics import feet_world, quat_to_rpy, rpy_rows, rpy_to_matrix
from control.model import Robot, default_robot
from control.plans import stand_plan
from control.primitives.base import (
    QuadrupedPrimitive,
    contact_set,
    full_state,
    joints_for_feet,
    limits_set,
    quat_sign_of,
    rms,
)
from control.spline import cubic_hermite
from mp_ompl.identify.result import IdentifiedRoa
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector
from mp_ompl.sets import Intersection

#: Step (s) of the finite difference that gives the setpoint's joint velocities.
JOINT_VEL_FD_S = 1e-3
#: Fixed-point steps of the feet's rolling (each one IK): 2 leave < 0.1 mm of 2-4 mm.
ROLL_ITERATIONS = 2


def _calf_rotation(rpy: Sequence[Scalar], q_leg: Sequence[Scalar], ops: Ops) -> list[list]:
    """World rotation (3 × 3) of a lower leg: trunk · Rx(abduction) · Ry(hip + knee)."""
    R = rpy_to_matrix(rpy[0], rpy[1], rpy[2], ops)
    c0, s0 = ops.cos(q_leg[0]), ops.sin(q_leg[0])
    a = q_leg[1] + q_leg[2]
    ca, sa = ops.cos(a), ops.sin(a)
    L = [[ca, 0.0, sa], [s0 * sa, c0, -s0 * ca], [-c0 * sa, s0, c0 * ca]]  # Rx(q0) Ry(a)
    return [[sum(R[i][k] * L[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rolled_feet(
    robot: Robot,
    feet: Sequence[Sequence[Scalar]],
    rpy0: Sequence[Scalar],
    joints0: Sequence[Scalar],
    rpy: Sequence[Scalar],
    joints: Sequence[Scalar],
    ops: Ops,
) -> list[list[Scalar]]:
    """Foot-sphere centres (4 × 3, world) after the lower legs turned from (rpy0, joints0)
    to (rpy, joints): a sphere of radius r rolling without slip moves its centre by
    r (Δθ_y, -Δθ_x, 0) for a (small) world rotation Δθ of the leg."""
    r = robot.foot_radius_m
    out = []
    for i in range(4):
        A = _calf_rotation(rpy0, joints0[3 * i : 3 * i + 3], ops)
        B = _calf_rotation(rpy, joints[3 * i : 3 * i + 3], ops)
        D = [[sum(B[a][k] * A[b][k] for k in range(3)) for b in range(3)] for a in range(3)]
        th_x = 0.5 * (D[2][1] - D[1][2])
        th_y = 0.5 * (D[0][2] - D[2][0])
        out.append([feet[i][0] + r * th_y, feet[i][1] - r * th_x, feet[i][2]])
    return out


class StandPrimitive(QuadrupedPrimitive):
    """Stand: trunk to height h above the ground under the feet, roll θx, pitch θy, yaw θz
    relative to the feet's heading, CoM over the feet's centroid (Ξ from
    :attr:`control.model.Robot.stand_args`: bounds from the leg kinematics).

    Setpoint: the controller's cubic trunk plan (:func:`control.plans.stand_plan`, the same
    function, duration and clock) with the feet where x0 has them; joints by analytic
    inverse kinematics, with the foot spheres rolling on the ground as the lower legs
    turn (:func:`rolled_feet`: 2-4 mm, what the simulator shows), joint velocities by
    a 1 ms finite difference of it. The
    controller's clock waits until MIN_CONTACTS_TO_RISE feet touch; x* does not, since S
    lies inside C (all four feet within 1 cm): from Lie's pose the wait is 16 ms.
    W: all 1 (Stand regulates the whole state).

    Safe set C: joint limits ∩ all four feet within 1 cm of the ground.
    Safe RoA S and convergence (M, α, ε): identified in the simulator from the situations
    of :mod:`loco.roa.scenarios` (``control/data/roa/<robot>/stand.json``; see
    :class:`~control.primitives.base.QuadrupedPrimitive`).
    """

    controller_class = StandController
    controller_options = ("solver",)

    def tracking_errors(self, xi, controller, t_s, q, v) -> dict[str, float]:
        """h (m, above the ground the plan assumed), θx, θy, θz (rad, θz about the plan's)."""
        rpy = rpy_rows(q)
        yaw_goal = float(controller.plan.rpy1[2])
        ground = float(controller.plan.p1[2]) - float(xi[0])
        dyaw = np.angle(np.exp(1j * (rpy[:, 2] - yaw_goal)))
        return {
            "h": rms(q[:, 2] - ground - xi[0]),
            "theta_x": rms(rpy[:, 0] - xi[1]),
            "theta_y": rms(rpy[:, 1] - xi[2]),
            "theta_z": rms(dyaw),
        }

    def __init__(
        self,
        ground_z_m: float = 0.0,
        robot: Robot | None = None,
        identified: bool | IdentifiedRoa = True,
    ) -> None:
        robot = robot or default_robot()
        super().__init__(
            "stand",
            robot=robot,
            ground_z_m=ground_z_m,
            safe_set=Intersection(limits_set(robot), contact_set(robot, "all", ground_z_m)),
            identified=identified,
        )

    def _pose(self, plan, t: Scalar, ops: Ops):
        p, v, rpy, rpy_rate = [], [], [], []
        for a, b in zip(plan.p0, plan.p1, strict=True):
            s = cubic_hermite(a, 0.0, b, 0.0, plan.duration_s, t, ops)
            p.append(s.pos)
            v.append(s.vel)
        for a, b in zip(plan.rpy0, plan.rpy1, strict=True):
            s = cubic_hermite(a, 0.0, b, 0.0, plan.duration_s, t, ops)
            rpy.append(s.pos)
            rpy_rate.append(s.vel)
        return p, v, rpy, rpy_rate

    def _joints(self, x0, feet, rpy0, p, rpy, ops: Ops) -> list[Scalar]:
        """Joints (12,) for the trunk at (p, rpy) on feet that rolled from x0's place."""
        joints0 = [x0[7 + j] for j in range(12)]
        joints = joints_for_feet(self.robot, p, rpy, feet, ops)
        for _ in range(ROLL_ITERATIONS):  # the roll depends on the joints it changes
            rolled = rolled_feet(self.robot, feet, rpy0, joints0, rpy, joints, ops)
            joints = joints_for_feet(self.robot, p, rpy, rolled, ops)
        return joints

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        geom = self.robot.geometry
        plan = stand_plan(x0, xi, self.robot, ops)
        feet = feet_world(x0, geom, ops)
        rpy0 = quat_to_rpy(x0[3], x0[4], x0[5], x0[6], ops)
        p, v, rpy, rpy_rate = self._pose(plan, t, ops)
        joints = self._joints(x0, feet, rpy0, p, rpy, ops)
        p2, _, rpy2, _ = self._pose(plan, t + JOINT_VEL_FD_S, ops)
        joints2 = self._joints(x0, feet, rpy0, p2, rpy2, ops)
        joint_vel = [(b - a) / JOINT_VEL_FD_S for a, b in zip(joints, joints2, strict=True)]
        sign = quat_sign_of(x0, rpy0, ops)
        return full_state(p, v, rpy, rpy_rate, joints, joint_vel, ops, quat_sign=sign)
