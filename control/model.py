"""A quadruped's control-side robot object: its pinocchio model, limits, leg geometry,
poses and the design bounds of its primitives' arguments, all from one description."""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache, cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from control.kinematics import LegGeometry, leg_inverse, mat_t_vec, rpy_to_matrix
from mp_ompl.arguments import ArgumentBox
from mp_ompl.errors import SolverError
from robots import A1, QuadrupedDescription

#: Standard gravity (m/s²), as pinocchio's model uses.
GRAVITY_MPS2 = 9.81


@dataclass(frozen=True)
class QPGains:
    """Gains and weights of the ID-QP's tasks and constraints (baked into its compiled
    function, :class:`control.qp.InverseDynamicsQP`).

    Attributes:
        kp_lin_per_s2, kd_lin_per_s: (3,) trunk position gains, world x, y, z.
        kp_ang_per_s2, kd_ang_per_s: trunk orientation gains.
        kp_foot_per_s2, kd_foot_per_s: swing-foot gains.
        k_slip_per_s: damping of a stance foot's slip velocity in its contact rows.
        w_trunk: (6,) weights of the base accelerations (linear, angular).
        w_foot: weight of a swing foot's acceleration task.
        w_reg_acc, w_reg_force: regularisation weights.
        mu: friction coefficient of the pyramids (an inner bound of the ground's).
        fz_min_n, fz_max_n: normal-force bounds of a stance foot (N).
    """

    kp_lin_per_s2: tuple[float, float, float] = (250.0, 250.0, 400.0)
    kd_lin_per_s: tuple[float, float, float] = (30.0, 30.0, 40.0)
    kp_ang_per_s2: float = 400.0
    kd_ang_per_s: float = 40.0
    kp_foot_per_s2: float = 900.0
    kd_foot_per_s: float = 60.0
    k_slip_per_s: float = 10.0
    w_trunk: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    w_foot: float = 1.0
    w_reg_acc: float = 1e-4
    w_reg_force: float = 1e-5
    mu: float = 0.6
    fz_min_n: float = 3.0
    fz_max_n: float = 250.0


@dataclass(frozen=True)
class TrunkIntegralParams:
    """Integral actions of the trunk tracker (Stand and Walk, :mod:`control.controllers`).

    Attributes:
        ki_lin_per_s3: (3,) integral gains on the trunk position error (1/s³).
        ki_ang_per_s3: integral gain on the orientation error (1/s³); joint friction and
            model errors otherwise leave a steady attitude error.
        integral_limit: bound of each integral action (m/s², rad/s²).
    """

    ki_lin_per_s3: tuple[float, float, float] = (0.0, 0.0, 400.0)
    ki_ang_per_s3: float = 1500.0
    integral_limit: float = 6.0


@dataclass(frozen=True)
class LieParams:
    """Lie's joint PD and spline timing.

    Attributes:
        kp_nm_per_rad: joint stiffness (N·m/rad).
        kd_nms_per_rad: joint damping (N·m·s/rad).
        joint_speed_radps: joint speed the spline's duration is sized for (rad/s).
        min_duration_s: shortest spline (s).
    """

    kp_nm_per_rad: float = 80.0
    kd_nms_per_rad: float = 3.0
    joint_speed_radps: float = 1.5
    min_duration_s: float = 1.0


@dataclass(frozen=True)
class StandParams:
    """Stand's gains, plan timing and contact handling.

    Attributes:
        gains: the ID-QP's gains and weights.
        min_contacts_to_rise: the spline clock runs only while at least this many feet
            touch the ground, so a start with feet in the air (lying) first sets them down.
        foot_press_depth_m: how far below the estimated ground a foot out of contact is
            sent (m).
        linear_speed_mps, angular_speed_radps: speeds the trunk spline is sized for
            (m/s, rad/s).
        min_duration_s: shortest trunk spline (s).
    """

    gains: QPGains = QPGains()
    min_contacts_to_rise: int = 3
    foot_press_depth_m: float = 0.01
    linear_speed_mps: float = 0.25
    angular_speed_radps: float = 0.8
    min_duration_s: float = 0.8


