"""Node pruning."""

from __future__ import annotations

import pytest

from mp_ompl.path import Step, reaches_goal
from mp_ompl.refine import prune_path, require_feasible


def test_an_inserted_duplicate_node_is_removed(chain, hand_path):
    steps = (hand_path[0], Step("settle", (), 0.0, 1.0), *hand_path[1:])
    path = require_feasible(chain.graph, chain.start, steps)
    pruned, removed = prune_path(chain.graph, chain.start, path)
    assert removed == 1
    assert pruned.steps == hand_path
    assert pruned.cost <= path.cost


def test_an_inserted_detour_is_removed_and_the_cost_drops(chain, hand_path):
    # settle, rise to 0.25 m, settle again, then the original rise: two needless nodes
    detour = (Step("rise", (0.25,), 0.0, 2.0), Step("settle", (), 0.0, 2.0))
    steps = (hand_path[0], *detour, *hand_path[1:])
    path = require_feasible(chain.graph, chain.start, steps)
    pruned, removed = prune_path(chain.graph, chain.start, path)
    assert removed == 2
    assert pruned.steps == hand_path
    assert pruned.cost == pytest.approx(path.cost - 0.5, abs=1e-3)


def test_needed_nodes_stay(chain, hand_path):
    path = require_feasible(chain.graph, chain.start, hand_path)
    pruned, removed = prune_path(chain.graph, chain.start, path)
    assert removed == 0 and pruned.steps == hand_path


def test_a_node_is_kept_when_bypassing_it_is_infeasible(chain, hand_path):
    # two moves of 1 m each: either alone ends 1 m short of the dock
    halves = (Step("move", (1.0,), 0.0, 1.0), Step("move", (1.0,), 0.0, 1.0))
    steps = (*hand_path[:2], *halves, hand_path[3])
    path = require_feasible(chain.graph, chain.start, steps)
    pruned, removed = prune_path(chain.graph, chain.start, path)
    assert removed == 0 and pruned.steps == steps


def test_pruning_never_raises_the_cost_and_stays_feasible(chain, random_paths):
    removed_total = 0
    for steps in random_paths:
        path = require_feasible(chain.graph, chain.start, steps)
        pruned, removed = prune_path(chain.graph, chain.start, path)
        removed_total += removed
        assert pruned.cost <= path.cost
        assert len(pruned.steps) == len(path.steps) - removed
        assert reaches_goal(chain.graph, chain.start, pruned.steps)
    assert removed_total > 0  # the random search does produce removable nodes
