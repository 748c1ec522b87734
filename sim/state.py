"""Conversion between MuJoCo's free-joint state and pinocchio's free-flyer convention.

Both models come from the same URDF with the legs in the same order (see
:mod:`sim.model`), so only the floating base differs:

=============  ====================================  ====================================
entry          MuJoCo ``qpos`` (19,), ``qvel`` (18,)  pinocchio ``q`` (19,), ``v`` (18,)
=============  ====================================  ====================================
base position  ``qpos[0:3]``, world, m                ``q[0:3]``, world, m (same)
orientation    ``qpos[3:7]`` quaternion **w,x,y,z**   ``q[3:7]`` quaternion **x,y,z,w**
linear vel.    ``qvel[0:3]`` origin, **world** frame  ``v[0:3]`` origin, **base** frame
angular vel.   ``qvel[3:6]`` base frame               ``v[3:6]`` base frame (same)
joints         ``qpos[7:]``, ``qvel[6:]``             ``q[7:]``, ``v[6:]`` (same order)
=============  ====================================  ====================================

so ``v[0:3] = R^T qvel[0:3]`` with ``R`` the base orientation (base to world). Every
function writes into ``out`` when given one (no allocation on the hot path).
"""

from __future__ import annotations

import mujoco
import numpy as np

from mp_ompl.errors import MalformedArrayError, OutOfRangeError
from robots import A1, QuadrupedDescription

#: Sizes of the A1's q and v (kept for callers that name them; the conversions below take
#: their sizes from their arguments or from ``robot``).
NQ = A1.nq
NV = A1.nv
#: How far from 1 a quaternion's norm may be before it is rejected.
QUATERNION_NORM_TOLERANCE = 1e-6


def qpos_to_q(
    qpos: np.ndarray, out: np.ndarray | None = None, robot: QuadrupedDescription = A1
) -> np.ndarray:
    """Pinocchio ``q`` (nq,) from MuJoCo's robot ``qpos`` (its first nq entries); nq is
    ``out``'s size, or ``robot``'s without ``out``."""
    q = np.empty(robot.nq) if out is None else out
    nq = q.shape[0]
    q[0:3] = qpos[0:3]
    q[3:6] = qpos[4:7]
    q[6] = qpos[3]
    q[7:] = qpos[7:nq]
    return q


def q_to_qpos(q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """MuJoCo robot ``qpos`` (nq,) from pinocchio ``q`` (nq,)."""
    nq = q.shape[0]
    qpos = np.empty(nq) if out is None else out
    qpos[0:3] = q[0:3]
    qpos[3] = q[6]
    qpos[4:7] = q[3:6]
    qpos[7:nq] = q[7:]
    return qpos


def qvel_to_v(
    qvel: np.ndarray,
    base_rot_world: np.ndarray,
    out: np.ndarray | None = None,
    robot: QuadrupedDescription = A1,
) -> np.ndarray:
    """Pinocchio ``v`` (nv,) from MuJoCo's robot ``qvel`` and the base rotation (3, 3); nv
    is ``out``'s size, or ``robot``'s without ``out``.

    ``base_rot_world`` maps base-frame vectors to the world (MuJoCo's ``xmat`` of the trunk,
    reshaped to 3 x 3).
    """
    v = np.empty(robot.nv) if out is None else out
    nv = v.shape[0]
    np.dot(base_rot_world.T, qvel[0:3], out=v[0:3])
    v[3:] = qvel[3:nv]
    return v


def v_to_qvel(
    v: np.ndarray, base_rot_world: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """MuJoCo robot ``qvel`` (nv,) from pinocchio ``v`` (nv,) and the base rotation (3, 3)."""
    nv = v.shape[0]
    qvel = np.empty(nv) if out is None else out
    np.dot(base_rot_world, v[0:3], out=qvel[0:3])
    qvel[3:nv] = v[3:]
    return qvel


def rotation_from_q(q: np.ndarray) -> np.ndarray:
    """Base rotation (3, 3), base to world, from pinocchio ``q`` (its xyzw quaternion)."""
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.array([q[6], q[3], q[4], q[5]]))
    return rot.reshape(3, 3)


def validate_state(
    q: np.ndarray, v: np.ndarray, robot: QuadrupedDescription = A1
) -> tuple[np.ndarray, np.ndarray]:
    """Check a pinocchio-convention state of ``robot`` and return it as float64 arrays.

    Raises:
        MalformedArrayError: wrong shape, a non-finite entry, a quaternion whose norm is
            not 1 within 1e-6.
        OutOfRangeError: a joint angle outside the URDF's range (names the joint).
    """
    q = np.asarray(q, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    if q.shape != (robot.nq,):
        raise MalformedArrayError("q.shape", q.shape, f"({robot.nq},)")
    if v.shape != (robot.nv,):
        raise MalformedArrayError("v.shape", v.shape, f"({robot.nv},)")
    for label, array in (("q", q), ("v", v)):
        bad = np.flatnonzero(~np.isfinite(array))
        if bad.size:
            raise MalformedArrayError(f"{label}[{bad[0]}]", float(array[bad[0]]), "finite values")
    norm = float(np.linalg.norm(q[3:7]))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise MalformedArrayError(
            "quaternion norm |q[3:7]|",
            norm,
            f"[1 - {QUATERNION_NORM_TOLERANCE}, 1 + {QUATERNION_NORM_TOLERANCE}]",
        )
    limits = robot.joint_limits()
    for index, name in enumerate(robot.joint_names):
        angle = float(q[7 + index])
        lower, upper = float(limits.lower_rad[index]), float(limits.upper_rad[index])
        if not lower <= angle <= upper:
            raise OutOfRangeError(f"q[{name}]", angle, f"[{lower:.6f}, {upper:.6f}] rad")
    return q, v


def qpos_to_q_batch(qpos: np.ndarray) -> np.ndarray:
    """Pinocchio ``q`` rows (N, nq) from MuJoCo robot ``qpos`` rows (N, nq)."""
    q = np.empty(qpos.shape)
    q[:, 0:3] = qpos[:, 0:3]
    q[:, 3:6] = qpos[:, 4:7]
    q[:, 6] = qpos[:, 3]
    q[:, 7:] = qpos[:, 7:]
    return q


def qvel_to_v_batch(qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """Pinocchio ``v`` rows (N, nv) from MuJoCo robot ``qpos`` (N, nq) and ``qvel`` (N, nv).

    The base-frame linear velocity is ``R^T qvel[0:3]``, computed with the quaternion
    (w, u) directly: ``R^T x = x - 2 w (u x x) + 2 u x (u x x)``.
    """
    w = qpos[:, 3:4]
    u = qpos[:, 4:7]
    x = qvel[:, 0:3]
    ux = np.cross(u, x)
    v = np.empty(qvel.shape)
    v[:, 0:3] = x - 2.0 * w * ux + 2.0 * np.cross(u, ux)
    v[:, 3:] = qvel[:, 3:]
    return v