@dataclass(frozen=True)
class WalkParams:
    """Walk's gains and gait timing.

    Attributes:
        gains: the ID-QP's gains and weights (a softer planar trunk position loop than
            Stand's: the command is a velocity).
        period_s: trot period (s); each diagonal pair stands for half of it and swings
            the other half.
        pair: diagonal pair of each leg (legs in ``leg_names`` order); pair 0 swings first.
        raibert_gain_s: Raibert feedback gain on the velocity error (s).
        ramp_s: time over which the commanded velocities ramp up from rest, and the
            height moves (s).
        max_lead_m: largest distance the planar position reference may lead the trunk
            (m): the reference integrates the command, and this keeps it from winding up.
        early_contact_phase: swing phase after which a foot that touches down early is
            taken as in stance.
        touchdown_depth_m: target depth of a touchdown below the ground (m), so that the
            foot presses on arrival.
        swing_detect_m: at reset, the diagonal pair whose feet sit this much higher (m,
            mean over the pair) than the other's is taken as mid-swing and swings first.
    """

    gains: QPGains = QPGains(kp_lin_per_s2=(80.0, 80.0, 400.0), kd_lin_per_s=(25.0, 25.0, 40.0))
    period_s: float = 0.3
    pair: tuple[int, ...] = (0, 1, 1, 0)
    raibert_gain_s: float = 0.04
    ramp_s: float = 0.5
    max_lead_m: float = 0.05
    early_contact_phase: float = 0.7
    touchdown_depth_m: float = 0.005
    swing_detect_m: float = 0.005


@dataclass(frozen=True)
class LandParams:
    """Land's foot springs, depths and placement law.

    Attributes:
        air_depth_m: foot depth below the base origin while airborne (m): legs near the
            nominal stance.
        rest_depth_m: foot depth below the base origin once landed (m): the height Land
            comes to rest at.
        settle_s: time over which the depth target moves from airborne to rest after
            touchdown (s).
        placement_s: SLIP placement gain (s): foot offset from the hip = placement_s ·
            v_xy. Half a stance's duration puts the foot at the neutral point; more moves
            it ahead so the stance brakes the body to rest.
        max_offset_m: largest horizontal foot offset the placement law may ask for (m).
        mu: friction coefficient a stance foot's force is kept within.
        kp_n_per_m, kd_ns_per_m: (3,) foot stiffness (N/m) and damping (N·s/m), world
            x, y, z.
    """

    air_depth_m: float = 0.27
    rest_depth_m: float = 0.24
    settle_s: float = 0.3
    placement_s: float = 0.15
    max_offset_m: float = 0.12
    mu: float = 0.6
    kp_n_per_m: tuple[float, float, float] = (600.0, 600.0, 1200.0)
    kd_ns_per_m: tuple[float, float, float] = (50.0, 50.0, 70.0)


@dataclass(frozen=True)
class RollParams:
    """Roll's joint PD and segment timing (:class:`control.controllers.roll.RollController`).

    Attributes:
        kp_nm_per_rad, kd_nms_per_rad: joint stiffness (N·m/rad) and damping (N·m·s/rad).
        push_speed_radps, push_min_s: largest joint speed the push segment is sized for
            (rad/s), and its least duration (s).
        hold_s: hold of the push pose while the trunk turns over (s).
        fold_speed_radps, fold_min_s: joint speed and least duration of the fold to Lie's
            pose (rad/s, s).
    """

    kp_nm_per_rad: float = 80.0
    kd_nms_per_rad: float = 3.0
    push_speed_radps: float = 5.0
    push_min_s: float = 0.4
    hold_s: float = 0.2
    fold_speed_radps: float = 3.0
    fold_min_s: float = 1.0


