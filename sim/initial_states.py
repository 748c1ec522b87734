"""Initial states of the A1 in pinocchio's convention (see :mod:`sim.state`).

Four named starts, looked up with :func:`initial_state` (the control CLI's ``--start``
takes ``lying``, ``standing`` and ``airborne``):

- ``standing``: nominal stance, all four feet touching flat ground, zero velocity;
- ``lying``: unactuated on the ground — trunk box resting on the ground, legs folded and
  splayed beside the body (every leg geom at or above the ground);
- ``supine``: unactuated on its back, legs folded as for ``lying`` (pointing up), the
  start no primitive's safe region reaches (a fall that turned the robot over);
- ``airborne``: nominal stance in the air (default base height 0.5 m) with an optional
  linear and angular velocity — a drop, or a toss when the velocity is horizontal.

Heights are of the base (trunk) frame origin above ``ground_z_m``; arenas whose spawn
surface is raised (the ledge) pass their ``spawn_height_m`` as ``ground_z_m``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import cache
from typing import NamedTuple

import mujoco
import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from robots import A1, QuadrupedDescription
from sim.model import build_spec
from sim.state import q_to_qpos, validate_state

#: The A1's nominal stance per leg (hip, thigh, calf), rad (its description's; the builders
#: below take ``robot.nominal_stance_rad`` of the robot they are given).
NOMINAL_STANCE_RAD: tuple[float, float, float] = A1.nominal_stance_rad
#: The A1's folded legs for lying (left legs; right legs mirror the hip), rad.
LYING_RAD: tuple[float, float, float] = A1.lying_rad
#: How far the standing feet start inside the ground, m. MuJoCo's soft contacts hold a
#: standing robot about a millimetre into the ground (under a joint PD hold), so starting
#: at 1 mm means the foot contacts exist at t = 0 and the robot neither drops nor bounces.
STANDING_PENETRATION_M = 0.001


class InitialState(NamedTuple):
    """A robot state in pinocchio's convention: ``q`` (19,), ``v`` (18,)."""

    q: np.ndarray
    v: np.ndarray


def leg_joints(per_leg_rad: Sequence[float], robot: QuadrupedDescription = A1) -> np.ndarray:
    """All joint angles (n_joints,) from one leg's (hip, thigh, calf), mirroring the hip.

    Left legs (names ending in ``L``: FL, RL) take ``hip``, right legs take ``-hip`` so a
    positive hip angle splays every leg outwards. Legs in ``robot.leg_names`` order.
    """
    hip, thigh, calf = (float(x) for x in per_leg_rad)
    legs = [(hip if leg.endswith("L") else -hip, thigh, calf) for leg in robot.leg_names]
    return np.array([angle for leg in legs for angle in leg])


@cache
def _kinematics(
    robot: QuadrupedDescription = A1,
) -> tuple[mujoco.MjModel, mujoco.MjData, np.ndarray]:
    model = build_spec(None, robot).compile()
    sites = np.array([model.site(name).id for name in robot.foot_frames])
    return model, mujoco.MjData(model), sites


def _quat_xyzw_from_rpy(rpy_rad: Sequence[float]) -> np.ndarray:
    roll, pitch, yaw = (float(a) for a in rpy_rad)
    wxyz = np.empty(4)
    mujoco.mju_euler2Quat(wxyz, np.array([roll, pitch, yaw]), "XYZ")
    return np.array([wxyz[1], wxyz[2], wxyz[3], wxyz[0]])


def foot_heights_m(joints_rad: np.ndarray, robot: QuadrupedDescription = A1) -> np.ndarray:
    """Foot-frame heights (n_legs,) below the base origin (base level at z = 0), m."""
    model, data, sites = _kinematics(robot)
    q = np.zeros(robot.nq)
    q[6] = 1.0
    q[7:] = joints_rad
    q_to_qpos(q, out=data.qpos)
    mujoco.mj_kinematics(model, data)
    return data.site_xpos[sites, 2].copy()


def _pose(
    base_pos_world_m: Sequence[float], rpy_rad: Sequence[float], joints_rad: np.ndarray
) -> np.ndarray:
    q = np.empty(7 + len(joints_rad))
    q[0:3] = base_pos_world_m
    q[3:7] = _quat_xyzw_from_rpy(rpy_rad)
    q[7:] = joints_rad
    return q


def standing_state(
    *,
    ground_z_m: float = 0.0,
    stance_rad: Sequence[float] | None = None,
    base_xy_m: Sequence[float] = (0.0, 0.0),
    yaw_rad: float = 0.0,
    robot: QuadrupedDescription = A1,
) -> InitialState:
    """Standing still, level, all feet on flat ground at height ``ground_z_m``.

    The base height follows from the leg kinematics: the lowest foot sphere touches the
    ground, :data:`STANDING_PENETRATION_M` deep. ``stance_rad`` None: the robot's
    ``nominal_stance_rad``.

    Raises:
        OutOfRangeError: a stance angle outside the joint range.
    """
    joints = leg_joints(robot.nominal_stance_rad if stance_rad is None else stance_rad, robot)
    base_z = (
        ground_z_m
        + robot.foot_radius_m()
        - STANDING_PENETRATION_M
        - float(foot_heights_m(joints, robot).min())
    )
    q = _pose((base_xy_m[0], base_xy_m[1], base_z), (0.0, 0.0, yaw_rad), joints)
    return InitialState(*validate_state(q, np.zeros(robot.nv), robot))


