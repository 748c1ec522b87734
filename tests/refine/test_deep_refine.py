"""Refinement on the shipped problems: never a NaN, near the optimum, nothing rebuilt."""

import casadi as ca
import numpy as np
import pytest

from mp_ompl import reaches_goal
from mp_ompl.ompl import plan
from mp_ompl.problems import load_problem
from mp_ompl.problems.deep import analytic_optimum
from mp_ompl.refine import NlpRefiner, postprocess
from mp_ompl.refine.symbolic import SymbolicPath
from mp_ompl.refine.verify import require_feasible


def _paths(name, seeds):
    problem = load_problem(name)
    out = []
    for seed in seeds:
        r = plan(problem.graph, problem.start, seed=seed, time_limit_s=2.0)
        assert r.status == "exact"
        out.append(r.steps)
    return problem, out


@pytest.mark.parametrize("name", ["chain", "deep-4", "deep-8", "deep-16"])
def test_refinement_never_meets_a_nan(name, capfd):
    problem, paths = _paths(name, range(3))
    refiner = NlpRefiner()
    for steps in paths:
        out = postprocess(problem.graph, problem.start, steps, refine=refiner, prune=True)
        assert reaches_goal(problem.graph, problem.start, out.steps)
        assert np.all(np.isfinite(out.states))
        assert out.cost_after <= out.cost_before
        # Derivatives of cost and constraints, at the planner's path and the refined one.
        sym = SymbolicPath(problem.graph, out.primitives)
        fg = ca.vertcat(sym.f, sym.g)
        jac = ca.Function("jacobian_fg", [sym.w, sym.p], [ca.jacobian(fg, sym.w)])
        for path in (steps, out.steps):
            if len(path) != len(out.steps) or tuple(s.primitive for s in path) != out.primitives:
                continue
            w, p = sym.pack(problem.start, path)
            assert np.all(np.isfinite(np.asarray(jac(w, p))))
    printed = capfd.readouterr()
    assert "NaN" not in printed.out + printed.err


def test_refined_deep_paths_are_within_half_a_percent_of_the_optimum():
    problem, paths = _paths("deep-8", range(4))
    for steps in paths:
        out = postprocess(problem.graph, problem.start, steps, refine=NlpRefiner(), prune=True)
        assert analytic_optimum(8) - 1e-9 <= out.cost_after <= 1.005 * analytic_optimum(8)


def test_prepared_sequences_are_not_built_again():
    problem, paths = _paths("deep-4", range(3))
    refiner = NlpRefiner()
    sequences = {tuple(s.primitive for s in steps) for steps in paths}
    refiner.prepare(problem.graph, sequences)
    builds = refiner.cache.builds
    assert builds == len(sequences)
    for steps in paths:
        refiner.refine(
            problem.graph, problem.start, require_feasible(problem.graph, problem.start, steps)
        )
    assert refiner.cache.builds == builds
