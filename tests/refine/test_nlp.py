"""The refinement NLP: its symbolic chain, its optimum, its safeguards."""

from __future__ import annotations

import importlib
import itertools

import casadi as ca
import numpy as np
import pytest

from mp_ompl.arguments import EMPTY
from mp_ompl.cost import WeightedDistanceCost
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.graph import GoalSpec, MotionPrimitiveGraph, StateBounds
from mp_ompl.ops import CASADI, NUMPY
from mp_ompl.path import Step, reaches_goal, rollout
from mp_ompl.primitive import MotionPrimitive
from mp_ompl.refine import (
    NlpRefiner,
    SymbolicModelError,
    SymbolicPath,
    require_feasible,
    verify_path,
)
from mp_ompl.sets import Everywhere

# ``mp_ompl.problems.chain`` is also the name of the factory function in the package
chain_module = importlib.import_module("mp_ompl.problems.chain")

SEQUENCE = ("settle", "rise", "move", "dock")


def exact_chain_graph(smoothing: float = 1e-9) -> MotionPrimitiveGraph:
    """chain's primitives with a cost whose smoothing is negligible, so that
    ``chain.analytic_optimum()`` is its optimum to ~4 smoothing."""
    c = chain_module
    return MotionPrimitiveGraph(
        [c.Settle(), c.Rise(), c.Move(), c.Dock()],
        cost=WeightedDistanceCost((1.0, 1.0), smoothing=smoothing),
        goal=GoalSpec("dock", (c.GOAL_Y,)),
        state_bounds=StateBounds((-3.0, -1.0), (5.0, 3.0)),
    )


def corner_cost(graph: MotionPrimitiveGraph) -> float:
    """The graph's own (smoothed) cost of the optimum's states: rise to the bottom of the
    band, move to the near edge of the dock (both constraints active)."""
    c = chain_module
    states = np.array(
        [
            c.START,
            (0.0, 0.0),
            (0.0, c.BAND[0]),
            (c.GOAL_Y - c.DOCK_RADIUS, c.BAND[0]),
            (c.GOAL_Y, c.DOCK_Z),
        ]
    )
    return float(sum(graph.cost(a, b) for a, b in itertools.pairwise(states)))


def test_symbolic_chain_matches_the_numeric_rollout(chain, random_paths):
    graph = chain.graph
    for steps in random_paths[:20]:
        sym = SymbolicPath(graph, [s.primitive for s in steps])
        w, p = sym.pack(chain.start, steps)
        states = np.asarray(ca.Function("s", [sym.w, sym.p], [sym.states])(w, p))
        np.testing.assert_allclose(states.T, rollout(graph, chain.start, steps).states, atol=1e-12)
        f, g = sym.fg(w, p)
        assert float(f) == pytest.approx(verify_path(graph, chain.start, steps).cost, abs=1e-12)
        assert np.all(np.asarray(g) >= 0.0)  # a feasible path meets every constraint
        assert sym.unpack(w, p, np.array([s.dt_s for s in steps])) == tuple(
            Step(s.primitive, tuple(float(a) for a in s.args), s.t0_s, s.dt_s) for s in steps
        )


def test_decision_variables_are_the_free_arguments_and_times(chain):
    sym = SymbolicPath(chain.graph, SEQUENCE)
    # settle: no ξ, time-invariant; rise: z; move: v, t0, Δt (its setpoint depends on t);
    # dock: the goal, ξ and t0 fixed. Durations the setpoint ignores are set afterwards.
    assert [(s.node, s.kind) for s in sym.free] == [(1, "xi"), (2, "xi"), (2, "t0"), (2, "dt")]
    assert sym.dt_derived.tolist() == [True, True, False, True]
    np.testing.assert_array_equal(sym.lbw, (0.0, -1.0, 0.0, 0.0))
    np.testing.assert_array_equal(sym.ubw, (2.0, 1.0, 1.0, np.inf))


@pytest.mark.parametrize("z", [1.3, 1.5, 1.75])
def test_nlp_reaches_the_analytic_optimum(hand_path, z):
    graph = exact_chain_graph()
    x0 = np.array(chain_module.START)
    steps = list(hand_path)
    steps[1] = Step("rise", (z,), 0.0, 2.0)
    path = require_feasible(graph, x0, steps)
    out = NlpRefiner().refine(graph, x0, path)
    assert out.improved
    assert out.path.cost == pytest.approx(chain_module.analytic_optimum(), abs=1e-4)
    assert abs(out.path.cost - chain_module.analytic_optimum()) < 1e-5  # in fact
    assert reaches_goal(graph, x0, out.path.steps)


def test_nlp_reaches_the_smoothed_optimum_of_the_shipped_chain(chain, hand_path):
    path = require_feasible(chain.graph, chain.start, hand_path)
    out = NlpRefiner().refine(chain.graph, chain.start, path)
    assert out.path.cost == pytest.approx(corner_cost(chain.graph), abs=1e-4)
    assert out.path.cost < path.cost - 0.15
    # the inward margins leave the active constraints just inside, not on, the boundary
    z = out.path.states[2, 1]
    y = out.path.states[3, 0]
    assert 0.0 < z - chain_module.BAND[0] < 1e-4
    assert 0.0 < y - (chain_module.GOAL_Y - chain_module.DOCK_RADIUS) < 1e-4


