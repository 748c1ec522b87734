"""The graph-search planner (Algorithm 1) and OMPL's planners through one SimpleSetup."""

import time

import numpy as np
import pytest

from mp_ompl import reaches_goal, rollout
from mp_ompl.errors import MalformedArrayError, OutOfRangeError, UnknownNameError
from mp_ompl.ompl import FeasiblePathSearch, PlanningSetup, plan
from mp_ompl.problems import load_problem

CHAIN = load_problem("chain")
UNREACHABLE = load_problem("unreachable")


def test_chain_100_seeds_solve_exactly_and_repropagate():
    exact = 0
    for seed in range(100):
        result = plan(CHAIN.graph, CHAIN.start, seed=seed, time_limit_s=0.5)
        if result.status != "exact":
            continue
        exact += 1
        assert result.steps[-1].primitive == "dock"
        assert result.steps[-1].args == (2.0,)
        assert len(result.steps) >= 4  # the chain needs settle, rise, move, dock
        assert reaches_goal(CHAIN.graph, CHAIN.start, result.steps)
        np.testing.assert_allclose(
            rollout(CHAIN.graph, CHAIN.start, result.steps).states, result.states
        )
    assert exact >= 99


@pytest.mark.parametrize("p", [0.0, 0.3, 0.7])
def test_cheapest_node_probability_still_solves(p):
    results = [plan(CHAIN.graph, CHAIN.start, seed=s, p=p, time_limit_s=0.5) for s in range(10)]
    assert sum(r.status == "exact" for r in results) >= 9


def test_unreachable_ends_within_limit_and_is_not_exact():
    limit = 0.2
    t0 = time.perf_counter()
    result = plan(UNREACHABLE.graph, UNREACHABLE.start, seed=0, time_limit_s=limit)
    wall = time.perf_counter() - t0
    assert result.status in ("approximate", "timeout")
    assert wall < limit + 0.5  # terminates at its limit (plus setup), not later
    assert not reaches_goal(UNREACHABLE.graph, UNREACHABLE.start, result.steps)


def test_same_seed_same_path_other_seed_other_path():
    a = plan(CHAIN.graph, CHAIN.start, seed=11)
    b = plan(CHAIN.graph, CHAIN.start, seed=11)
    c = plan(CHAIN.graph, CHAIN.start, seed=12)
    assert a.steps == b.steps
    np.testing.assert_array_equal(a.states, b.states)
    assert a.steps != c.steps


def test_ompl_planners_solve_through_the_same_simple_setup():
    setup = PlanningSetup(CHAIN.graph)
    x0 = setup.set_start(CHAIN.start)
    ss = setup.simple_setup
    # Alternate ours and OMPL's in one SimpleSetup: a Python planner that left OMPL's
    # state uncleared would crash the next planner (see mp_ompl.ompl.planner).
    for name in ("mpg", "rrt", "mpg", "kpiece", "est", "mpg"):
        ss.clear()
        planner = setup.make_planner(name, seed=3)
        ss.setPlanner(planner)
        status = ss.solve(5.0)
        result = setup.result(status, x0, planner.getName())
        assert result.status == "exact", name
        assert reaches_goal(CHAIN.graph, CHAIN.start, result.steps), name
        assert ss.haveExactSolutionPath()


def test_approximate_is_never_reported_exact():
    result = plan(UNREACHABLE.graph, UNREACHABLE.start, planner="rrt", time_limit_s=0.2)
    assert result.status != "exact"


def test_infeasible_start_is_proved():
    # No primitive's safe RoA can contain (4, 2.5): not near the origin, above every band.
    result = plan(CHAIN.graph, np.array([4.0, 2.5]), time_limit_s=0.5)
    assert result.status == "infeasible"
    assert result.steps == ()
    assert result.time_s < 0.5


def test_start_outside_bounds_is_invalid_start():
    result = plan(CHAIN.graph, np.array([10.0, 0.0]), time_limit_s=0.2)
    assert result.status == "invalid_start"


def test_start_already_in_goal_region():
    result = plan(CHAIN.graph, np.array([2.1, 1.5]), time_limit_s=0.2)
    assert result.status == "exact"
    assert result.primitives == ("dock",)


@pytest.mark.parametrize(
    ("x0", "message"),
    [
        ([0.0, float("nan")], r"^start state\[1\]=nan not in finite values$"),
        ([float("inf"), 0.0], r"^start state\[0\]=inf not in finite values$"),
        ([0.0, 0.0, 0.0], r"^start state\.shape=\(3,\) not in \(2,\)$"),
    ],
)
def test_bad_start_states(x0, message):
    with pytest.raises(MalformedArrayError, match=message):
        plan(CHAIN.graph, x0)


