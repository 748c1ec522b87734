"""``chain`` and ``unreachable``: a small hybrid system where the goal needs a chain.

The state is x = (y, z): a position y (m) and a height z (m), a caricature of a legged
robot that must settle, rise to a height and move before it can dock::

    settle  Ξ = ∅            x* = (0, 0)                 S: ||x|| <= 1.2
    rise    Ξ = {z ∈ [0, 2]}  x* = (y0, z)               S: ||x|| <= 0.3 (only once settled)
    move    Ξ = {v ∈ [-1, 1]} x* = (y0 + v t, z0)        S: 1.2 <= z <= 1.8 (needs height)
    dock    Ξ = {y ∈ [1.5, 2.5]} x* = (y, 1.5)           S: |y0 - y| <= 0.25, 1.2 <= z0 <= 1.8

From x0 = (-1, 0.5) only ``settle`` applies, so the goal dock(y=2) needs at least
settle → rise → move → dock. Arguments matter: rise to z outside [1.2, 1.8] is a dead
end (move can't start), and move must cover 1.75..2.25 m with the right sign of v.
``move`` has a time-varying setpoint, so t0 matters too (starting later starts further).
``unreachable`` caps rise at z <= 1, so move never applies and dock can't be reached.

The cost is the (smoothed) Euclidean distance travelled; the optimum of the path
settle → rise → move → dock sits on two constraint boundaries (rise to the bottom of
move's band, move to the near edge of the dock): ≈ 4.4586, see ``analytic_optimum``.
"""

from __future__ import annotations

import math

import numpy as np

from mp_ompl.arguments import EMPTY, ArgumentBox
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.cost import WeightedDistanceCost
from mp_ompl.graph import GoalSpec, MotionPrimitiveGraph, StateBounds
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector
from mp_ompl.primitive import MotionPrimitive
from mp_ompl.problems.base import Problem
from mp_ompl.sets import Ball, Box, Everywhere, Intersection

START = (-1.0, 0.5)
GOAL_Y = 2.0
DOCK_Z = 1.5
DOCK_RADIUS = 0.25
#: Heights (m) at which move, and docking, are safe.
BAND = (1.2, 1.8)
SMOOTHING = 1e-4
# A closed loop that settles 1 m of error to 1 cm in about 1.3 s.
_CONVERGENCE = ExponentialConvergence(m=1.5, alpha_per_s=4.0, epsilon=1e-2)


class Settle(MotionPrimitive):
    """Return to the origin (Ξ = ∅)."""

    def __init__(self) -> None:
        super().__init__(
            "settle",
            2,
            EMPTY,
            safe_set=Everywhere(),
            safe_roa=Ball((0.0, 0.0), 1.2),
            convergence=_CONVERGENCE,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return ops.vector([0.0, 0.0])


class Rise(MotionPrimitive):
    """Rise in place to height z (m)."""

    def __init__(self, z_max: float = 2.0) -> None:
        super().__init__(
            "rise",
            2,
            ArgumentBox(("z",), (0.0,), (z_max,), ("m",)),
            safe_set=Everywhere(),
            safe_roa=Ball((0.0, 0.0), 0.3),
            convergence=_CONVERGENCE,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return ops.vector([x0[0], xi[0]])


class Move(MotionPrimitive):
    """Move at velocity v (m/s) at constant height: x*(x0, v, t) = (y0 + v t, z0)."""

    def __init__(self) -> None:
        super().__init__(
            "move",
            2,
            ArgumentBox(("v",), (-1.0,), (1.0,), ("m/s",)),
            safe_set=Box((1.0,), (2.0,), dims=(1,)),
            safe_roa=Box((BAND[0],), (BAND[1],), dims=(1,)),
            convergence=_CONVERGENCE,
            t0_range_s=(0.0, 1.0),
            dt_extra_max_s=3.0,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return ops.vector([x0[0] + xi[0] * t, x0[1]])


class Dock(MotionPrimitive):
    """Dock at position y (m), height 1.5 m, from within 0.25 m of the dock."""

    def __init__(self) -> None:
        super().__init__(
            "dock",
            2,
            ArgumentBox(("y",), (1.5,), (2.5,), ("m",)),
            safe_set=Everywhere(),
            safe_roa=Intersection(
                Ball(_dock_position, DOCK_RADIUS, dims=(0,)), Box((BAND[0],), (BAND[1],), dims=(1,))
            ),
            convergence=_CONVERGENCE,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return _dock_center(xi, ops)


def _dock_center(xi: Vector, ops: Ops) -> Vector:
    return ops.vector([xi[0], DOCK_Z])


def _dock_position(xi: Vector, ops: Ops) -> Vector:
    return ops.vector([xi[0]])


def _graph(z_max: float) -> MotionPrimitiveGraph:
    return MotionPrimitiveGraph(
        [Settle(), Rise(z_max), Move(), Dock()],
        cost=WeightedDistanceCost((1.0, 1.0), smoothing=SMOOTHING),
        goal=GoalSpec("dock", (GOAL_Y,)),
        state_bounds=StateBounds((-3.0, -1.0), (5.0, 3.0), ("y", "z")),
    )


def chain() -> Problem:
    """The reachable chain problem."""
    return Problem(
        "chain",
        _graph(2.0),
        np.array(START),
        "settle -> rise(z) -> move(v) -> dock(y=2): a 2-D chain with dead-end arguments",
    )


def unreachable() -> Problem:
    """The same graph with the chain broken (rise can't reach move's height band)."""
    return Problem(
        "unreachable",
        _graph(1.0),
        np.array(START),
        "chain with rise capped at z <= 1 m: move never applies, dock is unreachable",
    )


def analytic_optimum() -> float:
    """Optimal cost of ``chain`` over (ξ, t0, Δt) for the path settle, rise, move, dock.

    settle costs ||x0||. Rising to z, moving to y and docking at (2, 1.5) then cost
    z + |y| + ||(2 - y, 1.5 - z)||, which grows with z and with y on the feasible set
    (z ∈ [1.2, 1.8], |y - 2| <= 0.25), so the optimum is at z = 1.2, y = 1.75. (The
    smoothing δ of J adds less than δ per transfer: 4δ here.)
    """
    z, y = BAND[0], GOAL_Y - DOCK_RADIUS
    return math.hypot(*START) + z + y + math.hypot(GOAL_Y - y, DOCK_Z - z)
