"""control.graph: the A1 graph for a commanded goal plans through mp_ompl."""

import numpy as np
import pytest

from control.graph import a1_cost_weights, a1_graph, goal_args
from mp_ompl import reaches_goal
from mp_ompl.errors import ArgumentOutOfRangeError, UnknownNameError
from mp_ompl.ompl import plan
from sim import initial_state


def test_goal_args_fill_missing_names_with_zero():
    assert goal_args("walk", {"h": 0.25, "vx": 0.2}) == (0.25, 0.2, 0.0, 0.0)
    assert goal_args("stand", {"h": 0.25}) == (0.25, 0.0, 0.0, 0.0)
    assert goal_args("lie") == ()


def test_goal_args_reject_bad_input():
    with pytest.raises(UnknownNameError, match="fly"):
        goal_args("fly")
    with pytest.raises(UnknownNameError, match="speed"):
        goal_args("walk", {"speed": 1.0})
    with pytest.raises(ArgumentOutOfRangeError):
        goal_args("walk", {"h": 2.0})


def test_cost_weights_cover_position_and_joints_only():
    w = a1_cost_weights()
    assert w.shape == (37,)
    assert np.all(w[:3] == 1.0) and np.all(w[7:19] == 0.1)
    assert np.all(w[3:7] == 0.0) and np.all(w[19:] == 0.0)


@pytest.mark.parametrize(
    ("goal", "args", "start"),
    [("walk", {"h": 0.25, "vx": 0.2}, "standing"), ("stand", {"h": 0.25}, "airborne")],
)
def test_the_graph_plans_to_its_goal(goal, args, start):
    graph = a1_graph(goal, args)
    s = initial_state(start)
    x0 = np.concatenate([s.q, s.v])
    result = plan(graph, x0, seed=0, time_limit_s=2.0)
    assert result.status == "exact"
    assert result.primitives[-1] == goal
    assert reaches_goal(graph, x0, result.steps)


def test_ground_height_moves_the_contact_sets():
    s = initial_state("standing")
    x0 = np.concatenate([s.q, s.v])
    stand_low = a1_graph("stand", {"h": 0.25}).primitive("stand")
    stand_high = a1_graph("stand", {"h": 0.25}, ground_z_m=-0.5).primitive("stand")
    xi = np.array([0.25, 0.0, 0.0, 0.0])
    assert stand_low.safe_set.contains(x0, xi)
    assert not stand_high.safe_set.contains(x0, xi)  # feet 0.5 m above that ground
