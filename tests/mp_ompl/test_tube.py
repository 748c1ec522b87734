"""Exit tubes: predictions enter the next S robust to how far the robot strays from them."""

import numpy as np
import pytest

from mp_ompl import reaches_goal, rollout
from mp_ompl.arguments import EMPTY, ArgumentBox
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.cost import WeightedDistanceCost
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.graph import GoalSpec, MotionPrimitiveGraph, StateBounds
from mp_ompl.identify.features import CoordinateFeatures
from mp_ompl.identify.region import FeatureRegion, RegionUnion
from mp_ompl.identify.region_set import RegionSet
from mp_ompl.ompl import plan
from mp_ompl.ops import NUMPY
from mp_ompl.path import Step
from mp_ompl.primitive import MotionPrimitive
from mp_ompl.sets import Everywhere
from mp_ompl.tube import ExitTube, measure_exit_tube

FEATURES = CoordinateFeatures((0,), ("y_m",), ("m",), feature_id="toy.y")
CONV = ExponentialConvergence(m=1.0, alpha_per_s=5.0, epsilon=1e-2)


def box(lo: float, hi: float) -> RegionSet:
    c = 0.5 * (lo + hi)
    return RegionSet(FEATURES, FeatureRegion("box", (c,), (c - lo,), (hi - c,)))


def tube(r: float) -> ExitTube:
    return ExitTube(("y_m",), (r,), (r,), 0.95, 100)


class Go(MotionPrimitive):
    """Drive y to a target g ∈ [0, 2] — coarsely: the robot ends within 0.3 m of it."""

    def __init__(self, exit_tube: ExitTube | None) -> None:
        super().__init__(
            "go",
            1,
            ArgumentBox(("g",), (0.0,), (2.0,)),
            safe_set=Everywhere(),
            safe_roa=box(-5.0, 5.0),
            convergence=CONV,
            exit_tube=exit_tube,
        )

    def setpoint(self, x0, xi, t, ops=NUMPY):
        return ops.vector([xi[0]])


class Settle(MotionPrimitive):
    """From y ∈ [0.5, 1.5], settle precisely at y = 1 (within 2 cm)."""

    def __init__(self, exit_tube: ExitTube | None) -> None:
        super().__init__(
            "settle",
            1,
            EMPTY,
            safe_set=Everywhere(),
            safe_roa=box(0.5, 1.5),
            convergence=CONV,
            exit_tube=exit_tube,
        )

    def setpoint(self, x0, xi, t, ops=NUMPY):
        return ops.vector([1.0])


class Hold(MotionPrimitive):
    """Hold still, safe only within 0.1 m of y = 1."""

    def __init__(self) -> None:
        super().__init__(
            "hold", 1, EMPTY, safe_set=Everywhere(), safe_roa=box(0.9, 1.1), convergence=CONV
        )

    def setpoint(self, x0, xi, t, ops=NUMPY):
        return ops.vector([x0[0]])


def graph(tubes: bool) -> MotionPrimitiveGraph:
    prims = (Go(tube(0.3) if tubes else None), Settle(tube(0.02) if tubes else None), Hold())
    return MotionPrimitiveGraph(
        prims,
        WeightedDistanceCost((1.0,)),
        GoalSpec("hold", ()),
        StateBounds((-5.0,), (5.0,)),
    )


X0 = np.array([-2.0])
DIRECT = (Step("go", (1.0,), 0.0, 2.0), Step("hold", (), 0.0, 1.0))
SETTLED = (Step("go", (1.0,), 0.0, 2.0), Step("settle", (), 0.0, 1.0), Step("hold", (), 0.0, 1.0))


def test_a_coarse_primitive_cannot_hand_over_to_a_narrow_set():
    # Point-wise, go(1) then hold is a path: x* = 1 lies in hold's S. But the robot ends
    # anywhere in [0.7, 1.3], mostly outside [0.9, 1.1]: with the tube it is not one.
    assert reaches_goal(graph(False), X0, DIRECT)
    assert not reaches_goal(graph(True), X0, DIRECT)
    assert reaches_goal(graph(True), X0, SETTLED)
    # settle's S [0.5, 1.5] holds go's whole tube about 1 (0.7..1.3): it applies.
    assert rollout(graph(True), X0, SETTLED).applied.tolist() == [True, True, True]


