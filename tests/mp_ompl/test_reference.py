"""The grid-optimum reference (Dijkstra over a gridded (ξ, t0, Δt) graph)."""

import math

import pytest

from mp_ompl import path_cost, reaches_goal, rollout
from mp_ompl.problems import load_problem
from mp_ompl.problems.chain import analytic_optimum
from mp_ompl.problems.reference import grid_optimum

COARSE = dict(n_args=6, n_t0=3, n_dt=3, state_resolution=0.05)


def test_chain_grid_optimum_is_a_real_path_near_the_analytic_optimum():
    problem = load_problem("chain")
    ref = grid_optimum(problem.graph, problem.start, **COARSE)
    assert reaches_goal(problem.graph, problem.start, ref.steps)
    states = rollout(problem.graph, problem.start, ref.steps).states
    assert path_cost(problem.graph, states) == pytest.approx(ref.cost, abs=1e-12)
    # A grid path can't beat the continuous optimum, and a 6-point grid lands within 1%.
    assert ref.cost >= analytic_optimum()
    assert ref.cost <= 1.01 * analytic_optimum()


def test_unreachable_exhausts_without_a_path():
    problem = load_problem("unreachable")
    ref = grid_optimum(problem.graph, problem.start, **COARSE)
    assert ref.cost == math.inf
    assert ref.steps == ()
    assert ref.exhausted
