"""Land (Ξ = ∅): damped foot springs with SLIP placement; C = joint limits only."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from control.controllers.land import LandController
from control.kinematics import (
    leg_forward,
    leg_inverse,
    mat_t_vec,
    matvec,
    quat_to_matrix,
    quat_to_rpy,
    rpy_to_matrix,
    world_velocity_rows,
)
from control.model import GRAVITY_MPS2, Robot, default_robot
from control.plans import ballistic_touchdown_s
from control.primitives.base import (
    QuadrupedPrimitive,
    full_state,
    joints_for_feet,
    limits_set,
    quat_sign_of,
    rms,
)
from control.primitives.stand import JOINT_VEL_FD_S
from control.spline import cubic_hermite
from mp_ompl.identify.result import IdentifiedRoa
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector


def damped_tracking(
    y0: Scalar,
    v0: Scalar,
    r0: Scalar,
    r1: Scalar,
    blend_s: float,
    t: Scalar,
    omega_radps: float,
    zeta: float,
    ops: Ops,
) -> tuple[Scalar, Scalar]:
    """(y, ẏ) at t >= 0 of ÿ + 2ζω ẏ + ω² (y - r(t)) = 0 from (y0, v0), with r moving from
    r0 to r1 on the rest-to-rest cubic over blend_s and held after (closed form; ζ < 1).

    On the cubic the particular solution is the polynomial (1 + αD + βD²)⁻¹ r
    (α = 2ζ/ω, β = 1/ω²), so y = y_p + e^{-σt}(A cos ω_d t + B sin ω_d t); after it,
    y_p = r1 and the state at blend_s starts the second piece.
    """
    alpha, beta = 2.0 * zeta / omega_radps, 1.0 / omega_radps**2
    c2, c3 = alpha * alpha - beta, -(alpha**3) + 2.0 * alpha * beta
    sigma = zeta * omega_radps
    wd = omega_radps * float(np.sqrt(1.0 - zeta * zeta))
    d = r1 - r0
    T = blend_s

    def particular(s: Scalar) -> tuple[Scalar, Scalar]:
        u = s / T
        r = r0 + d * u * u * (3.0 - 2.0 * u)
        r1_ = d * 6.0 * u * (1.0 - u) / T
        r2_ = d * (6.0 - 12.0 * u) / (T * T)
        r3_ = -12.0 * d / (T**3)
        return r - alpha * r1_ + c2 * r2_ + c3 * r3_, r1_ - alpha * r2_ + c2 * r3_

    def free(a: Scalar, b: Scalar, s: Scalar) -> tuple[Scalar, Scalar]:
        e, c, sn = ops.exp(-sigma * s), ops.cos(wd * s), ops.sin(wd * s)
        return e * (a * c + b * sn), e * ((wd * b - sigma * a) * c - (sigma * b + wd * a) * sn)

    def piece1(s: Scalar) -> tuple[Scalar, Scalar]:
        yp0, vp0 = particular(0.0)
        a = y0 - yp0
        b = (v0 - vp0 + sigma * a) / wd
        yp, vp = particular(s)
        yh, vh = free(a, b, s)
        return yp + yh, vp + vh

    s1 = ops.fmin(ops.fmax(t, 0.0), T)
    y1, v1 = piece1(s1)
    yT, vT = piece1(T)
    a2 = yT - r1
    b2 = (vT + sigma * a2) / wd
    y2, v2 = free(a2, b2, ops.fmax(t - T, 0.0))
    before = t < T
    return ops.if_else(before, y1, r1 + y2), ops.if_else(before, v1, v2)


def spring_mode(kp_n_per_m: float, kd_ns_per_m: float, mass_kg: float) -> tuple[float, float]:
    """(ω (rad/s), ζ) of the trunk on four feet springs of stiffness kp and damping kd."""
    omega = float(np.sqrt(4.0 * kp_n_per_m / mass_kg))
    return omega, 4.0 * kd_ns_per_m / (2.0 * mass_kg * omega)


class FlightLegs(NamedTuple):
    """How Land's legs move in the air, from the flight posture (pinocchio).

    Attributes:
        sag_m: (4, 3) where the springs hold each foot relative to its target (base frame,
            m): in free fall the legs weigh nothing, so the gravity compensation h_j
            pushes them by J⁻ᵀ h_j / Kp.
        poles_s: (3, 2) per axis x, y, z, the time constants (s) of a foot on its
            spring-damper, Λ ẍ + Kd ẋ + Kp x = 0, with Λ the leg's operational-space
            inertia at the foot (front-left leg, diagonal): heavily overdamped, one slow
            constant near Kd / Kp and one of a few ms.
    """

    sag_m: list[tuple[float, float, float]]
    poles_s: list[tuple[float, float]]


def flight_legs(robot: Robot) -> FlightLegs:
    """:class:`FlightLegs` of ``robot`` at its Land air depth under the thigh joints."""
    land = robot.params.land
    model, data = robot.model, robot.create_data()
    q = pin.neutral(model)
    q[7:] = np.array(land_joints(robot, land.air_depth_m, NUMPY), dtype=float)
    tau_g = pin.computeGeneralizedGravity(model, data, q)[6:]
    M = pin.crba(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    sag, lam = [], None
    for i, fid in enumerate(robot.foot_frame_ids):
        J = pin.getFrameJacobian(model, data, int(fid), pin.LOCAL_WORLD_ALIGNED)
        leg = slice(6 + 3 * i, 9 + 3 * i)
        Jl = J[:3, leg]
        force = np.linalg.solve(Jl.T, tau_g[3 * i : 3 * i + 3])
        sag.append(tuple(float(f / k) for f, k in zip(force, land.kp_n_per_m, strict=True)))
        if lam is None:
            lam = np.linalg.inv(Jl @ np.linalg.solve(M[leg, leg], Jl.T))
    poles = []
    for k in range(3):
        m, kp, kd = float(lam[k, k]), land.kp_n_per_m[k], land.kd_ns_per_m[k]
        disc = float(np.sqrt(max(kd * kd - 4.0 * m * kp, 0.0)))
        # roots of m s² + kd s + kp: s = (-kd ± disc) / 2m, as time constants -1/s
        slow, fast = 2.0 * m / (kd - disc), 2.0 * m / (kd + disc)
        poles.append((slow, fast))
    return FlightLegs(sag, poles)


def land_joints(robot: Robot, depth_m: float, ops: Ops) -> list[Scalar]:
    """Joints (12,) with the feet under the thigh joints, depth_m below the base."""
    geom = robot.geometry
    nominal = geom.nominal_feet_base
    out: list[Scalar] = []
    for i in range(4):
        out.extend(leg_inverse(i, (nominal[i, 0], nominal[i, 1], -depth_m), geom, ops))
    return out


class LandPrimitive(QuadrupedPrimitive):
    """Land: fall on four damped legs and come to rest.

    Setpoint x*(x0, t), the controller's own motion:
    - flight: ballistic base, roll-pitch-yaw moving at x0's rates; each foot moves from
      where x0 has it, from rest, to its flight target (nominal footprint at the air
      depth, shifted by the SLIP offset placement_s · v_xy, clipped, plus
      the free-fall sag of the gravity compensation) as the leg's overdamped
      spring-damper (:class:`FlightLegs`); touchdown is when the feet's mean depth below
      the base reaches the ground (the controller's first contact, within a tick for a
      level drop);
    - stance: the four feet springs (kp, kd, total mass) as a damped oscillator,
      in closed form (:func:`damped_tracking`): the height from (touchdown height, sink
      speed) to the rest depth on the controller's settle_s depth blend, the
      horizontal position from the touchdown velocity to the footprint (the offset
      fading out on the same blend); tilt levelled on that blend, yaw held; joints by
      inverse kinematics to the feet on the ground, where they touched down blending
      into the rest footprint under the settled base; joint velocities by a 1 ms finite
      difference.

    Deviation weights W: planar position 0 (Land stops wherever the touchdown speed
    carries it); q_z, q_w 0 (the yaw is not regulated: the targets are base-frame, any
    heading is rest); everything else 1. Depths, gains and timing: ``robot.params.land``
    (:class:`control.model.LandParams`), the controller's.

    Safe set C: joint limits only.
    Safe RoA S and convergence (M, α, ε): identified in the simulator from the situations
    of :mod:`loco.roa.scenarios` (``control/data/roa/<robot>/land.json``; see
    :class:`~control.primitives.base.QuadrupedPrimitive`).
    """

    controller_class = LandController

    def tracking_errors(self, xi, controller, t_s, q, v) -> dict[str, float]:
        """speed (m/s, the body's: Land's goal is rest)."""
        return {"speed": rms(np.linalg.norm(world_velocity_rows(q, v), axis=1))}

    def __init__(
        self,
        ground_z_m: float = 0.0,
        robot: Robot | None = None,
        identified: bool | IdentifiedRoa = True,
    ) -> None:
        robot = robot or default_robot()
        super().__init__(
            "land",
            robot=robot,
            ground_z_m=ground_z_m,
            safe_set=limits_set(robot),
            identified=identified,
            deviation_weights=[0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0] + [1.0] * (robot.nx - 7),
        )
        m = robot.mass_kg
        self._land = land = robot.params.land
        self._horizontal = spring_mode(land.kp_n_per_m[0], land.kd_ns_per_m[0], m)
        self._vertical = spring_mode(land.kp_n_per_m[2], land.kd_ns_per_m[2], m)
        self._legs = flight_legs(robot)

    def _flight_feet(self, start_feet, offset_b, t: Scalar, ops: Ops) -> list[list[Scalar]]:
        """Feet (4 × 3, base frame, m) in flight at t from ``start_feet`` (x0's, 4 × 3):
        each approaches its target (nominal
        footprint + placement offset, the air depth down, plus the free-fall sag) from
        rest, as the leg's inertia on its spring-damper (:class:`FlightLegs`)."""
        nominal = self.robot.geometry.nominal_feet_base
        # overdamped from rest: A e^{-t/τ1} + B e^{-t/τ2}, A + B = 1, A/τ1 + B/τ2 = 0
        decay = [
            (t1 * ops.exp(-t / t1) - t2 * ops.exp(-t / t2)) / (t1 - t2)
            for t1, t2 in self._legs.poles_s
        ]
        out = []
        for i in range(4):
            start = start_feet[i]
            target = (
                nominal[i, 0] + offset_b[0] + self._legs.sag_m[i][0],
                nominal[i, 1] + offset_b[1] + self._legs.sag_m[i][1],
                -self._land.air_depth_m + self._legs.sag_m[i][2],
            )
            out.append([target[k] + (start[k] - target[k]) * decay[k] for k in range(3)])
        return out

    def _touchdown_s(self, x0: Vector, v0, start_feet, offset_b, ops: Ops) -> Scalar:
        """When the feet (mean depth below the base, flight model) reach the ground: the
        controller's first contact for a level trunk (one fixed-point step on the depth)."""
        base = self.ground_z_m + self.robot.foot_radius_m
        depth_eq = self._land.air_depth_m - sum(sg[2] for sg in self._legs.sag_m) / 4.0
        t_guess = ballistic_touchdown_s(x0[2], v0[2], base + depth_eq, ops)
        feet = self._flight_feet(start_feet, offset_b, t_guess, ops)
        depth = -0.25 * (feet[0][2] + feet[1][2] + feet[2][2] + feet[3][2])
        return ballistic_touchdown_s(x0[2], v0[2], base + depth, ops)

    def _start(self, x0: Vector, ops: Ops) -> dict:
        """What x* takes from x0, once per setpoint (see :meth:`_motion`). In NumPy the
        last x0's is kept: Δt_min reads it twice (the touchdown and the deviation), and a
        step's predictions all start from one x0."""
        if ops.symbolic or not isinstance(x0, np.ndarray) or x0.ndim != 1:
            return self._compute_start(x0, ops)
        key = x0.tobytes()
        if self._last_start is None or self._last_start[0] != key:
            self._last_start = (key, self._compute_start(x0, ops))
        return self._last_start[1]

    _last_start: tuple[bytes, dict] | None = None

    def _compute_start(self, x0: Vector, ops: Ops) -> dict:
        NQ = self.robot.nq
        geom = self.robot.geometry
        R0 = quat_to_matrix(x0[3], x0[4], x0[5], x0[6])
        v0 = matvec(R0, (x0[NQ], x0[NQ + 1], x0[NQ + 2]))
        w0 = matvec(R0, (x0[NQ + 3], x0[NQ + 4], x0[NQ + 5]))  # world ω
        rpy0 = quat_to_rpy(x0[3], x0[4], x0[5], x0[6], ops)
        # roll-pitch-yaw rates of ω (exact for a level trunk; the flight keeps them)
        c0, s0 = ops.cos(rpy0[2]), ops.sin(rpy0[2])
        rate0 = (c0 * w0[0] + s0 * w0[1], -s0 * w0[0] + c0 * w0[1], w0[2])
        # SLIP placement set in flight (the horizontal velocity does not change there).
        lim, gain = self._land.max_offset_m, self._land.placement_s
        offset = [ops.fmin(ops.fmax(gain * v0[k], -lim), lim) for k in range(2)]
        feet0 = [leg_forward(i, [x0[7 + 3 * i + k] for k in range(3)], geom, ops) for i in range(4)]
        offset_b0 = mat_t_vec(R0, (offset[0], offset[1], 0.0))
        t_td = self._touchdown_s(x0, v0, feet0, offset_b0, ops)
        return {
            "v0": v0,
            "rpy0": rpy0,
            "rate0": rate0,
            "offset": offset,
            "feet0": feet0,
            "t_td": t_td,
        }

    def _motion(self, x0: Vector, st: dict, t: Scalar, ops: Ops):
        """Trunk pose and rates and joints of x* at t: (pos, vel_world, rpy, rpy_rate,
        joints), see the class docstring; ``st`` from :meth:`_start`."""
        geom = self.robot.geometry
        v0, rate0, offset, t_td = st["v0"], st["rate0"], st["offset"], st["t_td"]
        roll0, pitch0, yaw0 = st["rpy0"]
        ground = self.ground_z_m + self.robot.foot_radius_m  # foot centres on the ground
        land = self._land
        z_air = ground + land.air_depth_m
        z_rest = ground + land.rest_depth_m
        settle_s = land.settle_s
        g = GRAVITY_MPS2
        flying = t < t_td
        tf = ops.fmin(t, t_td)
        tau = ops.fmax(t - t_td, 0.0)
        # Flight: ballistic base, constant roll-pitch-yaw rates.
        p_fly = (x0[0] + v0[0] * tf, x0[1] + v0[1] * tf, x0[2] + v0[2] * tf - 0.5 * g * tf * tf)
        v_fly = (v0[0], v0[1], v0[2] - g * tf)
        rpy_fly = [a + r * tf for a, r in zip((roll0, pitch0, yaw0), rate0, strict=True)]
        # NumPy knows the phase: it skips the other one (CasADi needs both for if_else).
        phase = None if ops.symbolic else bool(flying)
        # Legs in flight: the feet approach their targets (the placement offset in the
        # base frame of the flight attitude; in stance: of the touchdown attitude).
        R_fly = rpy_to_matrix(rpy_fly[0], rpy_fly[1], rpy_fly[2], ops)
        off_b = mat_t_vec(R_fly, (offset[0], offset[1], 0.0))
        feet_b = self._flight_feet(st["feet0"], off_b, tf, ops)
        air_joints = []
        for i in range(4):
            air_joints.extend(leg_inverse(i, feet_b[i], geom, ops))
        if phase is True:
            return p_fly, v_fly, rpy_fly, rate0, air_joints
        # Stance: the feet's springs (under-damped) pull the base to the settled footprint
        # (offset fading out) and the rest height (depth blending in).
        wxy, zxy = self._horizontal
        wz, zz = self._vertical
        p_st, v_st = [], []
        for k in range(2):
            s = damped_tracking(
                p_fly[k], v0[k], p_fly[k], p_fly[k] + offset[k], settle_s, tau, wxy, zxy, ops
            )
            p_st.append(s[0])
            v_st.append(s[1])
        s = damped_tracking(p_fly[2], v_fly[2], z_air, z_rest, settle_s, tau, wz, zz, ops)
        p_st.append(s[0])
        v_st.append(s[1])
        level = cubic_hermite(1.0, 0.0, 0.0, 0.0, settle_s, tau, ops)  # tilt that remains
        rpy_st = (rpy_fly[0] * level.pos, rpy_fly[1] * level.pos, rpy_fly[2])
        rate_st = (rpy_fly[0] * level.vel, rpy_fly[1] * level.vel, 0.0)
        # The feet stay where they touched down (on the ground); as the offset fades the
        # springs take them to the rest footprint (the body slides over them, or they
        # slip, until they are there): the feet blend into it on the same cubic.
        nominal = geom.nominal_feet_base
        cy, sy = ops.cos(rpy_fly[2]), ops.sin(rpy_fly[2])
        end = (p_fly[0] + offset[0], p_fly[1] + offset[1])  # where the base settles
        feet = []
        for i in range(4):
            w = matvec(R_fly, feet_b[i])
            # the rest footprint: nominal under the settled base, the touchdown heading
            rest = (
                end[0] + cy * nominal[i, 0] - sy * nominal[i, 1],
                end[1] + sy * nominal[i, 0] + cy * nominal[i, 1],
            )
            feet.append(
                [level.pos * (p_fly[k] + w[k]) + (1.0 - level.pos) * rest[k] for k in range(2)]
                + [ground]
            )
        joints_st = joints_for_feet(self.robot, p_st, rpy_st, feet, ops)
        if phase is False:
            return p_st, v_st, rpy_st, rate_st, joints_st

        def pick(fly, stance):
            return [ops.if_else(flying, a, b) for a, b in zip(fly, stance, strict=True)]

        return (
            pick(p_fly, p_st),
            pick(v_fly, v_st),
            pick(rpy_fly, rpy_st),
            pick(rate0, rate_st),
            pick(air_joints, joints_st),
        )

    def dead_time_s(self, x0: Vector, xi: Vector, t0: Scalar = 0.0, ops: Ops = NUMPY) -> Scalar:
        """The flight (s): x*'s touchdown time from x0 (about 0 for a robot on its feet).

        The closed loop cannot shrink the error before the feet touch: Proposition 1's
        envelope starts there, and Δt_min counts the fall (identified on the runs
        measured from touchdown)."""
        return self._start(x0, ops)["t_td"]

    def dead_time_bound_s(self, low: np.ndarray, high: np.ndarray) -> float:
        """The fall from the box's highest trunk at its largest speed, straight up."""
        nq = self.robot.nq
        speed = float(np.linalg.norm(np.maximum(np.abs(low), np.abs(high))[nq : nq + 3]))
        floor = self.ground_z_m + self.robot.foot_radius_m
        return float(ballistic_touchdown_s(float(high[2]), speed, floor))

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        st = self._start(x0, ops)
        pos, vel, rpy, rate, joints = self._motion(x0, st, t, ops)
        joints2 = self._motion(x0, st, t + JOINT_VEL_FD_S, ops)[4]
        joint_vel = [(b - a) / JOINT_VEL_FD_S for a, b in zip(joints, joints2, strict=True)]
        sign = quat_sign_of(x0, st["rpy0"], ops)
        return full_state(pos, vel, rpy, rate, joints, joint_vel, ops, quat_sign=sign)