def test_bad_planner_and_parameters():
    with pytest.raises(UnknownNameError, match=r"^planner='prm' not in \{mpg, rrt, kpiece, est\}$"):
        plan(CHAIN.graph, CHAIN.start, planner="prm")
    with pytest.raises(OutOfRangeError, match=r"^p=1.5 not in \[0, 1\]$"):
        plan(CHAIN.graph, CHAIN.start, p=1.5)
    with pytest.raises(OutOfRangeError, match=r"^time_limit_s=nan not in"):
        plan(CHAIN.graph, CHAIN.start, time_limit_s=float("nan"))


def test_planner_parameters_are_settable():
    setup = PlanningSetup(CHAIN.graph)
    planner = FeasiblePathSearch(setup.si, p=0.3, seed=5)
    planner.p = 0.7
    assert planner.p == 0.7
    with pytest.raises(OutOfRangeError):
        planner.p = -0.1


def test_planner_refuses_foreign_spaces():
    from ompl import base as ob
    from ompl import control as oc

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-1)
    bounds.setHigh(1)
    space.setBounds(bounds)
    controls = oc.RealVectorControlSpace(space, 1)
    si = oc.SpaceInformation(space, controls)
    with pytest.raises(
        UnknownNameError, match=r"not in \{PrimitiveGraphStateSpace/.*PlanningSetup"
    ):
        FeasiblePathSearch(si)


def test_no_progress_at_all_is_a_timeout_not_an_approximate_path():
    from mp_ompl import GoalSpec, MotionPrimitiveGraph, StateBounds, WeightedDistanceCost
    from mp_ompl.problems.chain import Dock

    # Dock's safe RoA moves with ξ (so nothing can be proved) but never reaches y = 4.
    graph = MotionPrimitiveGraph(
        [Dock()],
        WeightedDistanceCost((1.0, 1.0)),
        GoalSpec("dock", (2.0,)),
        StateBounds((-3.0, -1.0), (5.0, 3.0)),
    )
    result = plan(graph, np.array([4.0, 1.5]), time_limit_s=0.05)
    assert result.status == "timeout"
    assert result.steps == ()


# From (0, 0.1) settle (||x|| <= 1.2) and rise (||x|| <= 0.3) both apply.
BOTH = np.array([0.0, 0.1])


@pytest.mark.parametrize("planner", ["mpg", "rrt", "kpiece", "est"])
@pytest.mark.parametrize(("barred", "first"), [("rise", "settle"), ("settle", "rise")])
def test_a_barred_primitive_never_takes_the_first_step(planner, barred, first):
    graph = CHAIN.graph.excluding_at_start([barred])
    for seed in range(3):  # every seed solves: no retries
        result = plan(graph, BOTH, planner=planner, seed=seed, time_limit_s=1.0)
        assert result.status == "exact", seed
        assert result.primitives[0] == first
        assert reaches_goal(graph, BOTH, result.steps)


def test_barring_every_primitive_that_holds_the_start_is_infeasible():
    graph = CHAIN.graph.excluding_at_start(["settle", "rise"])
    result = plan(graph, BOTH, time_limit_s=0.5)
    assert result.status == "infeasible"
    assert plan(CHAIN.graph, BOTH, time_limit_s=0.5).status == "exact"


def test_a_barred_goal_primitive_is_not_entered_from_the_start():
    # (2.1, 1.5) is in dock's S and in move's (1.2 <= z <= 1.8).
    x0 = np.array([2.1, 1.5])
    result = plan(CHAIN.graph.excluding_at_start(["dock"]), x0, time_limit_s=0.5)
    assert result.status == "exact"
    assert result.primitives[0] != "dock"
    assert result.primitives[-1] == "dock"


def test_excluding_at_start_names_are_checked_and_the_graph_is_left_alone():
    with pytest.raises(UnknownNameError, match="walk"):
        CHAIN.graph.excluding_at_start(["walk"])
    view = CHAIN.graph.excluding_at_start(["rise"])
    assert view.start_excluded == {CHAIN.graph.index("rise")}
    assert CHAIN.graph.start_excluded == frozenset()
    assert CHAIN.graph.entry_set(CHAIN.graph.index("rise"), None).contains(BOTH, np.array([1.0]))
    assert not view.entry_set(view.index("rise"), None).contains(BOTH, np.array([1.0]))
    assert CHAIN.graph.excluding_at_start([]) is CHAIN.graph
    assert CHAIN.graph.excluding_at_start("rise").start_excluded == view.start_excluded


