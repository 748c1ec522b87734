"""The A1's primitives (control) plug into the planner and the refinement unchanged."""

import numpy as np
import pytest

from control.graph import a1_graph as _a1_graph
from mp_ompl import MotionPrimitiveGraph, reaches_goal
from mp_ompl.ompl import plan
from mp_ompl.refine import postprocess
from sim import initial_state


def a1_graph() -> MotionPrimitiveGraph:
    return _a1_graph("walk", {"h": 0.25, "vx": 0.2})


@pytest.mark.parametrize("start", ["standing", "airborne"])
def test_plan_and_refine_on_the_a1_graph(start):
    graph = a1_graph()
    s = initial_state(start)
    x0 = np.concatenate([s.q, s.v])
    result = plan(graph, x0, seed=0, time_limit_s=2.0)
    assert result.status == "exact"
    assert result.primitives[-1] == "walk"
    assert reaches_goal(graph, x0, result.steps)
    if start == "airborne":
        assert result.primitives[0] == "land"
    out = postprocess(graph, x0, result.steps, refine="nlp", prune=True)
    assert out.verified
    assert out.cost_after <= out.cost_before + 1e-12
    assert reaches_goal(graph, x0, out.steps)


def test_the_exact_lying_pose_lies_outside_every_identified_safe_roa():
    """A limit of the shipped data, pinned so that a better fit shows up: the unactuated
    lying pose (trunk on the ground, base 0.057 m high) is below the height every
    identified S admits, so no transfer applies from it and the search finds nothing.
    (The closed loop still gets up: the executive's fallback runs Land, whose controller
    stands the robot up, and plans from there; see tests/loco/test_experiments.py.)"""
    graph = a1_graph()
    s = initial_state("lying")
    x0 = np.concatenate([s.q, s.v])
    assert not any(
        p.safe_roa.contains(
            x0, np.asarray(graph.goal.args) if p.name == "walk" else np.zeros(p.args.dim)
        )
        for p in graph.primitives
    )
    assert plan(graph, x0, seed=0, time_limit_s=0.3).status != "exact"