def test_the_planner_routes_through_the_primitive_that_narrows_the_tube():
    tight = graph(True)
    loose = graph(False)
    direct = 0
    for seed in range(20):
        r = plan(tight, X0, seed=seed, time_limit_s=0.5)
        assert r.status == "exact"
        names = [s.primitive for s in r.steps]
        assert names[-2:] == ["settle", "hold"], names  # only settle hands over to hold
        assert reaches_goal(tight, X0, r.steps)
        r = plan(loose, X0, seed=seed, time_limit_s=0.5)
        direct += [s.primitive for s in r.steps][-2:] == ["go", "hold"]
    assert direct >= 1  # without tubes the planner does take the shortcut


def test_the_start_is_measured_and_enters_s_itself():
    # y0 = 0.95 is inside hold's S: no tube applies to a measured state.
    r = plan(graph(True), np.array([0.95]), seed=0, time_limit_s=0.5)
    assert r.status == "exact" and [s.primitive for s in r.steps] == ["hold"]


def test_a_face_at_the_floor_stays_when_the_robot_cannot_go_below_it():
    s = RegionSet(FEATURES, FeatureRegion("box", (0.5,), (0.5,), (0.5,)))  # [0, 1]
    robust = s.robust_to(ExitTube(("y_m",), (0.0,), (0.2,), 0.95, 10))
    xi = np.empty(0)
    assert robust.contains(np.array([0.0]), xi)  # the lower face did not move
    assert robust.contains(np.array([0.8]), xi) and not robust.contains(np.array([0.81]), xi)
    assert s.robust_to(None) is s


@pytest.mark.parametrize(("bound", "zero_enters"), [(0.0, True), (-np.inf, False)])
def test_a_tube_below_a_prediction_at_the_feature_bound_leaves_that_face(bound, zero_enters):
    # y never goes below its bound: a box face there holds for every state, so a tube
    # reaching 0.2 below a prediction of y = 0 cannot leave the box through it.
    feats = CoordinateFeatures((0,), ("y_m",), ("m",), feature_id="toy.y", lower_bounds=(bound,))
    t = ExitTube(("y_m",), (0.2,), (0.2,), 0.95, 10)
    xi = np.empty(0)
    at_floor = RegionSet(feats, FeatureRegion("box", (0.5,), (0.5,), (0.5,))).robust_to(t)
    assert at_floor.contains(np.array([0.0]), xi) is zero_enters
    assert not at_floor.contains(np.array([0.81]), xi)  # the upper face moves either way
    above = RegionSet(feats, FeatureRegion("box", (0.55,), (0.45,), (0.45,))).robust_to(t)
    assert not above.contains(np.array([0.29]), xi) and above.contains(np.array([0.31]), xi)
    # a union: each member's faces on their own
    two = RegionUnion(
        (
            FeatureRegion("box", (0.5,), (0.5,), (0.5,)),
            FeatureRegion("box", (2.5,), (0.5,), (0.5,)),
        )
    )
    union = RegionSet(feats, two).robust_to(t)
    assert union.contains(np.array([0.0]), xi) is zero_enters
    assert not union.contains(np.array([2.19]), xi) and union.contains(np.array([2.21]), xi)


def test_feature_lower_bounds_are_checked():
    with pytest.raises(OutOfRangeError, match=r"^feature lower_bounds=\(0\.0, 0\.0\) not in 1 "):
        CoordinateFeatures((0,), ("y_m",), lower_bounds=(0.0, 0.0))
    with pytest.raises(OutOfRangeError, match="feature lower_bounds"):
        CoordinateFeatures((0,), ("y_m",), lower_bounds=(np.nan,))


def test_a_tube_over_more_features_applies_on_the_shared_ones():
    # A producer whose S has an extra feature (z) hands over to an S over y alone.
    wide = ExitTube(("z_m", "y_m"), (0.3, 0.0), (0.3, 0.2), 0.95, 10)
    robust = RegionSet(FEATURES, FeatureRegion("box", (0.5,), (0.5,), (0.5,))).robust_to(wide)
    xi = np.empty(0)
    assert robust.contains(np.array([0.79]), xi) and not robust.contains(np.array([0.81]), xi)
    assert wide.restricted_to(("y_m",)) == ExitTube(("y_m",), (0.0,), (0.2,), 0.95, 10)


def test_a_tube_that_misses_one_of_s_features_admits_no_prediction():
    # The next S constrains z, which the producer never measured: no prediction of it can
    # be certified there, and the next primitive can only start a path (a measured state).
    yz = CoordinateFeatures((0, 1), ("y_m", "z_m"), ("m", "m"), feature_id="toy.yz")
    s = RegionSet(yz, FeatureRegion("box", (0.5, 0.5), (0.5, 0.5), (0.5, 0.5)))
    narrow = ExitTube(("y_m",), (0.0,), (0.01,), 0.95, 10)
    robust = s.robust_to(narrow)
    xi, x = np.empty(0), np.array([0.5, 0.5])
    assert s.contains(x, xi) and not robust.contains(x, xi)
    assert narrow.restricted_to(("y_m", "z_m")) is None


