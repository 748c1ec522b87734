"""FeasiblePathSearch (Algorithm 1) as an OMPL planner."""

from __future__ import annotations

import numpy as np
from ompl import base as ob
from ompl import control as oc

from mp_ompl.errors import InvalidParameterError, MpOmplError
from mp_ompl.ompl.controls import PrimitiveControlSpace
from mp_ompl.ompl.space import PrimitiveGraphStateSpace

#: Random numbers are drawn from the generator in blocks of this size (fewer NumPy calls).
_RANDOM_BLOCK = 4096
#: The termination condition is polled every this many iterations.
_PTC_PERIOD = 8
#: Default probability of expanding the cheapest node (measured best on the shipped
#: problems, see benchmarks/bench_planners.py).
DEFAULT_P = 0.0


class PlannerSetupError(MpOmplError):
    """The planner was given a space it can't plan in."""


class FeasiblePathSearch(ob.Planner):
    """RRT-style search of a motion primitive graph (Ubellacker & Ames, Algorithm 1).

    Each iteration picks a tree node — the cheapest one (cost to come + cost to go) with
    probability ``p``, else a uniform one — then a uniformly drawn transfer function F_s,
    ξ_s ~ U(Ξ_s), t_s ~ U([t_min, t_max]) and Δt_s ~ U([Δt_min, Δt_min + extra]). The new
    state is added only if F_s progresses (x ∈ S_s, and the state changes), and the goal
    is checked in one step: F_d(x, ξ_d, t0_d, Δt_min) applies.

    Two readings of the pseudo-code: the "cheapest node" becomes the new node (the
    listing assigns the sampled parent, which would never move the search forward), and
    the start itself is goal-checked before the loop.

    It needs the space built by :class:`mp_ompl.ompl.PlanningSetup`. The inner loop works on
    NumPy arrays and calls no OMPL machinery; OMPL objects are touched only to read the
    start and to hand over the path. Without an exact solution when time runs out, it
    reports the node nearest the goal region as an approximate solution (TIMEOUT when
    that is the start itself). If no
    primitive's safe RoA can contain the start for any argument, it reports INFEASIBLE.

    Args:
        si: the control SpaceInformation of the graph's SimpleSetup.
        p: probability of expanding the cheapest node, in [0, 1].
        seed: seed of the planner's own generator (a run repeats exactly for a seed).

    Raises:
        PlannerSetupError: ``si`` is not a motion primitive graph's space.
        InvalidParameterError: ``p`` outside [0, 1].
    """

    def __init__(self, si: oc.SpaceInformation, p: float = DEFAULT_P, seed: int = 0) -> None:
        super().__init__(si, f"MPG(p={p:g})")
        space = si.getStateSpace()
        controls = si.getControlSpace()
        if not isinstance(space, PrimitiveGraphStateSpace) or not isinstance(
            controls, PrimitiveControlSpace
        ):
            raise PlannerSetupError(
                "FeasiblePathSearch plans in a motion primitive graph's space; "
                "build the SimpleSetup with mp_ompl.ompl.PlanningSetup"
            )
        self._si = si
        self._space = space
        self._controls = controls
        self.p = p
        self.reseed(seed)
        self.iterations = 0
        self.tree_size = 0

    @property
    def p(self) -> float:
        """Probability of expanding the cheapest node."""
        return self._p

    @p.setter
    def p(self, value: float) -> None:
        if not (isinstance(value, int | float) and 0.0 <= value <= 1.0):
            raise InvalidParameterError("p", value, "[0, 1]")
        self._p = float(value)

    def reseed(self, seed: int) -> None:
        """Restart the planner's generator from ``seed``."""
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        self._block: list[float] = []
        self._pos = 0

    def clear(self) -> None:
        super().clear()
        self.iterations = 0
        self.tree_size = 0

    def _uniforms(self) -> list[float]:
        self._block = self._rng.random(_RANDOM_BLOCK).tolist()
        self._pos = 0
        return self._block

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        # pdef.getStartState() hands Python ownership of OMPL's start state (the wrapper
        # frees it when collected, a later planner then crashes): read it through
        # PlannerInputStates like OMPL's own planners do.
        start = ob.PlannerInputStates(self).nextStart()
        if start is None:
            return ob.PlannerStatus(ob.PlannerStatus.INVALID_START)
        graph = self._space.graph
        _, x0, elapsed0 = self._space.read(start)
        bounds = tuple(zip(graph.state_bounds.low, graph.state_bounds.high, strict=True))
        if not _within(x0, bounds):
            return ob.PlannerStatus(ob.PlannerStatus.INVALID_START)

        prims = graph.primitives
        n_prims = len(prims)
        arg_lo = [p.args.low for p in prims]
        arg_span = [
            tuple(h - lo for lo, h in zip(p.args.low, p.args.high, strict=True)) for p in prims
        ]
        no_args = np.empty(0)
        # The part of a safe RoA that ignores ξ gives the same verdict for every ξ at a
        # node: it is memoised per (node, primitive), so a repeated draw costs a lookup,
        # and only the ξ-dependent rest is evaluated per draw. The draws themselves are
        # unchanged, so the search is still Algorithm 1's, only cheaper.
        split = [p.safe_roa.split_by_args() for p in prims]
        free_set = [f for f, _ in split]
        dep_set = [d for _, d in split]
        arg_dim = [p.args.dim for p in prims]
        max_args = max(arg_dim)
        t_lo = [p.t0_range_s[0] for p in prims]
        t_span = [p.t0_range_s[1] - p.t0_range_s[0] for p in prims]
        extra = [p.dt_extra_max_s for p in prims]
        cost = graph.cost
        cost_to_go = graph.cost_to_go
        goal_transfer = graph.goal_transfer

        # The tree, as parallel lists indexed by node.
        xs = [x0]
        parent = [-1]
        steps: list[tuple[int, np.ndarray, float, float] | None] = [None]
        come = [0.0]
        seen = {x0.tobytes()}
        verdicts: list[list[bool | None]] = [[None] * n_prims]
        cheapest = 0
        cheapest_cost = cost_to_go(x0)
        found = goal_transfer(x0)
        final = 0

        if found is None and all(p.safe_roa.excludes_for_all_args(x0) for p in prims):
            self.iterations = 0
            self.tree_size = 1
            return ob.PlannerStatus(ob.PlannerStatus.INFEASIBLE)

        p_cheap = self._p
        rnd = self._block
        pos = self._pos
        it = 0
        while found is None:
            if it % _PTC_PERIOD == 0 and ptc():
                break
            it += 1
            if pos + 5 + max_args > len(rnd):
                rnd = self._uniforms()
                pos = 0
            ns = cheapest if rnd[pos] < p_cheap else int(rnd[pos + 1] * len(xs))
            k = int(rnd[pos + 2] * n_prims)
            t0 = t_lo[k] + rnd[pos + 3] * t_span[k]
            u_dt = rnd[pos + 4]
            a = arg_dim[k]
            pos += 5 + a
            prim = prims[k]
            x = xs[ns]
            if free_set[k] is not None:
                verdict = verdicts[ns][k]
                if verdict is None:
                    verdict = verdicts[ns][k] = free_set[k].margin(x, no_args) >= 0.0
                if not verdict:
                    continue
            if a:
                lo_k, span_k = arg_lo[k], arg_span[k]
                xi = np.array([lo_k[i] + span_k[i] * rnd[pos - a + i] for i in range(a)])
            else:
                xi = no_args
            if dep_set[k] is not None and dep_set[k].margin(x, xi) < 0.0:
                continue
            dt = prim.dt_min(x, xi, t0) + u_dt * extra[k]
            xn = prim.setpoint(x, xi, t0 + dt)
            # Out of bounds (NaN included), or a state the tree has already: no progress.
            if not _within(xn, bounds):
                continue
            key = xn.tobytes()
            if key in seen:
                continue
            seen.add(key)
            c_come = come[ns] + cost(x, xn)
            xs.append(xn)
            verdicts.append([None] * n_prims)
            parent.append(ns)
            steps.append((k, xi, t0, dt))
            come.append(c_come)
            node = len(xs) - 1
            if p_cheap > 0.0:  # the cheapest node is only ever used when p > 0
                total = c_come + cost_to_go(xn)
                if total < cheapest_cost:
                    cheapest_cost = total
                    cheapest = node
            found = goal_transfer(xn)
            if found is not None:
                final = node
        self._block, self._pos = rnd, pos
        self.iterations = it
        self.tree_size = len(xs)

        approximate = found is None
        if approximate:
            dist = [graph.goal_distance(x) for x in xs]
            final = min(range(len(xs)), key=lambda i: (dist[i], come[i]))
            if final == 0:  # nothing got closer than the start: no path to offer
                return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)
        chain = []
        node = final
        while node > 0:
            chain.append(node)
            node = parent[node]
        chain.reverse()

        path = oc.PathControl(self._si)
        path.append(start)
        state = self._si.allocState()
        control = self._si.allocControl()
        elapsed = elapsed0
        for node in chain:
            k, xi, t0, dt = steps[node]
            elapsed += dt
            self._space.write(state, k, xs[node], elapsed)
            self._controls.encode(control, k, xi, t0, dt)
            path.append(state, control, 1.0)
        if not approximate:
            x_goal, dt_goal = found
            elapsed += dt_goal
            self._space.write(state, graph.goal_index, x_goal, elapsed)
            self._controls.encode(
                control, graph.goal_index, graph.goal_args, graph.goal.t0_s, dt_goal
            )
            path.append(state, control, 1.0)
        pdef = self.getProblemDefinition()
        difference = 0.0 if not approximate else graph.goal_distance(xs[final])
        pdef.addSolutionPath(path, approximate, difference, self.getName())
        return ob.PlannerStatus(
            ob.PlannerStatus.APPROXIMATE_SOLUTION
            if approximate
            else ob.PlannerStatus.EXACT_SOLUTION
        )


def _within(x: np.ndarray, bounds: tuple[tuple[float, float], ...]) -> bool:
    """Every x_i in [low_i, high_i]; NaN fails. Python floats: cheaper than NumPy here."""
    return all(lo <= v <= hi for v, (lo, hi) in zip(x.tolist(), bounds, strict=True))
