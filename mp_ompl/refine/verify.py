"""Numeric re-verification of a path: propagate the transfer functions, check the goal."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.path import Rollout, Step, goal_step_mismatch, path_cost, rollout
from mp_ompl.refine.errors import InfeasiblePathError


class VerifiedPath(NamedTuple):
    """A path that re-propagated from x0 to the goal through the transfer functions.

    Attributes:
        steps: the transfers; the last is the goal primitive with ξ_d.
        states: (len(steps) + 1, n) states of the numeric rollout.
        cost: Σ J(x_{i-1}, x_i) along ``states``.
    """

    steps: tuple[Step, ...]
    states: np.ndarray
    cost: float


def _check(
    graph: MotionPrimitiveGraph, x0: np.ndarray, steps: Sequence[Step], explain: bool = True
) -> tuple[Rollout | None, tuple[int, str] | None]:
    """(rollout, None) for a feasible path, else (None, (index, reason)); the reason of a
    transfer that does not apply is only worked out when ``explain`` (pruning tries many
    infeasible paths and formatting states is slow)."""
    if not steps:
        return None, (-1, "no steps")
    names = graph.names
    for i, step in enumerate(steps):
        if step.primitive not in names:
            return None, (i, f"unknown primitive {step.primitive!r}")
        box = graph.primitive(step.primitive).args
        name = step.primitive
        if len(step.args) != box.dim:
            return None, (i, f"{name}: {len(step.args)} arguments, expected {box.dim}")
        # plain float comparisons: NaN fails every one of them
        for v, lo, hi in zip(step.args, box.low, box.high, strict=True):
            if not (lo <= v <= hi):
                return None, (i, f"{name}: arguments {step.args} outside Ξ")
        if not (0.0 <= step.t0_s < math.inf and 0.0 <= step.dt_s < math.inf):
            return None, (i, f"{name}: t0_s={step.t0_s}, dt_s={step.dt_s} must be finite and >= 0")
    mismatch = goal_step_mismatch(graph, steps[-1])
    if mismatch is not None:
        return None, (len(steps) - 1, mismatch)
    roll = rollout(graph, x0, steps)
    if roll.all_applied:
        return roll, None
    i = int(np.flatnonzero(~roll.applied)[0])
    if not explain:
        return None, (i, "")
    p = graph.primitive(steps[i].primitive)
    x, xi = roll.states[i], np.asarray(steps[i].args, dtype=float)
    # Steps before i all applied: x is step i-1's prediction (x0 itself for i = 0).
    producer = graph.index(steps[i - 1].primitive) if i else None
    margin = graph.entry_set(graph.index(p.name), producer).margin(x, xi)
    if margin < 0.0:
        return None, (i, f"{p.name}: input state {x} outside S (margin {margin:.3g})")
    dt_min = p.dt_min(x, xi, float(steps[i].t0_s))
    return None, (i, f"{p.name}: dt_s={steps[i].dt_s:.6g} < dt_min={dt_min:.6g} s")


def verify_path(
    graph: MotionPrimitiveGraph, x0: np.ndarray, steps: Sequence[Step]
) -> VerifiedPath | None:
    """The path with its numeric rollout and cost, or None if it is infeasible.

    Feasible: every transfer applies (x_{i-1} ∈ S_i(ξ_i), Δt_i >= Δt_min, ξ_i ∈ Ξ_i) and
    the last step is the goal primitive with ξ_d, entered at the goal's t0.
    """
    roll, _ = _check(graph, x0, steps, explain=False)
    if roll is None:
        return None
    return VerifiedPath(tuple(steps), roll.states, path_cost(graph, roll.states))


def require_feasible(
    graph: MotionPrimitiveGraph, x0: np.ndarray, steps: Sequence[Step]
) -> VerifiedPath:
    """Like :func:`verify_path`, but raises on an infeasible path.

    Raises:
        InfeasiblePathError: the first step that fails, and why.
    """
    roll, why = _check(graph, x0, steps)
    if roll is None:
        assert why is not None  # _check gives a reason with every rejected path
        raise InfeasiblePathError(*why)
    return VerifiedPath(tuple(steps), roll.states, path_cost(graph, roll.states))
