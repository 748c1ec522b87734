"""Graph construction errors, with pinned messages."""

import numpy as np
import pytest

from mp_ompl import GoalSpec, MotionPrimitiveGraph, StateBounds, WeightedDistanceCost
from mp_ompl.errors import (
    ArgumentOutOfRangeError,
    DuplicateNameError,
    MalformedArrayError,
    UnknownNameError,
)
from mp_ompl.problems import PROBLEMS, load_problem
from mp_ompl.problems.chain import Dock, Move, Rise, Settle

GRAPH = load_problem("chain").graph
COST = WeightedDistanceCost((1.0, 1.0))
BOUNDS = StateBounds((-3.0, -1.0), (5.0, 3.0))


class WideSettle(Settle):
    def __init__(self):
        super().__init__()
        self.state_dim = 3


def test_duplicate_names():
    with pytest.raises(DuplicateNameError, match=r"^primitive='rise' not in unused names"):
        MotionPrimitiveGraph([Rise(), Rise(), Dock()], COST, GoalSpec("dock", (2.0,)), BOUNDS)


def test_dimension_mismatch():
    with pytest.raises(MalformedArrayError, match=r"^settle\.state_dim=3 not in \{2\}$"):
        MotionPrimitiveGraph([Move(), WideSettle()], COST, GoalSpec("move", (0.1,)), BOUNDS)


def test_unknown_goal_primitive():
    with pytest.raises(UnknownNameError, match=r"^primitive='walk' not in {settle, rise, move}$"):
        MotionPrimitiveGraph([Settle(), Rise(), Move()], COST, GoalSpec("walk"), BOUNDS)


def test_goal_argument_outside_box():
    with pytest.raises(ArgumentOutOfRangeError, match=r"^dock.y=3 not in \[1.5, 2.5\] m$"):
        MotionPrimitiveGraph([Dock()], COST, GoalSpec("dock", (3.0,)), BOUNDS)


def test_unknown_problem():
    with pytest.raises(
        UnknownNameError, match=r"^problem='maze' not in {chain, unreachable, deep-4"
    ):
        load_problem("maze")


def test_shipped_problems_have_a_start_inside_bounds():
    for name in PROBLEMS:
        problem = load_problem(name)
        assert problem.graph.state_bounds.contains(problem.start)


def test_lookup():
    assert GRAPH.index("move") == 2
    assert GRAPH.goal_primitive.name == "dock"
    np.testing.assert_array_equal(GRAPH.goal_args, [2.0])
