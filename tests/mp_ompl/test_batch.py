"""Batched evaluation of sets and primitives equals the scalar one, candidate by candidate."""

import copy

import numpy as np
import pytest
from ompl import base as ob

from mp_ompl import NUMPY, ArgumentBox, MotionPrimitive
from mp_ompl.cost import WeightedDistanceCost
from mp_ompl.graph import GoalSpec, MotionPrimitiveGraph, StateBounds
from mp_ompl.identify.envelope import FlooredExponentialConvergence
from mp_ompl.ompl import FeasiblePathSearch, PlanningSetup
from mp_ompl.problems import load_problem
from mp_ompl.sets import Ball, Box, Everywhere, FunctionSet, Intersection

B = 200


def _candidates(graph, prim, rng):
    x = rng.uniform(graph.state_bounds.low, graph.state_bounds.high, size=(B, graph.state_dim))
    lo, hi = prim.args.low_array, prim.args.high_array
    xi = lo + rng.random((B, prim.args.dim)) * (hi - lo)
    t = rng.uniform(0.0, 3.0, size=B)
    return x, xi, t


@pytest.mark.parametrize("name", ["chain", "deep-4", "deep-16"])
def test_primitives_and_safe_roas_batched_equal_scalar(name):
    graph = load_problem(name).graph
    rng = np.random.default_rng(3)
    for prim in graph.primitives:
        x, xi, t = _candidates(graph, prim, rng)
        sp = prim.setpoint_batch(x, xi, t)
        dt = prim.dt_min_batch(x, xi, t)
        margins = prim.safe_roa.margins_batch(x, xi)
        margin = prim.safe_roa.margin_batch(x, xi)
        assert sp.shape == (B, graph.state_dim) and dt.shape == (B,)
        assert margins.shape == (B, prim.safe_roa.n_margins) and margin.shape == (B,)
        for i in range(B):
            np.testing.assert_allclose(sp[i], prim.setpoint(x[i], xi[i], t[i]), rtol=0, atol=1e-13)
            assert dt[i] == pytest.approx(prim.dt_min(x[i], xi[i], t[i]), rel=1e-13, abs=1e-13)
            np.testing.assert_allclose(
                margins[i], prim.safe_roa.margins(x[i], xi[i]), rtol=0, atol=1e-13
            )
            assert margin[i] == pytest.approx(prim.safe_roa.margin(x[i], xi[i]), abs=1e-13)
            # Membership (what the planner uses) agrees wherever it is not a rounding tie.
            if abs(margin[i]) > 1e-12:
                assert (margin[i] >= 0) == prim.safe_roa.contains(x[i], xi[i])


def test_every_set_kind_batched_equals_scalar():
    rng = np.random.default_rng(5)
    sets = [
        Ball((0.1, -0.2, 0.3), 0.7),
        Ball(lambda xi, ops: ops.vector([xi[0], 0.5 * xi[0]]), 0.4, dims=(0, 2)),
        Box((-0.5, 0.0), (0.5, np.inf), dims=(1, 2)),
        Everywhere(),
        FunctionSet(lambda x, xi, ops: ops.vector([x[0] * xi[0] - 0.1, 1.0 - x[1]]), 2),
        Intersection(Ball((0.0, 0.0, 0.0), 1.0), Box((-1.0,), (0.2,), dims=(2,))),
    ]
    x = rng.uniform(-1.5, 1.5, size=(B, 3))
    xi = rng.uniform(-1.0, 1.0, size=(B, 1))
    for s in sets:
        got = s.margins_batch(x, xi)
        want = np.array([np.atleast_1d(s.margins(x[i], xi[i])) for i in range(B)]).reshape(
            B, s.n_margins
        )
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)
        m = s.margin_batch(x, xi)
        np.testing.assert_allclose(m, [s.margin(x[i], xi[i]) for i in range(B)], atol=1e-13)


class _Scalarish(MotionPrimitive):
    """A setpoint that leaves ``ops`` (float()): the batch path must loop, not break."""

    def __init__(self):
        super().__init__(
            "scalarish",
            2,
            ArgumentBox(("v",), (0.0,), (1.0,)),
            safe_set=Everywhere(),
            safe_roa=Everywhere(),
        )

    def setpoint(self, x0, xi, t, ops=NUMPY):
        return ops.vector([float(x0[0]) + xi[0] * t, x0[1]])


def test_code_that_leaves_ops_falls_back_to_the_scalar_loop():
    prim = _Scalarish()
    rng = np.random.default_rng(1)
    x, xi, t = rng.random((B, 2)), rng.random((B, 1)), rng.random(B)
    got = prim.setpoint_batch(x, xi, t)
    assert prim._batch_ok is False
    np.testing.assert_array_equal(
        got, np.array([prim.setpoint(x[i], xi[i], t[i]) for i in range(B)])
    )