def test_a_path_on_its_constraint_boundaries_stays_feasible(chain):
    """Warm start with margins and Δt slack exactly 0: the NLP may not push inward by its
    tolerance there, and whatever it returns must re-verify or be discarded."""
    g = chain.graph
    x1 = np.zeros(2)
    dt_rise = g.primitive("rise").dt_min(x1, np.array([1.2]), 0.0)
    steps = [Step("settle", (), 0.0, 2.0), Step("rise", (1.2,), 0.0, dt_rise)]
    # move from (0, 1.2) at v = 1 from t0 = 0 (no deviation) to y = 1.75 exactly
    steps.append(Step("move", (1.0,), 0.0, 1.75))
    x3 = np.array([1.75, 1.2])
    steps.append(Step("dock", (2.0,), 0.0, g.primitive("dock").dt_min(x3, np.array([2.0]))))
    path = require_feasible(g, chain.start, steps)
    out = NlpRefiner().refine(g, chain.start, path)
    assert reaches_goal(g, chain.start, out.path.steps)
    assert out.path.cost <= path.cost


def test_the_raw_solution_sits_on_the_active_dt_min_constraint(chain):
    """Move at v from t0 for Δt ends at y = v (t0 + Δt) and needs Δt >= Δt_min(|v| t0).
    With a weight on time the NLP wants Δt small: it must reach the dock's near edge
    (y = 1.75) in the least Δt, so v = 1 and t0 + Δt = 1.75. Without Δt >= Δt_min that is
    t0 = 1, Δt = 0.75; with it, the optimum is where 1.75 - t0 = Δt_min(t0)."""
    g = chain.graph
    move = g.primitive("move")
    x2 = np.array([0.0, chain_module.BAND[0]])
    edge = chain_module.GOAL_Y - chain_module.DOCK_RADIUS

    def dt_min(t0):
        return move.dt_min(x2, np.array([1.0]), t0)

    lo, hi = 0.0, 1.0  # bisection on 1.75 - t0 - Δt_min(t0), decreasing in t0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if edge - mid - dt_min(mid) > 0 else (lo, mid)
    t0_opt = 0.5 * (lo + hi)
    dt_rise = g.primitive("rise").dt_min(np.zeros(2), np.array([1.2]), 0.0)
    steps = [
        Step("settle", (), 0.0, 2.0),
        Step("rise", (1.2,), 0.0, dt_rise + 0.1),
        Step("move", (1.0,), 0.2, 1.6),  # ends at y = 1.8, Δt - Δt_min > 0.7 s
    ]
    x3 = np.array([1.8, 1.2])
    steps.append(Step("dock", (2.0,), 0.0, g.primitive("dock").dt_min(x3, np.array([2.0]))))
    path = require_feasible(g, chain.start, steps)
    sol = NlpRefiner(time_weight_per_s=1.0).solve(g, chain.start, path.steps)
    assert sol.status == "Solve_Succeeded"
    free = {(s.node, s.kind): v for s, v in zip(sol.sym.free, sol.w, strict=True)}
    v, t0, dt = free[(2, "xi")], free[(2, "t0")], free[(2, "dt")]
    assert v == pytest.approx(1.0, abs=1e-5)
    assert t0 == pytest.approx(t0_opt, abs=1e-4)
    assert dt == pytest.approx(edge - t0_opt, abs=1e-4)
    # the constraint is active: met by the inward tolerance, not by more
    slack = dt - move.dt_min(x2, np.array([v]), t0)
    assert 0.0 < slack < 1e-5
    _, gv = sol.sym.fg(sol.w, sol.p)
    (k,) = [i for i, kind in enumerate(sol.sym.g_kind) if kind == "dt"]
    assert float(np.asarray(gv).ravel()[k]) == pytest.approx(slack, abs=1e-12)


def test_solver_is_built_once_per_sequence(chain, random_paths):
    refiner = NlpRefiner()
    paths = [p for p in random_paths if tuple(s.primitive for s in p) == SEQUENCE][:3]
    assert len(paths) == 3
    for steps in paths:
        refiner.refine(chain.graph, chain.start, require_feasible(chain.graph, chain.start, steps))
    assert refiner.cache.builds == 1


def test_sqp_solver_never_returns_worse_or_infeasible(chain, random_paths):
    refiner = NlpRefiner("sqp")
    for steps in random_paths[:10]:
        path = require_feasible(chain.graph, chain.start, steps)
        out = refiner.refine(chain.graph, chain.start, path)
        assert out.path.cost <= path.cost
        assert reaches_goal(chain.graph, chain.start, out.path.steps)


class _NumpyOnly(MotionPrimitive):
    """A setpoint that ignores ``ops`` (calls NumPy on CasADi symbols)."""

    def __init__(self) -> None:
        super().__init__("numpy_only", 2, EMPTY, safe_set=Everywhere(), safe_roa=Everywhere())

    def setpoint(self, x0, xi, t, ops=NUMPY):
        return np.linalg.solve(np.eye(2), np.asarray(x0, dtype=float))


def test_a_primitive_that_is_not_written_against_ops_is_reported():
    graph = MotionPrimitiveGraph(
        [_NumpyOnly()],
        cost=WeightedDistanceCost((1.0, 1.0)),
        goal=GoalSpec("numpy_only"),
        state_bounds=StateBounds((-1.0, -1.0), (1.0, 1.0)),
    )
    assert CASADI.symbolic
    with pytest.raises(SymbolicModelError, match="primitive 'numpy_only': cannot build"):
        SymbolicPath(graph, ("numpy_only",))


def test_bad_parameters_name_the_field():
    with pytest.raises(UnknownNameError, match=r"NLP solver='snopt' not in \{ipopt, sqp\}"):
        NlpRefiner("snopt")
    with pytest.raises(OutOfRangeError, match=r"^margin_tol=-1\.0 not in \[0, inf\)$"):
        NlpRefiner(margin_tol=-1.0)
    with pytest.raises(OutOfRangeError, match=r"time_weight_per_s=nan not in \[0, inf\)"):
        NlpRefiner(time_weight_per_s=float("nan"))
