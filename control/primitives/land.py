"""Land (Ξ = ∅): damped foot springs with SLIP placement; C = joint limits only."""

from __future__ import annotations

import numpy as np

from control.controllers.land import LAND_AIR_DEPTH_M, LAND_REST_DEPTH_M, LandController
from control.kinematics import leg_inverse, matvec, quat_to_matrix, quat_to_rpy, world_velocity_rows
from control.model import GRAVITY_MPS2, Robot, default_robot
from control.plans import ballistic_touchdown_s
from control.primitives.base import A1Primitive, full_state, limits_set, rms, trunk_set
from control.spline import cubic_hermite
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector

#: Smallest touchdown sink speed the braking model divides by (m/s).
_MIN_SINK_MPS = 0.1


def land_joints(robot: Robot, depth_m: float, ops: Ops) -> list[Scalar]:
    """Joints (12,) with the feet under the thigh joints, depth_m below the base."""
    geom = robot.geometry
    nominal = geom.nominal_feet_base
    out: list[Scalar] = []
    for i in range(4):
        out.extend(leg_inverse(i, (nominal[i, 0], nominal[i, 1], -depth_m), geom, ops))
    return out


class LandPrimitive(A1Primitive):
    """Land: fall on four damped legs and come to rest.

    Setpoint x*(x0, t): the ballistic flight of x0's base until the feet (at
    LAND_AIR_DEPTH_M below it) reach the ground, then a SLIP-like stance of duration
    T = 2 Δz / |v_z,td| (Δz: touchdown height minus rest height, LAND_REST_DEPTH_M):
    horizontal velocity braked linearly to zero, height a cubic from (touchdown height,
    sink speed) to (rest height, 0); then rest. Legs at
    the landing posture; the trunk keeps x0's attitude in flight and is level after.
    Deviation weights ignore the planar position (it moves with the touchdown speed).

    Safe set C: joint limits only.
    Safe RoA S (estimate): C ∩ tilt <= 0.3 rad, speed <= 3 m/s, |ω| <= 1 rad/s, joint
    speeds <= 8 rad/s. Justification (measured, tests/control): drops from 0.5 m (2 m/s
    at touchdown) at 0 and 0.5 m/s horizontal speed land on the feet and come below
    0.1 m/s within 1.5 s; test_safe_roa.py checks seeded starts on this boundary.
    Convergence: α = 3 /s, M = 3 (the stance stops the body in ~0.5 s after touchdown).
    """

    controller_class = LandController

    def tracking_errors(self, xi, controller, t_s, q, v) -> dict[str, float]:
        """speed (m/s, the body's: Land's goal is rest)."""
        return {"speed": rms(np.linalg.norm(world_velocity_rows(q, v), axis=1))}

    def __init__(self, ground_z_m: float = 0.0, robot: Robot | None = None) -> None:
        robot = robot or default_robot()
        super().__init__(
            "land",
            robot=robot,
            ground_z_m=ground_z_m,
            safe_set=limits_set(robot),
            safe_roa=trunk_set(
                robot,
                max_tilt_rad=0.3,
                max_speed_mps=3.0,
                max_omega_radps=1.0,
                max_joint_speed_radps=8.0,
            ),
            convergence=ExponentialConvergence(m=3.0, alpha_per_s=3.0, epsilon=0.02),
            deviation_weights=[0.0, 0.0] + [1.0] * (robot.nx - 2),
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        NQ = self.robot.nq
        R0 = quat_to_matrix(x0[3], x0[4], x0[5], x0[6])
        v0 = matvec(R0, (x0[NQ], x0[NQ + 1], x0[NQ + 2]))
        roll0, pitch0, yaw0 = quat_to_rpy(x0[3], x0[4], x0[5], x0[6], ops)
        foot_r = self.robot.foot_radius_m
        z_td = self.ground_z_m + foot_r + LAND_AIR_DEPTH_M
        z_rest = self.ground_z_m + foot_r + LAND_REST_DEPTH_M
        t_td = ballistic_touchdown_s(x0[2], v0[2], z_td, ops)
        tf = ops.fmin(t, t_td)
        g = GRAVITY_MPS2
        p_td = (
            x0[0] + v0[0] * t_td,
            x0[1] + v0[1] * t_td,
            x0[2] + v0[2] * t_td - 0.5 * g * t_td**2,
        )
        v_td = (v0[0], v0[1], v0[2] - g * t_td)
        sink = ops.fmax(-v_td[2], _MIN_SINK_MPS)
        T = 2.0 * ops.fmax(z_td - z_rest, 1e-3) / sink
        tau = ops.fmin(ops.fmax(t - t_td, 0.0), T)
        flying = t < t_td
        pos, vel = [], []
        sink_z = cubic_hermite(p_td[2], v_td[2], z_rest, 0.0, T, tau, ops)
        for k in range(3):
            p_fly = x0[k] + v0[k] * tf - (0.5 * g * tf * tf if k == 2 else 0.0)
            v_fly = v0[k] - (g * tf if k == 2 else 0.0)
            if k < 2:  # horizontal: braked linearly to rest over T
                p_st = p_td[k] + v_td[k] * (tau - tau * tau / (2.0 * T))
                v_st = v_td[k] * (1.0 - tau / T)
            else:  # vertical: a cubic from touchdown (height, sink speed) to rest height
                p_st, v_st = sink_z.pos, sink_z.vel
            pos.append(ops.if_else(flying, p_fly, p_st))
            vel.append(ops.if_else(flying, v_fly, v_st))
        air = land_joints(self.robot, LAND_AIR_DEPTH_M, ops)
        rest = land_joints(self.robot, LAND_REST_DEPTH_M, ops)
        joints = [ops.if_else(flying, a, b) for a, b in zip(air, rest, strict=True)]
        rpy = (ops.if_else(flying, roll0, 0.0), ops.if_else(flying, pitch0, 0.0), yaw0)
        return full_state(pos, vel, rpy, (0.0, 0.0, 0.0), joints, [0.0] * 12, ops)
