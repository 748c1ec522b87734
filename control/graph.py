"""The A1's motion primitive graph for a commanded goal (Lie, Stand, Walk, Land over x (37,)).

``quadruped_graph(goal)`` puts the four primitives of :mod:`control.primitives`, a weighted
distance cost and the state bounds together with the commanded primitive
``Walk(h, vx, vy, wz)`` or ``Stand(h, theta_x, theta_y, theta_z)`` (or Lie / Land) as the
graph's goal. OMPL-free (the planner lives in :mod:`mp_ompl.ompl`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from control.model import Robot, default_robot
from control.primitives import PRIMITIVES, quadruped_primitives
from mp_ompl import GoalSpec, MotionPrimitiveGraph, StateBounds, WeightedDistanceCost
from mp_ompl.errors import UnknownNameError
from mp_ompl.identify import IdentifiedRoa

#: Bound on every position and velocity coordinate of x (m, rad, m/s, rad/s): loose, the
#: sets do the real work; OMPL needs finite bounds.
STATE_BOUND = 50.0
#: Cost weights: base position (m) and joints (rad) (velocities and quaternion free).
BASE_POSITION_WEIGHT = 1.0
JOINT_WEIGHT = 0.1


def quadruped_cost_weights(robot: Robot | None = None) -> np.ndarray:
    """Weights (nx,) of the graph's J(x_a, x_b) = ||W (x_b - x_a)|| (smoothed)."""
    robot = robot or default_robot()
    w = np.zeros(robot.nx)
    w[:3] = BASE_POSITION_WEIGHT
    w[7 : robot.nq] = JOINT_WEIGHT
    return w


def quadruped_state_bounds(robot: Robot | None = None) -> StateBounds:
    """Loose box bounds (nx,) of x; the quaternion within [-1, 1]."""
    nx = (robot or default_robot()).nx
    low, high = np.full(nx, -STATE_BOUND), np.full(nx, STATE_BOUND)
    low[3:7], high[3:7] = -1.0, 1.0
    return StateBounds(tuple(low), tuple(high))


def goal_args(
    primitive: str,
    args: Mapping[str, float] | Sequence[float] = (),
    robot: Robot | None = None,
) -> tuple:
    """ξ_d of ``primitive`` from a mapping (missing names take 0 if 0 is in Ξ, else Ξ's
    centre) or a full sequence, checked against ``robot``'s Ξ (the A1's by default).

    Raises:
        UnknownNameError: unknown primitive or argument name.
        ArgumentOutOfRangeError: an argument outside Ξ.
    """
    if primitive not in PRIMITIVES:
        raise UnknownNameError("primitive", primitive, PRIMITIVES)
    box = PRIMITIVES[primitive].controller_class.argument_box(robot or default_robot())
    if isinstance(args, Mapping):
        unknown = [k for k in args if k not in box.names]
        if unknown:
            raise UnknownNameError(f"{primitive} argument", unknown[0], box.names)
        values = []
        for name, lo, hi in zip(box.names, box.low, box.high, strict=True):
            default = 0.0 if lo <= 0.0 <= hi else 0.5 * (lo + hi)
            values.append(float(args.get(name, default)))
        args = values
    return tuple(float(v) for v in box.check(args, primitive))


def quadruped_graph(
    goal: str = "walk",
    args: Mapping[str, float] | Sequence[float] = (),
    *,
    ground_z_m: float = 0.0,
    robot: Robot | None = None,
    identified: Mapping[str, IdentifiedRoa] | None = None,
) -> MotionPrimitiveGraph:
    """The A1 graph with goal ``goal(args)`` over flat ground at ``ground_z_m`` (m), its
    primitives' S, convergence and tubes from the installed data files or, for those it
    names, from ``identified`` (see :func:`control.primitives.quadruped_primitives`).

    Raises:
        UnknownNameError: unknown goal primitive or argument name, or an ``identified``
            entry that names no primitive or holds another primitive's data.
        ArgumentOutOfRangeError: ξ_d outside Ξ_d.
    """
    xi = goal_args(goal, args, robot)
    return MotionPrimitiveGraph(
        quadruped_primitives(ground_z_m, robot, identified),
        WeightedDistanceCost(quadruped_cost_weights(robot)),
        GoalSpec(goal, xi),
        quadruped_state_bounds(robot),
        projection_dims=(2, 0),
    )


__all__ = ["goal_args", "quadruped_cost_weights", "quadruped_graph", "quadruped_state_bounds"]