def lying_state(
    *,
    ground_z_m: float = 0.0,
    folded_rad: Sequence[float] | None = None,
    base_xy_m: Sequence[float] = (0.0, 0.0),
    yaw_rad: float = 0.0,
    robot: QuadrupedDescription = A1,
) -> InitialState:
    """Lying still, unactuated: trunk box on the ground, legs folded beside the body
    (``folded_rad`` None: the robot's ``lying_rad``).

    Raises:
        OutOfRangeError: a folded angle outside the joint range.
    """
    joints = leg_joints(robot.lying_rad if folded_rad is None else folded_rad, robot)
    base_z = ground_z_m + robot.trunk_half_extents_m()[2]
    q = _pose((base_xy_m[0], base_xy_m[1], base_z), (0.0, 0.0, yaw_rad), joints)
    return InitialState(*validate_state(q, np.zeros(robot.nv), robot))


def supine_state(
    *,
    ground_z_m: float = 0.0,
    folded_rad: Sequence[float] | None = None,
    base_xy_m: Sequence[float] = (0.0, 0.0),
    yaw_rad: float = 0.0,
    roll_offset_rad: float = 0.0,
    robot: QuadrupedDescription = A1,
) -> InitialState:
    """On its back, unactuated: trunk box top down on the ground (rolled by pi plus
    ``roll_offset_rad``), legs folded and pointing up (``folded_rad`` None: the robot's
    ``lying_rad``).

    Raises:
        OutOfRangeError: a folded angle outside the joint range, or ``roll_offset_rad``
            outside [-pi/2, pi/2].
    """
    if not -0.5 * np.pi <= roll_offset_rad <= 0.5 * np.pi:
        raise OutOfRangeError("roll_offset_rad", roll_offset_rad, "[-pi/2, pi/2] rad")
    # The box's corner when tilted off its face, with 1 mm to spare: it settles from there.
    _, hy, hz = robot.trunk_half_extents_m()
    a = abs(roll_offset_rad)
    base_z = ground_z_m + hz * np.cos(a) + hy * np.sin(a) + 0.001
    q = _pose(
        (base_xy_m[0], base_xy_m[1], base_z),
        (np.pi + roll_offset_rad, 0.0, yaw_rad),
        leg_joints(robot.lying_rad if folded_rad is None else folded_rad, robot),
    )
    return InitialState(*validate_state(q, np.zeros(robot.nv), robot))


def airborne_min_height_m(
    *,
    rpy_rad: Sequence[float] = (0.0, 0.0, 0.0),
    stance_rad: Sequence[float] | None = None,
    robot: QuadrupedDescription = A1,
) -> float:
    """The lowest base height above the ground (m) at which the pose's feet clear it
    (``stance_rad`` None: the robot's ``nominal_stance_rad``).

    The feet of a tilted stance hang lower, so a toss sampler lifts its draw to this.
    """
    stance = robot.nominal_stance_rad if stance_rad is None else stance_rad
    q = _pose((0.0, 0.0, 0.0), rpy_rad, leg_joints(stance, robot))
    model, data, sites = _kinematics(robot)
    q_to_qpos(q, out=data.qpos)
    mujoco.mj_kinematics(model, data)
    return robot.foot_radius_m() - float(data.site_xpos[sites, 2].min())


def airborne_state(
    *,
    height_m: float = 0.5,
    ground_z_m: float = 0.0,
    velocity_world_mps: Sequence[float] = (0.0, 0.0, 0.0),
    angular_velocity_world_radps: Sequence[float] = (0.0, 0.0, 0.0),
    rpy_rad: Sequence[float] = (0.0, 0.0, 0.0),
    stance_rad: Sequence[float] | None = None,
    base_xy_m: Sequence[float] = (0.0, 0.0),
    robot: QuadrupedDescription = A1,
) -> InitialState:
    """In the air: base ``height_m`` above the ground, given world-frame velocities
    (``stance_rad`` None: the robot's ``nominal_stance_rad``).

    Velocities are given in the world frame (how a toss is described) and converted to
    pinocchio's base-frame ``v``.

    Raises:
        OutOfRangeError: the feet would start below the ground.
        OutOfRangeError: a stance angle outside the joint range.
    """
    stance = robot.nominal_stance_rad if stance_rad is None else stance_rad
    joints = leg_joints(stance, robot)
    q = _pose((base_xy_m[0], base_xy_m[1], ground_z_m + height_m), rpy_rad, joints)
    model, data, _ = _kinematics(robot)
    min_height = airborne_min_height_m(rpy_rad=rpy_rad, stance_rad=stance, robot=robot)
    if height_m < min_height:
        raise OutOfRangeError(
            "height_m", height_m, f"[{min_height:.4f}, inf) m for this pose (feet below ground)"
        )
    q_to_qpos(q, out=data.qpos)
    mujoco.mj_kinematics(model, data)
    rot = data.xmat[model.body(robot.trunk_body).id].reshape(3, 3)
    v = np.zeros(robot.nv)
    v[0:3] = rot.T @ np.asarray(velocity_world_mps, dtype=np.float64)
    v[3:6] = rot.T @ np.asarray(angular_velocity_world_radps, dtype=np.float64)
    return InitialState(*validate_state(q, v, robot))


#: Name-based lookup of the initial-state builders (the control CLI's ``--start``).
INITIAL_STATES: dict[str, Callable[..., InitialState]] = {
    "standing": standing_state,
    "lying": lying_state,
    "supine": supine_state,
    "airborne": airborne_state,
}


def initial_state(name: str, **kwargs: object) -> InitialState:
    """Build the named initial state; keyword arguments go to its builder.

    Raises:
        UnknownNameError: ``name`` is not one of :data:`INITIAL_STATES`.
    """
    try:
        builder = INITIAL_STATES[name]
    except KeyError:
        raise UnknownNameError("initial state", name, INITIAL_STATES) from None
    return builder(**kwargs)