@dataclass(frozen=True)
class ControlParams:
    """A robot's control-side design choices (the numbers no URDF gives).

    Attributes:
        lie_leg_rad: Lie's goal per leg, rad: legs folded under the hips with the calf
            0.1 rad inside its -2.6965 rad limit, feet on the ground, trunk 7 cm above it;
            the crouch keeps four feet in contact, which Lie's safe set needs.
        stand_attitude_rad: Stand's (roll, pitch, yaw) argument half-ranges, rad.
        walk_command: Walk's (vx m/s, vy m/s, wz rad/s) argument half-ranges.
        walk_swing_height_m: swing foot lift, m.
        walk_step_offset_m: largest (x, y) step offset from the hip, m (what the Raibert
            law gives at the fastest command, see control.controllers.walk).
        joint_margin_rad: joint-limit margin every pose inside Ξ keeps, rad.
        reach_fraction: largest hip-to-foot distance as a fraction of thigh + calf.
        roll_push_leg_rad, roll_tuck_leg_rad: Roll's pose for rolling over the trunk's left
            side, rad (hip, thigh, calf; joint values, not mirrored): the right legs
            ``push`` (thighs past the back, calves straight: the feet press on the ground
            beside the raised right side), the left legs ``tuck``; every hip at -0.8 rad
            leans the legs towards the right. Rolling over the right side mirrors it.
            Found by a grid over both sides' poses (hip, thigh, calf per side) from a
            supine start; tests/loco/test_roll.py holds it with Roll's timing (see
            :class:`control.controllers.roll.RollController`).
        lie, stand, walk, land, roll: each controller's gains and timing.
        trunk_integral: the trunk tracker's integral actions (Stand, Walk).
        roa_data_dir: folder of the identified safe RoAs, ``<primitive>.json`` each;
            None: ``control/data/roa/<description name>`` (see
            :func:`control.primitives.base.roa_data_path`).
    """

    lie_leg_rad: tuple[float, float, float] = (0.0, 1.2, -2.6)
    stand_attitude_rad: tuple[float, float, float] = (0.2, 0.22, 0.2)
    walk_command: tuple[float, float, float] = (0.4, 0.25, 0.6)
    walk_swing_height_m: float = 0.07
    walk_step_offset_m: tuple[float, float] = (0.10, 0.07)
    joint_margin_rad: float = 0.1
    reach_fraction: float = 0.9
    roll_push_leg_rad: tuple[float, float, float] = (-0.8, 3.75, -0.92)
    roll_tuck_leg_rad: tuple[float, float, float] = (-0.8, 2.5, -1.8)
    lie: LieParams = LieParams()
    stand: StandParams = StandParams()
    walk: WalkParams = WalkParams()
    land: LandParams = LandParams()
    roll: RollParams = RollParams()
    trunk_integral: TrunkIntegralParams = TrunkIntegralParams()
    roa_data_dir: Path | None = None


#: The A1's control parameters.
A1_CONTROL = ControlParams()


class Robot:
    """One quadruped for control: pinocchio model with free-flyer base, limits, geometry,
    control parameters and the argument boxes Ξ derived from them.

    Args:
        description: what the robot is (URDF, names); the A1 by default.
        params: control-side design choices (:data:`A1_CONTROL` by default).

    Attributes:
        description, params: as given.
        nq, nv, nx, nj: sizes of q, v, x = (q, v) and the joint vector.
        foot_radius_m: radius of the foot spheres (m), from the URDF; the foot frame is
            the sphere's centre.
        model: ``pinocchio.Model``, legs in the description's order.
        q_min, q_max: (12,) joint position limits (rad), from the URDF.
        dq_max: (12,) joint velocity limits (rad/s).
        tau_max: (12,) joint torque limits (N·m).
        mass_kg: total mass (kg).
        foot_frame_ids: (4,) pinocchio frame ids of the feet.
        geometry: the leg link offsets.
    """

    def __init__(
        self, description: QuadrupedDescription = A1, params: ControlParams = A1_CONTROL
    ) -> None:
        self.description = description
        self.params = params
        self.nq, self.nv, self.nx = description.nq, description.nv, description.nx
        self.nj = description.n_joints
        self.foot_radius_m = description.foot_radius_m()
        urdf = str(description.urdf_path())
        self.model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
        m = self.model
        # Reflected rotor inertia (the URDF has none; without it the ID-QP underestimates
        # the torque a swing leg needs by ~2x); crba adds it to M's joint diagonal.
        m.armature[6:] = description.armature_kgm2
        names = tuple(m.names[2:])
        if names != description.joint_names:  # the whole package relies on this order
            raise SolverError("pinocchio", f"joint order {names}, expected the description's")
        self.q_min = np.array(m.lowerPositionLimit[7:])
        self.q_max = np.array(m.upperPositionLimit[7:])
        self.dq_max = np.array(m.velocityLimit[6:])
        self.tau_max = np.array(m.effortLimit[6:])
        self.mass_kg = float(sum(inertia.mass for inertia in m.inertias))
        self.foot_frame_ids = np.array([m.getFrameId(f) for f in description.foot_frames])
        self.geometry = self._read_geometry()

    def _read_geometry(self) -> LegGeometry:
        m = self.model
        hips, abd, thighs, calves = [], [], [], []
        names = self.description.joint_names
        for i in range(self.description.n_legs):
            j_hip, j_thigh, j_calf = (m.getJointId(n) for n in names[3 * i : 3 * i + 3])
            hips.append(tuple(float(c) for c in m.jointPlacements[j_hip].translation))
            abd.append(float(m.jointPlacements[j_thigh].translation[1]))
            thighs.append(-float(m.jointPlacements[j_calf].translation[2]))
            calves.append(-float(m.frames[int(self.foot_frame_ids[i])].placement.translation[2]))
        return LegGeometry(
            tuple(hips),
            tuple(abd),
            float(np.mean(thighs)),
            float(np.mean(calves)),
            self.foot_radius_m,
        )

    def create_data(self) -> pin.Data:
        """A fresh ``pinocchio.Data`` (one per controller: data is scratch memory)."""
        return self.model.createData()

    @cached_property
    def stand_args(self) -> ArgumentBox:
        """Ξ of Stand: h (m), θx, θy, θz (rad); h from a kinematic scan (done once, lazily)."""
        return stand_args(self)

    @cached_property
    def walk_args(self) -> ArgumentBox:
        """Ξ of Walk: h (m), vx, vy (m/s, heading frame), wz (rad/s) (scanned lazily)."""
        return walk_args(self)

    @cached_property
    def com_offset_base(self) -> tuple[float, float, float]:
        """Centre of mass in the base frame at the nominal stance (m), from pinocchio.

        The legs move the CoM by a few mm over Stand's range, so the plans treat this
        offset as constant (the controller's feedback absorbs the rest).
        """
        data = self.create_data()
        q = pin.neutral(self.model)
        q[7:] = self.stand_joints()
        pin.centerOfMass(self.model, data, q)
        return tuple(float(c) for c in data.com[0])  # type: ignore[return-value]

    def stand_joints(self) -> np.ndarray:
        """Joint angles (nj,) of the description's nominal stance, every leg alike."""
        stance = np.asarray(self.description.nominal_stance_rad, dtype=float)
        return np.tile(stance, self.description.n_legs)

    def roll_joints(self, over_left: bool) -> np.ndarray:
        """Joint angles (nj,) of Roll's pose for rolling over the trunk's left side (or,
        mirrored, its right): left legs tuck and right legs push, or the reverse.

        Legs are in ``description.leg_names`` order, whose names end in "L" or "R"."""
        push = np.asarray(self.params.roll_push_leg_rad, dtype=float)
        tuck = np.asarray(self.params.roll_tuck_leg_rad, dtype=float)
        left, right = tuck, push
        if not over_left:  # the mirror image: the sides swap roles, the hips change sign
            flip = np.array([-1.0, 1.0, 1.0])
            left, right = push * flip, tuck * flip
        legs = [left if leg.endswith("L") else right for leg in self.description.leg_names]
        return np.concatenate(legs)

    def lie_joints(self) -> np.ndarray:
        """Joint angles (nj,) of Lie's goal (every leg at ``lie_leg_rad``)."""
        return np.tile(np.asarray(self.params.lie_leg_rad, dtype=float), self.description.n_legs)