class _WholeArrayNorm(MotionPrimitive):
    """Runs on columns but means something else there (a norm over the whole array)."""

    def __init__(self):
        super().__init__("norm", 2, ArgumentBox(), safe_set=Everywhere(), safe_roa=Everywhere())

    def setpoint(self, x0, xi, t, ops=NUMPY):
        return x0 / np.linalg.norm(x0)


def test_code_that_vectorises_wrongly_is_caught_on_first_use():
    prim = _WholeArrayNorm()
    rng = np.random.default_rng(2)
    x, xi, t = rng.random((B, 2)) + 0.1, np.empty((B, 0)), rng.random(B)
    got = prim.setpoint_batch(x, xi, t)
    assert prim._batch_ok is False
    np.testing.assert_allclose(got, x / np.linalg.norm(x, axis=1, keepdims=True), rtol=1e-15)


def _floored_chain():
    """chain with a deviation floor large enough to set every Δt_min (0.4 s at d = 0)."""
    problem = load_problem("chain")
    g = problem.graph
    prims = []
    for prim in g.primitives:
        prim = copy.copy(prim)
        c = prim.convergence
        prim.convergence = FlooredExponentialConvergence(c.m, c.alpha_per_s, c.epsilon, 0.5)
        prims.append(prim)
    graph = MotionPrimitiveGraph(prims, g.cost, g.goal, g.state_bounds, g.projection_dims)
    return graph, problem.start


def test_a_deviation_floor_counts_in_the_batched_dt_min():
    graph, _ = _floored_chain()
    rng = np.random.default_rng(11)
    for prim in graph.primitives:
        x, xi, t = _candidates(graph, prim, rng)
        x[::2] = prim.setpoint_batch(x[::2], xi[::2], t[::2])  # on the setpoint: d = floor
        dt = prim.dt_min_batch(x, xi, t)
        want = [prim.dt_min(x[i], xi[i], t[i]) for i in range(B)]
        np.testing.assert_allclose(dt, want, rtol=1e-13, atol=1e-13)
        assert min(want) > 0.1


@pytest.mark.parametrize("batch", [1, 64])
def test_batched_search_keeps_every_step_of_its_path(batch):
    """A batched Δt below the scalar Δt_min would be dropped when the path is decoded,
    and the path would then not reach the goal: every seed's path keeps all its steps."""
    graph, start = _floored_chain()
    outcomes = []
    for seed in range(30):
        setup = PlanningSetup(graph)
        x0 = setup.set_start(start)
        setup.simple_setup.setPlanner(FeasiblePathSearch(setup.si, seed=seed, batch=batch))
        status = setup.simple_setup.solve(ob.timedPlannerTerminationCondition(2.0))
        result = setup.result(status, x0, "mpg")
        controls = setup.simple_setup.getSolutionPath().getControlCount()
        outcomes.append((result.status, len(result.steps) - controls))
    assert [o for o in outcomes if o[0] != "exact" or o[1] < 0] == []


def test_a_dead_time_counts_in_dt_min_in_every_backend():
    import casadi as ca

    from mp_ompl import CASADI
    from mp_ompl.identify.toy import ToyPrimitive
    from mp_ompl.ompl.controls import max_duration_s

    held, free = ToyPrimitive(1.0, dead_s=0.7), ToyPrimitive(1.0)
    rng = np.random.default_rng(2)
    x = rng.uniform(-1.0, 1.0, size=(B, 2))
    xi, t = np.zeros((B, 0)), np.zeros(B)
    np.testing.assert_allclose(
        held.dt_min_batch(x, xi, t), free.dt_min_batch(x, xi, t) + 0.7, rtol=0, atol=1e-12
    )
    assert held.dt_min(x[0], xi[0]) == pytest.approx(free.dt_min(x[0], xi[0]) + 0.7, abs=1e-12)
    X = ca.SX.sym("x", 2)
    f = ca.Function("dt", [X], [held.dt_min(X, ca.SX(0, 1), 0.0, CASADI)])
    assert float(f(x[0])) == pytest.approx(held.dt_min(x[0], xi[0]), abs=1e-12)
    # the planner's Δt bound covers it
    graph = MotionPrimitiveGraph(
        [held],
        WeightedDistanceCost((1.0, 1.0)),
        GoalSpec("toy"),
        StateBounds((-1.0, -1.0), (1.0, 1.0)),
    )
    bare = MotionPrimitiveGraph(
        [free],
        WeightedDistanceCost((1.0, 1.0)),
        GoalSpec("toy"),
        StateBounds((-1.0, -1.0), (1.0, 1.0)),
    )
    assert max_duration_s(graph) == pytest.approx(max_duration_s(bare) + 0.7)
