"""An exact reference: Dijkstra over a gridded (ξ, t0, Δt) version of a graph.

Every primitive's arguments, initial times and durations are restricted to a grid:
ξ on ``n_args`` points per argument, t0 on ``n_t0`` points of its range and Δt on
Δt_min + ``n_dt`` points of [0, dt_extra_max_s] (the planner's sampling ranges). Over that
discrete graph Dijkstra returns the cheapest path to a state from which the goal transfer
applies, plus that transfer — the optimum the sampling planner is measured against.
"""

from __future__ import annotations

import heapq
import itertools
import math
from typing import NamedTuple, TypeAlias

import numpy as np

from mp_ompl.errors import UnavailableError
from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.path import Step
from mp_ompl.validation import check_state

#: The steps that led to a heap entry, newest first, as nested (step, rest) pairs.
_Back: TypeAlias = "tuple[Step, _Back] | None"


class GridOptimum(NamedTuple):
    """Result of :func:`grid_optimum`.

    Attributes:
        cost: optimal cost on the grid (inf when no path was found).
        steps: the optimal path, ending with the goal transfer (empty when none).
        expanded: states expanded.
        exhausted: True if the search space was exhausted without reaching the goal (as
            opposed to stopping at ``max_expansions``).
    """

    cost: float
    steps: tuple[Step, ...]
    expanded: int
    exhausted: bool


def _grid(low: float, high: float, n: int) -> np.ndarray:
    return np.array([low]) if high <= low or n <= 1 else np.linspace(low, high, n)


def grid_optimum(
    graph: MotionPrimitiveGraph,
    x0: object,
    *,
    n_args: int = 21,
    n_t0: int = 6,
    n_dt: int = 11,
    state_resolution: float = 0.02,
    max_expansions: int = 20000,
) -> GridOptimum:
    """Cheapest path from x0 to the goal on the gridded graph (see module docstring).

    Successor states are exact (the returned path re-propagates and its cost is exact),
    but states falling in the same cell of a ``state_resolution`` grid (in each
    coordinate of x, in the state's units) are merged, the cheapest kept: without it the
    continuum of reachable states makes the search explode. The search stops after
    ``max_expansions`` states.

    Raises:
        MalformedArrayError: x0 malformed.
        UnavailableError: the graph has exit tubes (this search composes point-wise; its
            optimum would not be a path of the graph).
    """
    if graph.has_exit_tubes:
        raise UnavailableError("grid_optimum on a graph with exit tubes", "it composes point-wise")
    x_start = check_state(x0, graph.state_dim, "x0")
    per_prim = []
    for p in graph.primitives:
        axes = [_grid(lo, hi, n_args) for lo, hi in zip(p.args.low, p.args.high, strict=True)]
        xis = [np.array(c) for c in itertools.product(*axes)] if axes else [np.empty(0)]
        t0s = _grid(p.t0_range_s[0], p.t0_range_s[1], n_t0)
        extras = _grid(0.0, p.dt_extra_max_s, n_dt)
        per_prim.append((p, xis, t0s, extras))

    inv_res = 1.0 / state_resolution

    def key(x: np.ndarray) -> bytes:
        return np.floor(x * inv_res).astype(np.int64).tobytes()

    counter = itertools.count()
    best = {key(x_start): 0.0}
    closed: set[bytes] = set()
    # Heap entries: (cost, tie, kind, state, back) with kind 0 = state, 1 = the goal.
    heap: list[tuple[float, int, int, np.ndarray, _Back]] = [(0.0, next(counter), 0, x_start, None)]
    expanded = 0
    low, high = graph.state_bounds.low, graph.state_bounds.high
    while heap:
        cost, _, kind, x, back = heapq.heappop(heap)
        if kind == 1:
            steps: list[Step] = []
            while back is not None:
                step, back = back
                steps.append(step)
            return GridOptimum(cost, tuple(reversed(steps)), expanded, False)
        kx0 = key(x)
        if cost > best.get(kx0, math.inf) or kx0 in closed:
            continue
        closed.add(kx0)
        if expanded >= max_expansions:
            return GridOptimum(math.inf, (), expanded, False)
        expanded += 1
        goal = graph.goal_transfer(x)
        if goal is not None:
            x_goal, dt_goal = goal
            g = graph.goal
            step = Step(g.primitive, g.args, g.t0_s, dt_goal)
            total = cost + graph.cost(x, x_goal)
            heapq.heappush(heap, (total, next(counter), 1, x_goal, (step, back)))
        for p, xis, t0s, extras in per_prim:
            for xi in xis:
                if p.safe_roa.margin(x, xi) < 0.0:
                    continue
                for t0 in t0s:
                    dt_min = p.dt_min(x, xi, t0)
                    for extra in extras:
                        dt = dt_min + extra
                        xn = p.setpoint(x, xi, t0 + dt)
                        if not (np.all(xn >= low) and np.all(xn <= high)):
                            continue
                        c = cost + graph.cost(x, xn)
                        kx = key(xn)
                        if kx not in closed and c < best.get(kx, math.inf):
                            best[kx] = c
                            step = Step(p.name, tuple(float(v) for v in xi), float(t0), float(dt))
                            heapq.heappush(heap, (c, next(counter), 0, xn, (step, back)))
    return GridOptimum(math.inf, (), expanded, True)
