"""Fixtures of the refinement tests: the shipped chain problem and feasible paths on it."""

from __future__ import annotations

import numpy as np
import pytest

from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.path import Step
from mp_ompl.problems import load_problem


@pytest.fixture(scope="session")
def chain():
    return load_problem("chain")


@pytest.fixture
def hand_path() -> tuple[Step, ...]:
    """settle → rise(1.5) → move(1.0, t0=0.5, Δt=1.5) → dock(2.0), feasible on chain."""
    return (
        Step("settle", (), 0.0, 2.0),
        Step("rise", (1.5,), 0.0, 2.0),
        Step("move", (1.0,), 0.5, 1.5),
        Step("dock", (2.0,), 0.0, 2.0),
    )


def random_feasible_path(
    graph: MotionPrimitiveGraph, x0: np.ndarray, seed: int, max_iter: int = 20000
) -> tuple[Step, ...] | None:
    """A random tree in the spirit of Algorithm 1 (uniform node, primitive, ξ, t0, Δt;
    the cheapest node with probability 0.3), independent of the OMPL planner."""
    rng = np.random.default_rng(seed)
    nodes = [(np.asarray(x0, dtype=float), -1, None, 0.0)]  # state, parent, step, cost
    best, best_cost = 0, graph.cost_to_go(nodes[0][0])
    for _ in range(max_iter):
        i = best if rng.random() < 0.3 else int(rng.integers(len(nodes)))
        x = nodes[i][0]
        p = graph.primitives[int(rng.integers(len(graph.primitives)))]
        xi = p.args.denormalize(rng.random(p.args.dim))
        t0 = float(rng.uniform(*p.t0_range_s))
        if p.safe_roa.margin(x, xi) < 0.0:
            continue
        dt = p.dt_min(x, xi, t0) + float(rng.uniform(0.0, p.dt_extra_max_s))
        nxt = p.try_transfer(x, xi, t0, dt)
        if nxt is None or np.array_equal(nxt, x):
            continue
        cost = nodes[i][3] + graph.cost(x, nxt)
        nodes.append((nxt, i, Step(p.name, tuple(float(v) for v in xi), t0, dt), cost))
        k = len(nodes) - 1
        if cost + graph.cost_to_go(nxt) < best_cost:
            best, best_cost = k, cost + graph.cost_to_go(nxt)
        goal = graph.goal_transfer(nxt)
        if goal is not None:
            g = graph.goal
            steps = [Step(g.primitive, g.args, g.t0_s, float(goal[1]))]
            while nodes[k][1] >= 0:
                steps.append(nodes[k][2])
                k = nodes[k][1]
            return tuple(reversed(steps))
    return None


@pytest.fixture(scope="session")
def random_paths(chain):
    """50 feasible chain paths from the independent random search (seeds 0-49)."""
    paths = [random_feasible_path(chain.graph, chain.start, s) for s in range(50)]
    assert all(p is not None for p in paths)
    return paths
