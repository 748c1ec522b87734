"""The A1's primitives (control) plug into the planner and the refinement unchanged."""

import numpy as np
import pytest

from control.graph import quadruped_graph as _a1_graph
from mp_ompl import MotionPrimitiveGraph, reaches_goal
from mp_ompl.ompl import plan
from mp_ompl.refine import postprocess
from sim import initial_state


def quadruped_graph() -> MotionPrimitiveGraph:
    return _a1_graph("walk", {"h": 0.25, "vx": 0.2})


@pytest.mark.parametrize("start", ["standing", "airborne"])
def test_plan_and_refine_on_the_a1_graph(start):
    graph = quadruped_graph()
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


def test_from_the_exact_lying_pose_the_search_gets_up_through_a_measured_s():
    """The unactuated lying pose (trunk on the ground, base 0.057 m high) lies in the
    resting mode of Land's identified S (Land got up from every sampled lying start), so
    the search finds a path from it, and every transfer on it applies."""
    graph = quadruped_graph()
    s = initial_state("lying")
    x0 = np.concatenate([s.q, s.v])
    prims = {p.name: p for p in graph.primitives}
    assert prims["land"].safe_roa.contains(x0, np.zeros(0))
    assert not prims["walk"].safe_roa.contains(x0, np.asarray(graph.goal.args))
    result = plan(graph, x0, seed=0, time_limit_s=2.0)
    assert result.status == "exact"
    assert result.primitives[0] in ("land", "lie") and result.primitives[-1] == "walk"
    assert reaches_goal(graph, x0, result.steps)