def test_a_tube_over_other_features_is_refused_where_the_graph_is_built():
    other = ExitTube(("z_m",), (0.1,), (0.1,), 0.95, 10)
    with pytest.raises(UnknownNameError) as e:
        MotionPrimitiveGraph(
            (Go(other), Hold()),
            WeightedDistanceCost((1.0,)),
            GoalSpec("hold", ()),
            StateBounds((-5.0,), (5.0,)),
        )
    assert str(e.value) == "exit tube features for toy.y=['z_m'] not in {['y_m']}"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (((-0.1,), (0.1,), 0.95), "exit tube below=(-0.1,) not in finite values >= 0"),
        (((0.1,), (0.1,), 1.5), "exit tube quantile=1.5 not in (0, 1]"),
        (
            ((0.1, 0.1), (0.1,), 0.95),
            "exit tube lengths=(1, 2, 1) not in k >= 1 names and k radii each",
        ),
    ],
)
def test_exit_tube_fields_are_checked(args, message):
    with pytest.raises(OutOfRangeError) as e:
        ExitTube(("y_m",), *args, 10)
    assert str(e.value) == message


def test_measure_takes_a_high_quantile_of_each_runs_extremes():
    rng = np.random.default_rng(3)
    runs = rng.uniform(-0.1, 0.3, size=(200, 50, 1))  # (runs, samples, features)
    t = measure_exit_tube(("y_m",), runs.min(axis=1), runs.max(axis=1), quantile=0.95)
    assert t.n_runs == 200
    assert 0.09 < t.below[0] <= 0.1 and 0.29 < t.above[0] <= 0.3
    assert ExitTube.from_dict(t.to_dict()) == t


@pytest.mark.parametrize("refine", ["nlp", "gradient"])
def test_refinement_and_pruning_keep_the_tube(refine):
    from mp_ompl.refine import postprocess

    tight = graph(True)
    # go(1.4): its tube (1.1..1.7) leaves settle's S; go(1.15) keeps it (0.85..1.45).
    steps = (Step("go", (1.15,), 0.0, 2.0), *SETTLED[1:])
    assert reaches_goal(tight, X0, steps)
    out = postprocess(tight, X0, steps, refine=refine)
    assert out.verified and reaches_goal(tight, X0, out.steps)
    assert [s.primitive for s in out.steps] == ["go", "settle", "hold"]  # settle not pruned
    g = out.steps[0].args[0]
    # J = |g + 2| + |1 - g| is least (3) for any g <= 1; the tube keeps g >= 0.5 + 0.3.
    assert out.cost_after < out.cost_before - 0.1
    assert 0.8 - 1e-6 <= g <= 1.0 + 1e-6


@pytest.mark.parametrize("batch", [1, 16])
def test_scalar_and_batched_search_both_respect_the_tube(batch):
    from mp_ompl.ompl import FeasiblePathSearch, PlanningSetup

    tight = graph(True)
    for seed in range(10):
        setup = PlanningSetup(tight)
        x0 = setup.set_start(X0)
        setup.simple_setup.setPlanner(FeasiblePathSearch(setup.si, seed=seed, batch=batch))
        r = setup.result(setup.simple_setup.solve(0.5), x0, "mpg")
        assert r.status == "exact"
        assert [s.primitive for s in r.steps][-2:] == ["settle", "hold"]


def test_ompl_planners_propagate_through_the_tube():
    # OMPL's own planners go through the state propagator and the goal region: the mode
    # of a state is the primitive that predicted it.
    tight = graph(True)
    found = 0
    for seed in range(5):
        r = plan(tight, X0, planner="rrt", seed=seed, time_limit_s=0.5)
        if r.status == "exact":
            found += 1
            assert reaches_goal(tight, X0, r.steps)
            assert [s.primitive for s in r.steps][-2:] == ["settle", "hold"]
    assert found >= 3


def test_the_grid_reference_refuses_a_graph_with_tubes():
    from mp_ompl.errors import UnavailableError
    from mp_ompl.problems.reference import grid_optimum

    with pytest.raises(UnavailableError) as e:
        grid_optimum(graph(True), X0)
    assert str(e.value) == (
        "grid_optimum on a graph with exit tubes unavailable: it composes point-wise"
    )
    assert grid_optimum(graph(False), X0, n_args=5, n_t0=1, n_dt=2).steps
