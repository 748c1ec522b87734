"""The deep-N family: structure, the grid reference, and our planner on it."""

import numpy as np
import pytest

from mp_ompl import reaches_goal
from mp_ompl.errors import OutOfRangeError
from mp_ompl.ompl import FeasiblePathSearch, PlanningSetup, plan
from mp_ompl.problems import PROBLEMS, load_problem
from mp_ompl.problems.deep import DEPTHS, analytic_optimum, deep_graph, minimum_transfers
from mp_ompl.problems.reference import grid_optimum

#: Seeded runs per depth; each must be solved within the problem's own time limit
#: (``Problem.time_limit_s``, well above the solve times benchmarks/bench_deep.py prints).
RUNS = {4: 10, 8: 10, 16: 5}


def test_the_family_is_registered():
    assert {f"deep-{d}" for d in DEPTHS} <= set(PROBLEMS)
    problem = load_problem("deep-8")
    assert problem.name == "deep-8" and problem.graph.goal.primitive == "finish"
    with pytest.raises(OutOfRangeError, match=r"^depth=5 not in even integers >= 2$"):
        deep_graph(5)


@pytest.mark.parametrize("depth", [4, 8, 16])
def test_seeded_runs_all_solve_exactly_with_at_least_n_transfers(depth):
    problem = load_problem(f"deep-{depth}")
    for seed in range(RUNS[depth]):
        result = plan(problem.graph, problem.start, seed=seed, time_limit_s=problem.time_limit_s)
        assert result.status == "exact", (depth, seed)
        assert len(result.steps) >= minimum_transfers(depth) >= depth
        assert reaches_goal(problem.graph, problem.start, result.steps)
        # Never cheaper than the optimum over all paths.
        assert result.cost >= analytic_optimum(depth) - 1e-9


@pytest.mark.slow
def test_deep_32_seeded_runs_solve_exactly():
    problem = load_problem("deep-32")
    for seed in range(5):
        result = plan(problem.graph, problem.start, seed=seed, time_limit_s=problem.time_limit_s)
        assert result.status == "exact", seed
        assert len(result.steps) >= 33


@pytest.mark.parametrize("batch", [1, None, 64])
def test_same_seed_same_path_scalar_and_batched(batch):
    problem = load_problem("deep-8")

    def run(seed):
        setup = PlanningSetup(problem.graph)
        x0 = setup.set_start(problem.start)
        planner = FeasiblePathSearch(setup.si, seed=seed, batch=batch)
        setup.simple_setup.setPlanner(planner)
        return setup.result(setup.simple_setup.solve(2.0), x0, "mpg")

    a, b, c = run(4), run(4), run(5)
    assert a.status == b.status == "exact"
    assert a.steps == b.steps
    np.testing.assert_array_equal(a.states, b.states)
    assert a.steps != c.steps


def test_batched_search_draws_like_the_scalar_one():
    """Same distribution of draws: over seeds, the primitives chosen at each gate (shift
    or sway) have the same frequencies within sampling error, and both find paths."""
    problem = load_problem("deep-8")
    counts = {}
    for batch in (1, 64):
        sway = total = 0
        for seed in range(12):
            setup = PlanningSetup(problem.graph)
            x0 = setup.set_start(problem.start)
            planner = FeasiblePathSearch(setup.si, seed=seed, batch=batch)
            setup.simple_setup.setPlanner(planner)
            r = setup.result(setup.simple_setup.solve(2.0), x0, "mpg")
            assert r.status == "exact"
            names = r.primitives
            sway += names.count("sway")
            total += names.count("sway") + names.count("shift")
        counts[batch] = sway / total
    # 48 line-ups each: a binomial proportion's 3-sigma band is about +-0.22.
    assert abs(counts[1] - counts[64]) < 0.25


def test_grid_optimum_matches_the_analytic_optimum_on_deep_4():
    problem = load_problem("deep-4")
    ref = grid_optimum(problem.graph, problem.start, n_args=41, n_t0=6, n_dt=6)
    assert reaches_goal(problem.graph, problem.start, ref.steps)
    opt = analytic_optimum(4)
    assert opt - 1e-9 <= ref.cost <= 1.01 * opt
