"""``deep-N``: a corridor of gates whose goal needs at least N transfers.

The state is x = (s, y, z): the stage s (gates passed, dimensionless), the lateral offset
y (m) and the height z (m), a crouching robot that must line up with a narrow gate before
it can hop through it::

    shift  Ξ = {d ∈ [-1.2, 1.2] m}  x* = (s0, y0 + d, z0)            S: ready, y0 + d in gate
    sway   Ξ = {a ∈ [-0.8, 0.8] m}  x* = (s0, y0 + a sin(π t), z0 + 0.04)        S: ready
    hop    Ξ = {h ∈ [0.2, 1.0] m}   x* = (s0 + 1, 0, 0.5)     S: crouched, in gate, h >= bar
    leap   Ξ = {L ∈ [1, 3]}         x* = (s0 + L, y0, 0)                          S: ready
    finish Ξ = ∅                    x* = (G, 0, 0.5)            S: crouched, |s - G| <= 0.5

"Crouched" is the narrow band |z - 0.5| <= 0.06; "ready" is the narrower |z - 0.5| <=
0.015 with |y| <= 0.05 (settled on the centre line). Gate s is |y - c(s)| <= 0.12 with
c(s) = 0.6 cos(π s) + 0.2 sin(1.3 s) (|c| >= 0.4 at every stage, alternating sides),
under a bar at bar(s) = 0.6 + 0.2 sin(2.3 s) m. So every stage needs a line-up (shift or
sway) and a hop high enough: G = N / 2 gates (N even), N + 1 transfers with the goal.

- Narrow safe RoAs: the crouch bands, the gate; a shift is safe only onto the gate's
  footing (10 % of its Ξ), a hop only above the bar.
- Dead ends: a sway ends 4 cm higher, crouched but not ready, so one that misses the
  gate is a leaf nothing applies to; a leap lands lying (z = 0) ahead of the frontier,
  where nothing applies: the branch that looks like progress to nearest-neighbour
  planners.
- Time-varying: where a sway ends depends on t0 + Δt.
- Branching: shift or sway at every gate, leaps everywhere.

Every hop lands on the same state, so a stage's successes merge into one tree node.
The cost is the smoothed Euclidean distance travelled in (s, y, z); the optimum is in
closed form (:func:`analytic_optimum`).
"""

from __future__ import annotations

import math

import numpy as np

from mp_ompl.arguments import EMPTY, ArgumentBox
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.cost import WeightedDistanceCost
from mp_ompl.errors import OutOfRangeError
from mp_ompl.graph import GoalSpec, MotionPrimitiveGraph, StateBounds
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector
from mp_ompl.primitive import MotionPrimitive
from mp_ompl.problems.base import Problem
from mp_ompl.sets import Box, FunctionSet, Intersection

#: Depths shipped as ``deep-N``.
DEPTHS = (4, 8, 16, 32)
#: Default planning time (s) per depth: well above the solve times that
#: benchmarks/bench_deep.py prints, so a run that fails is a failure, not a slow machine.
TIME_LIMIT_S = {4: 0.5, 8: 1.0, 16: 2.0, 32: 5.0}
CROUCH_Z = 0.5
#: Half-width (m) of the crouch band in z: the safe RoAs' narrow direction.
CROUCH_HALF_M = 0.06
#: Half-width (m) of a gate.
GATE_HALF_M = 0.12
#: Shift and sway start only within this distance (m) of the corridor's centre line.
CENTER_HALF_M = 0.05
#: Half-width (m) in z of the settled crouch shift, sway and leap start from.
READY_HALF_M = 0.015
#: A sway ends this much (m) higher than it started: inside the crouch band, not settled.
SWAY_RISE_M = 0.04
SMOOTHING = 1e-4
_CONVERGENCE = ExponentialConvergence(m=1.5, alpha_per_s=4.0, epsilon=1e-2)


def gate_center(s: Scalar, ops: Ops = NUMPY) -> Scalar:
    """c(s) (m): lateral position of gate s; smooth in s, |c| >= 0.4 at integer s."""
    return 0.6 * ops.cos(math.pi * s) + 0.2 * ops.sin(1.3 * s)


def bar_height(s: Scalar, ops: Ops = NUMPY) -> Scalar:
    """bar(s) (m): height a hop through gate s must clear, in [0.4, 0.8]."""
    return 0.6 + 0.2 * ops.sin(2.3 * s)


def _clears_bar(x: Vector, xi: Vector, ops: Ops) -> Vector:
    return ops.vector([xi[0] - bar_height(x[0], ops)])


def _steps_into_gate(x: Vector, xi: Vector, ops: Ops) -> Vector:
    # A side-step is safe only onto the gate's footing: y0 + d within the gate (m).
    e = x[1] + xi[0] - gate_center(x[0], ops)
    return ops.vector([(GATE_HALF_M**2 - e * e) / (2.0 * GATE_HALF_M)])


def _crouched() -> Box:
    return Box((CROUCH_Z - CROUCH_HALF_M,), (CROUCH_Z + CROUCH_HALF_M,), dims=(2,))


def _ready() -> Box:
    # On the centre line and settled low in the crouch: where shift, sway and leap start.
    return Box(
        (-CENTER_HALF_M, CROUCH_Z - READY_HALF_M),
        (CENTER_HALF_M, CROUCH_Z + READY_HALF_M),
        dims=(1, 2),
    )


def _in_gate(x: Vector, xi: Vector, ops: Ops) -> Vector:
    # (w² - (y - c(s))²) / 2w: smooth, ≈ w - |y - c| at the boundary (m).
    e = x[1] - gate_center(x[0], ops)
    return ops.vector([(GATE_HALF_M**2 - e * e) / (2.0 * GATE_HALF_M)])


