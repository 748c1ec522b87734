"""The A1's pinocchio model, its limits and the leg geometry read from it."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import pinocchio as pin

from control.description import FOOT_FRAMES, JOINT_NAMES, LEG_NAMES, a1_urdf_path

#: Size of the configuration q = (base position world (3), quaternion xyzw (4), joints (12)).
NQ = 19
#: Size of the velocity v = (base linear velocity base frame (3), angular (3), joints (12)).
NV = 18
#: Size of the full state x = (q, v).
NX = NQ + NV
#: Number of actuated joints.
NJ = 12
#: Foot sphere radius of the URDF's foot collision (m); the foot frame is the sphere centre.
FOOT_RADIUS_M = 0.02
#: Standard gravity (m/s²), as pinocchio's model uses.
GRAVITY_MPS2 = 9.81
#: Reflected rotor inertia per joint (kg·m²): the URDF has none; 0.01 is the value of
#: Unitree's ``unitree_mujoco`` a1.xml, which the simulation uses too. Without it the
#: ID-QP underestimates the torque a swing leg needs by a factor of ~2.
ARMATURE_KGM2 = 0.01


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
    """

    hip_offsets_base: tuple[tuple[float, float, float], ...]
    abduction_offsets_m: tuple[float, ...]
    thigh_length_m: float
    calf_length_m: float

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


class A1Model:
    """The pinocchio model of the A1 with free-flyer base, plus its limits.

    Args:
        armature_kgm2: rotor inertia added to every joint (kg·m²).

    Attributes:
        model: ``pinocchio.Model`` (nq=19, nv=18), legs FL, FR, RL, RR.
        q_min, q_max: (12,) joint position limits (rad), from the URDF.
        dq_max: (12,) joint velocity limits (rad/s).
        tau_max: (12,) joint torque limits (N·m).
        mass_kg: total mass (kg).
        foot_frame_ids: (4,) pinocchio frame ids of the feet.
        geometry: the leg link offsets.
    """

    def __init__(self, armature_kgm2: float = ARMATURE_KGM2) -> None:
        self.model = pin.buildModelFromUrdf(str(a1_urdf_path()), pin.JointModelFreeFlyer())
        m = self.model
        m.armature[6:] = armature_kgm2  # crba adds it to M's joint diagonal
        names = tuple(m.names[2:])
        if names != JOINT_NAMES:  # the whole package relies on this order
            raise RuntimeError(f"unexpected pinocchio joint order {names}")
        self.q_min = np.array(m.lowerPositionLimit[7:])
        self.q_max = np.array(m.upperPositionLimit[7:])
        self.dq_max = np.array(m.velocityLimit[6:])
        self.tau_max = np.array(m.effortLimit[6:])
        self.mass_kg = float(sum(inertia.mass for inertia in m.inertias))
        self.foot_frame_ids = np.array([m.getFrameId(f) for f in FOOT_FRAMES])
        self.geometry = self._read_geometry()

    def _read_geometry(self) -> LegGeometry:
        m = self.model
        hips, abd, thighs, calves = [], [], [], []
        for i, leg in enumerate(LEG_NAMES):
            j_hip = m.getJointId(f"{leg}_hip_joint")
            j_thigh = m.getJointId(f"{leg}_thigh_joint")
            j_calf = m.getJointId(f"{leg}_calf_joint")
            hips.append(tuple(float(c) for c in m.jointPlacements[j_hip].translation))
            abd.append(float(m.jointPlacements[j_thigh].translation[1]))
            thighs.append(-float(m.jointPlacements[j_calf].translation[2]))
            calves.append(-float(m.frames[int(self.foot_frame_ids[i])].placement.translation[2]))
        return LegGeometry(tuple(hips), tuple(abd), float(np.mean(thighs)), float(np.mean(calves)))

    def create_data(self) -> pin.Data:
        """A fresh ``pinocchio.Data`` (one per controller: data is scratch memory)."""
        return self.model.createData()


@cache
def a1_model() -> A1Model:
    """The shared A1 model (built once per process; treat it as read-only)."""
    return A1Model()