@cache
def robot_for(description: QuadrupedDescription, params: ControlParams) -> Robot:
    """The :class:`Robot` of ``description`` with ``params``, built once per process per
    pair (treat it as read-only): a robot bundle's control side."""
    return Robot(description, params)


def default_robot() -> Robot:
    """The A1 (built once per process; treat it as read-only). Used only as the default of
    constructors: primitives and controllers keep and use their own ``robot``."""
    return robot_for(A1, A1_CONTROL)


# The argument boxes Ξ of Stand and Walk, with bounds derived from the leg kinematics.
#
# Design choices fix the attitude and speed ranges; the height range then follows from
# the kinematics: h is admitted when, at every corner of the other arguments' box, every
# leg reaches its foot with joints at least ``params.joint_margin_rad`` inside their
# limits and a hip-to-foot distance at most ``params.reach_fraction`` of the leg's length
# (a straight leg is singular and cannot push). The search is a scan in 1 mm steps (the
# box is kinematically feasible everywhere inside, since the feasible heights at each
# corner form one interval).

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


def _height_interval(feasible_at: Callable[[float], bool]) -> tuple[float, float]:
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
    """Ξ of Stand: h (m), θx, θy, θz (rad) (:attr:`Robot.stand_args` caches it)."""
    h_lo, h_hi = stand_height_range_m(robot)
    r, p, y = robot.params.stand_attitude_rad
    return ArgumentBox(
        ("h", "theta_x", "theta_y", "theta_z"),
        (h_lo, -r, -p, -y),
        (h_hi, r, p, y),
        ("m", "rad", "rad", "rad"),
    )


def walk_args(robot: Robot) -> ArgumentBox:
    """Ξ of Walk: h (m), vx, vy (m/s, heading frame), wz (rad/s) (:attr:`Robot.walk_args`)."""
    h_lo, h_hi = walk_height_range_m(robot)
    vx, vy, wz = robot.params.walk_command
    return ArgumentBox(
        ("h", "vx", "vy", "wz"),
        (h_lo, -vx, -vy, -wz),
        (h_hi, vx, vy, wz),
        ("m", "m/s", "m/s", "rad/s"),
    )
