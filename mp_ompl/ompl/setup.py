"""A motion primitive graph as an OMPL control problem, and ``plan()`` on top of it."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from ompl import base as ob
from ompl import control as oc

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.ompl._runtime import seed_ompl
from mp_ompl.ompl.controls import PrimitiveControlSpace
from mp_ompl.ompl.goal import PrimitiveGoal
from mp_ompl.ompl.planner import DEFAULT_P, FeasiblePathSearch
from mp_ompl.ompl.projection import StateProjection
from mp_ompl.ompl.propagator import TransferPropagator, apply_control
from mp_ompl.ompl.space import PrimitiveGraphStateSpace
from mp_ompl.ompl.validity import StateValidity
from mp_ompl.path import Rollout, Step, goal_step_mismatch, path_cost, rollout
from mp_ompl.validation import check_finite_scalar, check_state

#: CLI name -> OMPL planner factory ``(si, seed, p) -> Planner``.
PLANNERS: dict[str, Callable[[oc.SpaceInformation, int, float], ob.Planner]] = {
    "mpg": lambda si, seed, p: FeasiblePathSearch(si, p=p, seed=seed),
    "rrt": lambda si, seed, p: oc.RRT(si),
    "kpiece": lambda si, seed, p: oc.KPIECE1(si),
    "est": lambda si, seed, p: oc.EST(si),
}

_STATUS = {
    ob.PlannerStatus.EXACT_SOLUTION: "exact",
    ob.PlannerStatus.APPROXIMATE_SOLUTION: "approximate",
    ob.PlannerStatus.TIMEOUT: "timeout",
    ob.PlannerStatus.INFEASIBLE: "infeasible",
    ob.PlannerStatus.INVALID_START: "invalid_start",
}


class PlanResult(NamedTuple):
    """What a planning query returned.

    Attributes:
        status: "exact", "approximate", "timeout", "infeasible" or "invalid_start".
        steps: the transfers from the start; an exact path ends with the goal transfer.
        states: (len(steps) + 1, n) states visited, from re-propagating ``steps``.
        cost: Σ J along ``states`` (0 for an empty path).
        time_s: the planner's solve time (s), as OMPL measured it.
        planner: the planner's name.
    """

    status: str
    steps: tuple[Step, ...]
    states: np.ndarray
    cost: float
    time_s: float
    planner: str

    @property
    def primitives(self) -> tuple[str, ...]:
        return tuple(s.primitive for s in self.steps)


class PlanningSetup:
    """oc.SimpleSetup for a motion primitive graph, with every piece wired and kept alive.

    The state space is :class:`PrimitiveGraphStateSpace`, the control space
    :class:`PrimitiveControlSpace`, the propagator applies transfer functions (one per
    control, so the propagation step is 1 and the control duration fixed at 1 step), the
    goal is :class:`PrimitiveGoal`, and a default projection is registered for KPIECE1
    and EST. Use ``simple_setup`` like any OMPL SimpleSetup.
    """

    def __init__(self, graph: MotionPrimitiveGraph) -> None:
        self.graph = graph
        self.space = PrimitiveGraphStateSpace(graph)
        self.projection = StateProjection(self.space)
        self.space.registerDefaultProjection(self.projection)
        self.controls = PrimitiveControlSpace(self.space)
        self.simple_setup = oc.SimpleSetup(self.controls)
        self.si = self.simple_setup.getSpaceInformation()
        self.propagator = TransferPropagator(self.space, self.controls)
        self.validity = StateValidity(self.space)
        self.simple_setup.setStatePropagator(self.propagator)
        self.simple_setup.setStateValidityChecker(self.validity)
        self.si.setPropagationStepSize(1.0)
        self.si.setMinMaxControlDuration(1, 1)
        self.goal = PrimitiveGoal(self.si, self.space)
        self.simple_setup.setGoal(self.goal)
        self._planners: list[ob.Planner] = []  # OMPL holds them by shared_ptr; so do we

    def set_start(self, x0: object) -> np.ndarray:
        """Set the start state (mode "none", elapsed 0); returns the checked x0 (n,).

        Raises:
            MalformedArrayError: wrong shape or NaN/Inf (OMPL's bounds check lets NaN pass).
        """
        x = check_state(x0, self.graph.state_dim, "start state")
        start = self.space.allocState()
        self.space.write(start, self.space.start_mode, x, 0.0)
        self.simple_setup.setStartState(start)
        return x

    def make_planner(self, name: str, *, seed: int = 0, p: float = DEFAULT_P) -> ob.Planner:
        """A planner by CLI name (mpg, rrt, kpiece, est) for this setup's space.

        ``seed`` seeds our planner's own generator; for OMPL's planners it seeds OMPL's
        seed generator (:func:`seed_ompl`) just before the planner is built, so the
        planner's RNG and the samplers it allocates while solving draw from ``seed``
        alone, whatever ran before in the process.

        Raises:
            UnknownNameError: unknown planner name.
            OutOfRangeError: an OMPL planner's seed outside [0, 2**32 - 1).
        """
        try:
            factory = PLANNERS[name]
        except KeyError:
            raise UnknownNameError("planner", name, PLANNERS) from None
        if name != "mpg":
            seed_ompl(seed)
        planner = factory(self.si, seed, p)
        self._planners.append(planner)
        return planner

    def result(self, status: ob.PlannerStatus, x0: np.ndarray, planner: str) -> PlanResult:
        """Decode the solution path into steps, complete it with the goal transfer when it
        ends in the goal region, re-propagate it and classify the status."""
        ss = self.simple_setup
        name = _STATUS.get(status.getStatus(), "timeout")
        steps: list[Step] = []
        if ss.haveSolutionPath():
            steps = self._decode_path(ss.getSolutionPath(), x0)
        roll = rollout(self.graph, x0, steps)
        if name == "exact" and not self._ends_at_goal(steps, roll):
            done = np.flatnonzero(roll.applied)
            producer = self.graph.index(steps[int(done[-1])].primitive) if done.size else None
            goal = self.graph.goal_transfer(roll.states[-1], producer)
            if goal is not None:
                g = self.graph.goal
                steps.append(Step(g.primitive, g.args, g.t0_s, goal[1]))
                roll = rollout(self.graph, x0, steps)
        if name == "exact" and not self._ends_at_goal(steps, roll):
            name = "approximate"  # never report a path as exact unless it re-propagates
        return PlanResult(
            name,
            tuple(steps),
            roll.states,
            path_cost(self.graph, roll.states),
            float(ss.getLastPlanComputationTime()),
            planner,
        )

    def _ends_at_goal(self, steps: list[Step], roll: Rollout) -> bool:
        """``reaches_goal`` for a path whose rollout is already at hand."""
        return (
            bool(steps) and goal_step_mismatch(self.graph, steps[-1]) is None and roll.all_applied
        )

    def _decode_path(self, path: oc.PathControl, x0: np.ndarray) -> list[Step]:
        """Steps of an OMPL control path, dropping controls whose transfer did not apply
        (OMPL's planners keep such no-op motions).

        Each control is applied as the propagator applied it (:func:`apply_control`: the
        entry set of the primitive given the one whose prediction the state is), so the
        steps are the path the planner built, barred first primitives and exit tubes
        included."""
        steps = []
        x = x0
        producer = None  # x0 is a measured start
        names = self.graph.names
        for i in range(path.getControlCount()):
            k, xi, t0, dt = self.controls.decode(path.getControl(i))
            nxt = apply_control(self.graph, x, producer, k, xi, t0, dt)
            if nxt is None:
                continue
            steps.append(Step(names[k], tuple(float(v) for v in xi), float(t0), float(dt)))
            x, producer = nxt, k
        return steps


def plan(
    graph: MotionPrimitiveGraph,
    x0: object,
    *,
    planner: str = "mpg",
    seed: int = 0,
    time_limit_s: float = 0.5,
    p: float = DEFAULT_P,
) -> PlanResult:
    """Plan from x0 to the graph's goal primitive with one of PLANNERS.

    Same seed, same result, for every planner (OMPL's are seeded by
    :meth:`PlanningSetup.make_planner`), as long as the search ends before the time limit.

    Raises:
        MalformedArrayError: x0 malformed or not finite.
        UnknownNameError: unknown planner.
        OutOfRangeError: time limit or p out of range.
    """
    if planner not in PLANNERS:
        raise UnknownNameError("planner", planner, PLANNERS)
    limit = check_finite_scalar("time_limit_s", time_limit_s, 1e-6, 3600.0)
    if not (0.0 <= p <= 1.0):
        raise OutOfRangeError("p", p, "[0, 1]")
    setup = PlanningSetup(graph)
    x = setup.set_start(x0)
    pl = setup.make_planner(planner, seed=seed, p=p)
    setup.simple_setup.setPlanner(pl)
    # SimpleSetup.solve(seconds) switches to a termination condition polled by a helper
    # thread for limits >= 1 s, which starts a thread per query; the planners poll it anyway.
    status = setup.simple_setup.solve(ob.timedPlannerTerminationCondition(limit))
    return setup.result(status, x, pl.getName())
