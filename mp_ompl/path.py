"""Paths through a motion primitive graph: chains of transfers (the Remark after Def. 2)."""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise
from typing import NamedTuple

import numpy as np

from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.validation import check_state


class Step(NamedTuple):
    """One transfer of a path: F_primitive(·, ξ, t0, Δt).

    Attributes:
        primitive: the primitive's name.
        args: ξ (a,).
        t0_s: initial time t0 (s).
        dt_s: duration Δt (s).
    """

    primitive: str
    args: tuple[float, ...]
    t0_s: float
    dt_s: float


class Rollout(NamedTuple):
    """The states a chain of transfers visits.

    Attributes:
        states: (len(steps) + 1, n): x0, then the state after every step.
        applied: (len(steps),) whether each transfer applied (else it returned its input).
    """

    states: np.ndarray
    applied: np.ndarray

    @property
    def all_applied(self) -> bool:
        return bool(np.all(self.applied))


def rollout(graph: MotionPrimitiveGraph, x0: object, steps: Sequence[Step]) -> Rollout:
    """Compose the transfer functions of ``steps`` from ``x0``.

    x0 is a measured state and enters S itself; every later state is a prediction and
    enters the next S robust to its primitive's exit tube (:meth:`MotionPrimitiveGraph.entry_set`).

    Raises:
        MalformedArrayError, UnknownNameError, ArgumentOutOfRangeError: malformed input.
    """
    x = check_state(x0, graph.state_dim, "x0")
    states = [x]
    applied = []
    producer = None  # the primitive whose prediction x is (None: x0, a measured state)
    for step in steps:
        k = graph.index(step.primitive)
        p = graph.primitives[k]
        xi = p.args.check(step.args, p.name)
        entry = graph.entry_set(k, producer)
        nxt = p.try_transfer(x, xi, float(step.t0_s), float(step.dt_s), entry)
        applied.append(nxt is not None)
        if nxt is not None:
            x, producer = nxt, k
        states.append(x)
    return Rollout(np.array(states), np.array(applied, dtype=bool))


def path_cost(graph: MotionPrimitiveGraph, states: np.ndarray) -> float:
    """Σ J(x_{i-1}, x_i) along a rollout's states (n_steps + 1, n)."""
    return float(sum(graph.cost(a, b) for a, b in pairwise(states)))


def goal_step_mismatch(graph: MotionPrimitiveGraph, step: Step) -> str | None:
    """Why ``step`` is not the goal transfer P_d(ξ_d) entered at t0_d, or None if it is.

    Values agree within 1e-12 (they pass through OMPL's normalised controls).
    """
    goal = graph.goal
    if step.primitive != goal.primitive:
        return f"ends in {step.primitive!r}, not {goal.primitive!r}"
    if len(step.args) != len(goal.args) or any(
        not abs(a - b) <= 1e-12 for a, b in zip(step.args, goal.args, strict=True)
    ):
        return f"goal arguments {step.args} != ξ_d {goal.args}"
    if not abs(float(step.t0_s) - goal.t0_s) <= 1e-12:
        return f"goal t0_s={step.t0_s} != {goal.t0_s}"
    return None


def reaches_goal(graph: MotionPrimitiveGraph, x0: object, steps: Sequence[Step]) -> bool:
    """Every transfer applies and the last one is the goal transfer (ξ_d, t0_d)."""
    if not steps or goal_step_mismatch(graph, steps[-1]) is not None:
        return False
    return rollout(graph, x0, steps).all_applied
