"""The A1's primitives (control) plug into the planner and the refinement unchanged."""

import numpy as np
import pytest

from control.primitives import a1_primitives
from mp_ompl import GoalSpec, MotionPrimitiveGraph, StateBounds, WeightedDistanceCost, reaches_goal
from mp_ompl.ompl import plan
from mp_ompl.refine import postprocess
from sim import initial_state

N = 37  # x = (q, v)


def a1_graph() -> MotionPrimitiveGraph:
    low, high = np.full(N, -50.0), np.full(N, 50.0)
    low[3:7], high[3:7] = -1.0, 1.0  # quaternion
    weights = np.zeros(N)
    weights[:3] = 1.0  # base position (m)
    weights[7:19] = 0.1  # joints (rad)
    return MotionPrimitiveGraph(
        a1_primitives(),
        WeightedDistanceCost(weights),
        GoalSpec("walk", (0.25, 0.2, 0.0, 0.0)),
        StateBounds(tuple(low), tuple(high)),
        projection_dims=(2, 0),
    )


@pytest.mark.parametrize("start", ["standing", "airborne", "lying"])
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