class Shift(MotionPrimitive):
    """Side-step by d (m) at constant stage and height."""

    def __init__(self) -> None:
        super().__init__(
            "shift",
            3,
            ArgumentBox(("d",), (-1.2,), (1.2,), ("m",)),
            safe_set=Box((-1.5,), (1.5,), dims=(1,)),
            safe_roa=Intersection(_crouched(), _ready(), FunctionSet(_steps_into_gate, 1)),
            convergence=_CONVERGENCE,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return ops.vector([x0[0], x0[1] + xi[0], x0[2]])


class Sway(MotionPrimitive):
    """Sway sideways with amplitude a (m): y0 + a sin(π t), time-varying."""

    def __init__(self) -> None:
        super().__init__(
            "sway",
            3,
            ArgumentBox(("a",), (-0.8,), (0.8,), ("m",)),
            safe_set=Box((-1.5,), (1.5,), dims=(1,)),
            safe_roa=Intersection(_crouched(), _ready()),
            convergence=_CONVERGENCE,
            t0_range_s=(0.0, 1.0),
            dt_extra_max_s=1.0,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return ops.vector([x0[0], x0[1] + xi[0] * ops.sin(math.pi * t), x0[2] + SWAY_RISE_M])


class Hop(MotionPrimitive):
    """Hop through the gate in front, jumping h (m) high: the next stage, crouched on the
    centre line. It clears the gate's bar only if h >= bar(s)."""

    def __init__(self) -> None:
        super().__init__(
            "hop",
            3,
            ArgumentBox(("h",), (0.2,), (1.0,), ("m",)),
            safe_set=Box((0.0,), (1.5,), dims=(2,)),
            safe_roa=Intersection(
                _crouched(),
                FunctionSet(_in_gate, 1, args_independent=True),
                FunctionSet(_clears_bar, 1),
            ),
            convergence=_CONVERGENCE,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return ops.vector([x0[0] + 1.0, 0.0, CROUCH_Z])


class Leap(MotionPrimitive):
    """Leap L stages ahead without a gate, landing lying down (a dead end)."""

    def __init__(self) -> None:
        super().__init__(
            "leap",
            3,
            ArgumentBox(("L",), (1.0,), (3.0,), ("",)),
            safe_set=Box((0.0,), (1.5,), dims=(2,)),
            safe_roa=Intersection(_crouched(), _ready()),
            convergence=_CONVERGENCE,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return ops.vector([x0[0] + xi[0], x0[1], 0.0])


class Finish(MotionPrimitive):
    """Settle at the end of the corridor (the goal), from past the last gate."""

    def __init__(self, gates: int) -> None:
        self.gates = gates
        super().__init__(
            "finish",
            3,
            EMPTY,
            safe_set=Box((-1.5,), (1.5,), dims=(1,)),
            safe_roa=Intersection(_crouched(), Box((gates - 0.5,), (gates + 0.5,), dims=(0,))),
            convergence=_CONVERGENCE,
        )

    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        return ops.vector([float(self.gates), 0.0, CROUCH_Z])


def deep_graph(depth: int) -> MotionPrimitiveGraph:
    """The graph of ``deep-<depth>`` (depth / 2 gates).

    Raises:
        OutOfRangeError: depth not an even integer >= 2.
    """
    if not (isinstance(depth, int) and depth >= 2 and depth % 2 == 0):
        raise OutOfRangeError("depth", depth, "even integers >= 2")
    gates = depth // 2
    return MotionPrimitiveGraph(
        [Shift(), Sway(), Hop(), Leap(), Finish(gates)],
        cost=WeightedDistanceCost((1.0, 1.0, 1.0), smoothing=SMOOTHING),
        goal=GoalSpec("finish"),
        state_bounds=StateBounds((-0.5, -2.0, -0.5), (gates + 3.5, 2.0, 1.5), ("s", "y", "z")),
        projection_dims=(0, 1),
    )


def deep(depth: int) -> Problem:
    """``deep-<depth>``: start crouched at gate 0's stage, on the centre line."""
    return Problem(
        f"deep-{depth}",
        deep_graph(depth),
        np.array([0.0, 0.0, CROUCH_Z]),
        f"{depth // 2} narrow gates (shift|sway, hop each) then finish: >= {depth} transfers, "
        "dead-end arguments and leaps",
        TIME_LIMIT_S.get(depth, 0.25 * depth),
    )


def minimum_transfers(depth: int) -> int:
    """Fewest transfers to the goal: a line-up and a hop per gate, then finish."""
    return depth + 1


def analytic_optimum(depth: int) -> float:
    """Optimal cost of ``deep-<depth>`` over every path (the grid optimum's target).

    Each gate takes exactly one line-up (only a ready state admits one, and a line-up
    never ends ready) from (s, 0, 0.5) to some y in the gate, then a hop to (s + 1, 0,
    0.5): J = sqrt(y² + δ²) + sqrt(1 + y² + δ²), increasing in |y|, so the optimum lines
    up with the gate's near edge |y| = |c(s)| - w. Leaps are dead ends; finish from
    (G, 0, 0.5) costs δ.
    """
    graph = deep_graph(depth)
    assert isinstance(graph.cost, WeightedDistanceCost)  # as deep_graph builds it
    delta_sq = graph.cost.smoothing**2
    total = math.sqrt(delta_sq)  # finish
    for s in range(depth // 2):
        y = abs(gate_center(float(s))) - GATE_HALF_M
        total += math.sqrt(y * y + delta_sq) + math.sqrt(1.0 + y * y + delta_sq)
    return total
