"""postprocess: pruning and refinement alternated, on the planner's paths."""

from __future__ import annotations

import numpy as np
import pytest

from mp_ompl.errors import MalformedArrayError, OutOfRangeError, UnknownNameError
from mp_ompl.ompl import plan
from mp_ompl.path import Step, path_cost, reaches_goal, rollout
from mp_ompl.problems import load_problem
from mp_ompl.refine import InfeasiblePathError, Refiner, postprocess, require_feasible

SEEDS = range(100)


@pytest.fixture(scope="module")
def planned(chain):
    """The planner's exact chain paths for seeds 0-99."""
    results = [plan(chain.graph, chain.start, seed=s, time_limit_s=1.0) for s in SEEDS]
    exact = [r.steps for r in results if r.status == "exact"]
    assert len(exact) >= 99
    return exact


def _check(chain, steps, out):
    """The result is feasible by an independent rollout and never costs more."""
    roll = rollout(chain.graph, chain.start, out.steps)
    assert reaches_goal(chain.graph, chain.start, out.steps)
    np.testing.assert_array_equal(out.states, roll.states)
    assert out.cost_after == path_cost(chain.graph, roll.states)
    assert out.cost_before == require_feasible(chain.graph, chain.start, steps).cost
    assert out.cost_after <= out.cost_before
    assert out.nodes_before == len(steps) and out.nodes_after == len(out.steps)
    assert out.verified


@pytest.mark.parametrize("refine", ["nlp", pytest.param("gradient", marks=pytest.mark.slow)])
def test_100_planner_paths_refine_to_feasible_paths_never_costlier(chain, planned, refine):
    costs = []
    for steps in planned:
        out = postprocess(chain.graph, chain.start, steps, refine=refine, prune=True)
        _check(chain, steps, out)
        costs.append((out.cost_before, out.cost_after))
    before, after = np.array(costs).T
    # and it is worth it: the median path gets >= 5 % cheaper
    assert np.median(after / before) < 0.95


def test_random_search_paths_with_prune_only(chain, random_paths):
    for steps in random_paths:
        out = postprocess(chain.graph, chain.start, steps, refine="none", prune=True)
        _check(chain, steps, out)
        assert out.refinements == 0 and out.rounds == 0


def test_switched_off_leaves_the_path_alone(chain, hand_path):
    out = postprocess(chain.graph, chain.start, hand_path, refine="none", prune=False)
    assert out.steps == hand_path
    assert out.cost_after == out.cost_before


def test_pruning_and_refinement_alternate(chain, hand_path):
    """A redundant settle is pruned first; the NLP then refines the shorter path."""
    steps = (hand_path[0], Step("settle", (), 0.0, 1.0), *hand_path[1:])
    out = postprocess(chain.graph, chain.start, steps, refine="nlp", prune=True)
    _check(chain, steps, out)
    assert out.pruned == 1 and out.nodes_after == 4 and out.refinements >= 1
    assert out.primitives == ("settle", "rise", "move", "dock")


def test_an_infeasible_or_approximate_path_is_refused(chain, hand_path):
    unreachable = load_problem("unreachable")
    res = plan(unreachable.graph, unreachable.start, seed=0, time_limit_s=0.05)
    assert res.status != "exact"
    with pytest.raises(InfeasiblePathError):
        postprocess(unreachable.graph, unreachable.start, res.steps)
    bad = (*hand_path[:2], Step("move", (1.0,), 0.5, 0.5), hand_path[3])
    message = r"^path\[2\]='move: dt_s=0\.5 < dt_min=1\.07939 s' not in a feasible path"
    with pytest.raises(InfeasiblePathError, match=message):
        postprocess(chain.graph, chain.start, bad)


def test_bad_arguments_name_the_field(chain, hand_path):
    with pytest.raises(UnknownNameError, match="refinement='newton' not in"):
        postprocess(chain.graph, chain.start, hand_path, refine="newton")
    with pytest.raises(OutOfRangeError, match="max_rounds=0 not in"):
        postprocess(chain.graph, chain.start, hand_path, max_rounds=0)
    with pytest.raises(MalformedArrayError, match=r"x0\[1\]=nan not in finite values"):
        postprocess(chain.graph, [0.0, float("nan")], hand_path)


class _Proposes(Refiner):
    """A refiner that proposes fixed candidates (to test the safeguard around any
    refiner): each candidate is re-verified, and only a cheaper feasible one is kept."""

    name = "fixed"

    def __init__(self, candidates):
        self.candidates = candidates

    def propose(self, graph, x0, path):
        return ((c, True) for c in self.candidates)


def test_unverifiable_or_costlier_proposals_leave_the_last_verified_path(chain, hand_path):
    infeasible = (*hand_path[:2], Step("move", (1.0,), 0.5, 0.5), hand_path[3])
    costlier = (hand_path[0], Step("rise", (1.8,), 0.0, 2.0), *hand_path[2:])
    out = postprocess(chain.graph, chain.start, hand_path, refine=_Proposes([infeasible, costlier]))
    assert out.steps == hand_path and out.cost_after == out.cost_before
    assert out.rejected == 2 and out.refinements == 0
    # rise to 1.2 m and move 1.75 m: 0.16 cheaper than the hand path
    better = (
        hand_path[0],
        Step("rise", (1.2,), 0.0, 2.0),
        Step("move", (1.0,), 0.5, 1.25),
        hand_path[3],
    )
    out = postprocess(chain.graph, chain.start, hand_path, refine=_Proposes([infeasible, better]))
    assert out.steps == better and out.rejected == 1
    assert out.cost_after == pytest.approx(out.cost_before - 0.16, abs=0.01)