def _solve(graph, x0, planner, seed):
    """(setup, OMPL's status, x0) of one query, solved through the setup's SimpleSetup."""
    from ompl import base as ob

    setup = PlanningSetup(graph)
    x = setup.set_start(x0)
    setup.simple_setup.setPlanner(setup.make_planner(planner, seed=seed))
    status = setup.simple_setup.solve(ob.timedPlannerTerminationCondition(1.0))
    return setup, status, x


def _propagated(setup) -> np.ndarray:
    """The x of every state of the solution path at which a transfer applied (m + 1, n)."""
    path = setup.simple_setup.getSolutionPath()
    visited = [setup.space.read(path.getState(i)) for i in range(path.getStateCount())]
    kept = [visited[0]]
    for mode, x, elapsed in visited[1:]:
        if elapsed != kept[-1][2]:  # a transfer that applied adds its Δt > 0
            kept.append((mode, x, elapsed))
    return np.array([x for _, x, _ in kept])


@pytest.mark.parametrize("planner", ["rrt", "kpiece", "est"])
@pytest.mark.parametrize("barred", ["rise", "settle"])
def test_an_ompl_exact_path_decodes_to_the_path_its_propagator_built(planner, barred):
    # With a primitive barred from the first step and both holding the start, a decoding
    # that ignores the entry sets takes the barred primitive where the propagator did not.
    graph = CHAIN.graph.excluding_at_start([barred])
    for seed in range(4):  # every seed: no retries
        setup, status, x0 = _solve(graph, BOTH, planner, seed)
        assert status.getStatus() == ob_exact()
        result = setup.result(status, x0, planner)
        assert result.status == "exact", (seed, result.primitives)
        assert result.primitives[0] != barred
        built = _propagated(setup)
        m = len(built) - 1
        np.testing.assert_array_equal(result.states[: m + 1], built)
        assert len(result.steps) in (m, m + 1)  # + the goal transfer when OMPL stopped short


def ob_exact():
    from ompl import base as ob

    return ob.PlannerStatus.EXACT_SOLUTION


@pytest.mark.parametrize("planner", ["rrt", "est"])
def test_a_rigged_exact_path_is_demoted_to_approximate(planner):
    graph = CHAIN.graph.excluding_at_start(["rise"])
    setup, status, x0 = _solve(graph, BOTH, planner, 0)
    assert setup.result(status, x0, planner).status == "exact"
    # Rig the path: every move runs the other way, so the robot ends far from the dock.
    path = setup.simple_setup.getSolutionPath()
    move = graph.index("move")
    rigged_moves = 0
    for i in range(path.getControlCount()):
        control = path.getControl(i)
        k, xi, t0, dt = setup.controls.decode(control)
        if k == move and xi[0] != 0.0:
            setup.controls.encode(control, k, -xi, t0, dt)
            rigged_moves += 1
    assert rigged_moves >= 1
    assert status.getStatus() == ob_exact()  # OMPL still calls it exact
    rigged = setup.result(status, x0, planner)
    assert rigged.status == "approximate"
    assert not reaches_goal(graph, BOTH, rigged.steps)


def _outcome(result):
    return result.status, result.steps, result.cost


def test_ompl_planners_give_the_same_path_for_a_seed_whatever_ran_before():
    # OMPL's RNGs take their seeds from one process-wide generator: without a reseed per
    # planner, a query's path depends on the queries that ran before it in the process.
    queries = [(name, seed) for name in ("rrt", "kpiece", "est") for seed in (0, 1, 2)]
    graph = CHAIN.graph.excluding_at_start(["rise"])
    first = {q: _outcome(plan(graph, BOTH, planner=q[0], seed=q[1])) for q in queries}
    plan(CHAIN.graph, CHAIN.start, planner="rrt", seed=99)  # something else in between
    again = {q: _outcome(plan(graph, BOTH, planner=q[0], seed=q[1])) for q in queries[::-1]}
    assert again == first
    assert all(status == "exact" for status, _, _ in first.values())
    # the seed matters: different seeds give different paths
    assert len({first[(name, s)][1] for name in ("rrt",) for s in (0, 1, 2)}) == 3
