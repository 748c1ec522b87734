"""A quadruped's control-side robot object: its pinocchio model, limits, leg geometry,
poses and the design bounds of its primitives' arguments, all from one description."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache, cached_property
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from mp_ompl.errors import SolverError
from robots import A1, QuadrupedDescription

if TYPE_CHECKING:
    from mp_ompl.arguments import ArgumentBox

#: Standard gravity (m/s²), as pinocchio's model uses.
GRAVITY_MPS2 = 9.81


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
            supine start; measured with Roll's timing in tests/loco/test_roll.py: 7 of 8
            starts on the back and 8 of 8 on the side end on the belly (see
            :class:`control.controllers.roll.RollController`).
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


#: The A1's control parameters.
A1_CONTROL = ControlParams()


@dataclass(frozen=True)
class LegGeometry:
    """Link offsets of the A1's 3-DOF legs, read from the pinocchio model (m).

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
        from control.arguments import stand_args

        return stand_args(self)

    @cached_property
    def walk_args(self) -> ArgumentBox:
        """Ξ of Walk: h (m), vx, vy (m/s, heading frame), wz (rad/s) (scanned lazily)."""
        from control.arguments import walk_args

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
def default_robot() -> Robot:
    """The A1 (built once per process; treat it as read-only). Used only as the default of
    constructors: primitives and controllers keep and use their own ``robot``."""
    return Robot()
