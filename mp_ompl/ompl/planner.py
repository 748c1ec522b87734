"""FeasiblePathSearch (Algorithm 1) as an OMPL planner."""

from __future__ import annotations

import numpy as np
from ompl import base as ob
from ompl import control as oc

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.ompl.controls import PrimitiveControlSpace
from mp_ompl.ompl.space import PrimitiveGraphStateSpace
from mp_ompl.sets.base import StateSet

#: Random numbers are drawn from the generator in blocks of this size (fewer NumPy calls).
_RANDOM_BLOCK = 4096
#: The termination condition is polled every this many iterations (public: iteration
#: budgets of callers are counted in polls).
PTC_PERIOD = 8
#: Batch expansion starts once the tree has this many nodes (smaller trees change too fast
#: for a batch drawn against them), with batches sized so that they add, at the rate of
#: nodes per draw so far, at most 1/16 of the tree, within [_BATCH_MIN, _BATCH_MAX] draws
#: (chosen with benchmarks/bench_deep.py).
_BATCH_FROM_NODES = 128
_BATCH_MIN = 32
_BATCH_MAX = 4096
#: Default probability of expanding the cheapest node (the best on the shipped problems
#: in benchmarks/bench_planners.py).
DEFAULT_P = 0.0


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

    Batch expansion: once the tree has ``_BATCH_FROM_NODES`` nodes, B draws at a time
    (the same draws: node uniform over the tree or the cheapest w.p. p, primitive, ξ, t0,
    Δt uniform) are evaluated together per primitive through the sets' and primitives'
    batched paths (``margin_batch``, ``dt_min_batch``, ``setpoint_batch``), then added in
    draw order, stopping at the first that admits the goal. The tree they are drawn
    against is up to B draws old; B is sized so that a batch adds at most 1/16 of the
    tree at the rate seen so far. ``batch=1`` is the purely sequential loop.

    Dead draws skipped (p = 0): a draw whose primitive's ξ-free part of S excludes the
    drawn node does nothing, and on deep trees that is nearly all of them (dead leaves).
    Drawing the (node, primitive) pairs that can act uniformly, and the number of draws
    that could not (negative binomial), leaves the law of the tree's growth unchanged;
    ``iterations`` counts both.

    Exit tubes (:mod:`mp_ompl.tube`): a node is either the start, a measured state that
    enters S itself, or primitive j's prediction, which enters S_k only if j's tube about
    it does (``MotionPrimitiveGraph.entry_set(k, j)``); every node remembers its j. A
    graph without tubes runs exactly as before. A graph from
    ``MotionPrimitiveGraph.excluding_at_start`` gives the barred primitives an empty
    entry set at the start, and OMPL's planners see the same through the propagator.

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
        OutOfRangeError: ``p`` outside [0, 1].
    """

    def __init__(
        self, si: oc.SpaceInformation, p: float = DEFAULT_P, seed: int = 0, batch: int | None = None
    ) -> None:
        super().__init__(si, f"MPG(p={p:g})")
        space = si.getStateSpace()
        controls = si.getControlSpace()
        if not isinstance(space, PrimitiveGraphStateSpace) or not isinstance(
            controls, PrimitiveControlSpace
        ):
            raise UnknownNameError(
                "FeasiblePathSearch state/control space",
                f"{type(space).__name__}/{type(controls).__name__}",
                ("PrimitiveGraphStateSpace/PrimitiveControlSpace (use PlanningSetup)",),
            )
        self._si = si
        self._space = space
        self._controls = controls
        self.p = p
        if batch is not None and not (isinstance(batch, int) and 1 <= batch <= 65536):
            raise OutOfRangeError("batch", batch, "None (automatic) or integers in [1, 65536]")
        self._batch = batch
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
            raise OutOfRangeError("p", value, "[0, 1]")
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

    def _expand_batch(self, size, tree, cheapest, p_cheap, add, prims, bounds, live) -> int:
        """Draw ``size`` candidates, evaluate them per primitive in NumPy, then offer the
        ones whose transfer applies (and stays in bounds) to ``add`` in draw order,
        stopping at the first that admits the goal. Returns the draws of Algorithm 1
        this stands for: ``size``, plus, with ``live`` pairs, the skipped dead draws."""
        n_prims = len(prims)
        draws = self._rng.random((size, 5 + self._max_args))
        skipped = 0
        if live is not None:
            # Only (node, primitive) pairs whose ξ-free part of S admits the node can do
            # anything; a uniform draw over the tree lands on one with probability q. The
            # draws that miss are no-ops: draw the live pairs uniformly and the number of
            # misses (negative binomial) instead, which leaves the law of the search as is.
            j = (draws[:, 1] * live.count).astype(np.intp)
            nodes, kinds = live.nodes[j], live.kinds[j]
            q = live.count / (live.synced * n_prims)
            if q < 1.0:
                skipped = int(self._rng.negative_binomial(size, q))
        else:
            nodes = (draws[:, 1] * tree.size).astype(np.intp)
            if p_cheap > 0.0:
                nodes[draws[:, 0] < p_cheap] = cheapest
            kinds = (draws[:, 2] * n_prims).astype(np.intp)
        accepted = []  # per primitive: (draw index, node, ξ (m, A), t0, Δt, x_next (m, n))
        for k in range(n_prims):
            idx = np.flatnonzero(kinds == k)
            if idx.size == 0:
                continue
            prim = prims[k]
            ns = nodes[idx]
            free, dep = self._split[k]
            if free is not None and live is None:
                v = tree.verdicts[ns, k]
                unknown = v < 0
                if unknown.any():
                    todo = ns[unknown]  # repeats get the same verdict twice: cheaper than unique
                    self._free_verdicts(tree, todo, k)
                    v = tree.verdicts[ns, k]
                keep = v == 1
                idx, ns = idx[keep], ns[keep]
                if idx.size == 0:
                    continue
            x = tree.x[ns]
            a = prim.args.dim
            d = draws[idx]
            xi = self._arg_lo[k] + d[:, 5 : 5 + a] * self._arg_span[k]
            if dep is not None:
                keep = self._dep_margins(tree, ns, k, x, xi) >= 0.0
                if not keep.all():
                    idx, ns, x, xi, d = idx[keep], ns[keep], x[keep], xi[keep], d[keep]
                    if idx.size == 0:
                        continue
            t_lo, t_hi = prim.t0_range_s
            t0 = t_lo + d[:, 3] * (t_hi - t_lo)
            dt = prim.dt_min_batch(x, xi, t0) + d[:, 4] * prim.dt_extra_max_s
            xn = prim.setpoint_batch(x, xi, t0 + dt)
            # Out of bounds (NaN included): no progress.
            ok = np.all((xn >= bounds[0]) & (xn <= bounds[1]), axis=1)
            if ok.any():
                pad = np.zeros((int(ok.sum()), self._max_args))
                pad[:, :a] = xi[ok]
                accepted.append(
                    (idx[ok], ns[ok], np.full(pad.shape[0], k), pad, t0[ok], dt[ok], xn[ok])
                )
        if not accepted:
            return size + skipped
        idx, ns, ks, xis, t0s, dts, xns = (np.concatenate(c) for c in zip(*accepted, strict=True))
        order = np.argsort(idx, kind="stable")
        # Equal successors within the batch: only the earliest draw can add a node.
        _, first = np.unique(xns[order], axis=0, return_index=True)
        order = order[np.sort(first)]
        # The goal test, vectorised: only candidates inside S_d(ξ_d) get the exact one.
        goal = self._goal_margins(xns[order], ks[order]) >= 0
        arg_dim = self._arg_dim
        for j, maybe_goal in zip(order.tolist(), goal.tolist(), strict=True):
            k = int(ks[j])
            if add(
                int(ns[j]),
                k,
                xis[j, : arg_dim[k]].copy(),
                float(t0s[j]),
                float(dts[j]),
                xns[j].copy(),
                maybe_goal,
            ):
                break
        return size + skipped

    def _free_verdicts(self, tree: _Tree, rows: np.ndarray, k: int) -> None:
        """Memoise in ``tree.verdicts[rows, k]`` whether each node is in the ξ-free part of
        its entry set of primitive k (rows may repeat)."""
        if not self._robust:
            free = self._split[k][0]
            assert free is not None  # asked only for primitives whose S has a ξ-free part
            tree.verdicts[rows, k] = free.margin_batch(tree.x[rows], _no_args(rows.size)) >= 0
            return
        by = tree.producer[rows]
        for j in np.unique(by).tolist():
            sel = rows[by == j]
            free = self._entry[k][j + 1][0]
            if free is None:  # this producer's entry set has no ξ-free part
                tree.verdicts[sel, k] = 1
            else:
                tree.verdicts[sel, k] = free.margin_batch(tree.x[sel], _no_args(sel.size)) >= 0

    def _dep_margins(self, tree: _Tree, ns, k: int, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """Smallest margin (B,) of the ξ-dependent part of each node's entry set of k."""
        if not self._robust:
            dep = self._split[k][1]
            assert dep is not None  # asked only for primitives whose S depends on ξ
            return dep.margin_batch(x, xi)
        out = np.full(ns.size, np.inf)
        by = tree.producer[ns]
        for j in np.unique(by).tolist():
            sel = by == j
            dep = self._entry[k][j + 1][1]
            if dep is not None:
                out[sel] = dep.margin_batch(x[sel], xi[sel])
        return out

    def _goal_margins(self, xs: np.ndarray, producers: np.ndarray) -> np.ndarray:
        """Smallest margin (B,) of the goal's entry set at candidates xs (B, n), each the
        prediction of primitive ``producers[i]``."""
        if not self._robust:
            return self._goal_prim.safe_roa.margin_batch(xs, self._goal_args[xs.shape[0]])
        out = np.empty(xs.shape[0])
        for j in np.unique(producers).tolist():
            sel = producers == j
            s = self._goal_sets[j + 1]
            out[sel] = s.margin_batch(xs[sel], self._goal_args[int(sel.sum())])
        return out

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
        bounds_lo_hi = (np.array(graph.state_bounds.low), np.array(graph.state_bounds.high))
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
        self._split = split
        # With exit tubes, a node's entry into S_k depends on the primitive that predicted
        # it: entry[k][producer + 1] (producer -1, the start: S_k itself, or nothing for a
        # primitive barred from the first step, MotionPrimitiveGraph.excluding_at_start).
        barred = graph.start_excluded
        self._robust = graph.has_exit_tubes or bool(barred)
        self._entry = [
            [graph.entry_set(k, None).split_by_args() if k in barred else split[k]]
            + [graph.entry_set(k, j).split_by_args() for j in range(n_prims)]
            for k in range(n_prims)
        ]
        self._goal_sets = [graph.entry_set(graph.goal_index, j) for j in (None, *range(n_prims))]
        self._max_args = max(p.args.dim for p in prims)
        self._arg_lo = [p.args.low_array for p in prims]
        self._arg_span = [p.args.high_array - p.args.low_array for p in prims]
        self._arg_dim = [p.args.dim for p in prims]
        self._goal_prim = graph.goal_primitive
        self._goal_args = _Repeated(graph.goal_args)
        arg_dim = [p.args.dim for p in prims]
        max_args = max(arg_dim)
        t_lo = [p.t0_range_s[0] for p in prims]
        t_span = [p.t0_range_s[1] - p.t0_range_s[0] for p in prims]
        extra = [p.dt_extra_max_s for p in prims]
        cost = graph.cost
        cost_to_go = graph.cost_to_go
        goal_transfer = graph.goal_transfer

        # The tree: states in a growing array (rows), the rest in lists, all by node.
        tree = _Tree(x0, n_prims)
        parent = [-1]
        steps: list[tuple[int, np.ndarray, float, float] | None] = [None]
        come = [0.0]
        seen = {x0.tobytes()}
        cheapest = 0
        cheapest_cost = cost_to_go(x0)
        found = goal_transfer(x0)
        final = 0

        if found is None and all(
            graph.entry_set(k, None).excludes_for_all_args(x0) for k in range(n_prims)
        ):
            self.iterations = 0
            self.tree_size = 1
            return ob.PlannerStatus(ob.PlannerStatus.INFEASIBLE)

        def add(
            ns: int,
            k: int,
            xi: np.ndarray,
            t0: float,
            dt: float,
            xn: np.ndarray,
            maybe_goal: bool = True,
        ) -> bool:
            """Add xn (reached from node ns by step k) unless already in the tree; True
            when it admits the goal transfer (``found`` is then set). ``maybe_goal``
            False: a batched test already found xn outside the goal's safe RoA."""
            nonlocal cheapest, cheapest_cost, found, final
            key = xn.tobytes()
            if key in seen:
                return False
            seen.add(key)
            c_come = come[ns] + cost(tree.x[ns], xn)
            node = tree.append(xn, k)
            parent.append(ns)
            steps.append((k, xi, t0, dt))
            come.append(c_come)
            if p_cheap > 0.0:  # the cheapest node is only ever used when p > 0
                total = c_come + cost_to_go(xn)
                if total < cheapest_cost:
                    cheapest_cost = total
                    cheapest = node
            if not maybe_goal:
                return False
            found = goal_transfer(xn, k)
            if found is not None:
                final = node
                return True
            return False

        p_cheap = self._p
        entry, robust = self._entry, self._robust
        rnd = self._block
        pos = self._pos
        it = 0
        batch_fixed = self._batch
        # With p = 0 every draw is uniform over the tree, so dead draws can be skipped
        # exactly (see _expand_batch); with p > 0 the cheapest node is drawn as it is.
        live = _LivePairs(self._split, self._free_verdicts) if p_cheap == 0.0 else None
        evaluated = 0  # draws evaluated (live ones only, when skipping)
        while found is None:
            n_nodes = tree.size
            if batch_fixed != 1 and (batch_fixed is not None or n_nodes >= _BATCH_FROM_NODES):
                # Batch expansion: B draws against the tree as it stands, evaluated
                # together in NumPy, then kept in draw order. The draws are Algorithm 1's
                # (each node uniform over the tree, or the cheapest w.p. p); only the
                # tree is up to B draws stale, and B <= 1/4 of its size keeps that small.
                if ptc():
                    break
                # Expected new nodes per batch <= 1/16 of the tree, from the rate so far.
                if live is not None:
                    live.sync(tree)
                    if live.count == 0:  # no draw can ever act again: the search is over
                        break
                rate = max(n_nodes / max(evaluated or it, 1), 1e-6)
                size = batch_fixed or int(min(_BATCH_MAX, max(_BATCH_MIN, n_nodes / (16 * rate))))
                evaluated += size
                it += self._expand_batch(
                    size, tree, cheapest, p_cheap, add, prims, bounds_lo_hi, live
                )
                continue
            if it % PTC_PERIOD == 0 and ptc():
                break
            it += 1
            if pos + 5 + max_args > len(rnd):
                rnd = self._uniforms()
                pos = 0
            ns = cheapest if rnd[pos] < p_cheap else int(rnd[pos + 1] * n_nodes)
            k = int(rnd[pos + 2] * n_prims)
            t0 = t_lo[k] + rnd[pos + 3] * t_span[k]
            u_dt = rnd[pos + 4]
            a = arg_dim[k]
            pos += 5 + a
            prim = prims[k]
            x = tree.x[ns]
            # Without tubes every producer's entry set is S_k: skip the lookup.
            free_k, dep_k = entry[k][tree.producer[ns] + 1] if robust else split[k]
            if free_k is not None:
                verdict = tree.verdicts[ns, k]
                if verdict < 0:
                    verdict = tree.verdicts[ns, k] = free_k.margin(x, no_args) >= 0.0
                if not verdict:
                    continue
            if a:
                lo_k, span_k = arg_lo[k], arg_span[k]
                xi = np.array([lo_k[i] + span_k[i] * rnd[pos - a + i] for i in range(a)])
            else:
                xi = no_args
            if dep_k is not None and dep_k.margin(x, xi) < 0.0:
                continue
            dt = prim.dt_min(x, xi, t0) + u_dt * extra[k]
            xn = prim.setpoint(x, xi, t0 + dt)
            # Out of bounds (NaN included), or a state the tree has already: no progress.
            if not _within(xn, bounds):
                continue
            add(ns, k, xi, t0, dt, xn)
        self._block, self._pos = rnd, pos
        self.iterations = it
        self.tree_size = tree.size
        xs = tree.x[: tree.size]

        approximate = found is None
        if approximate:
            # graph.goal_distance of every node, vectorised; ties broken by cost to come.
            # Point-wise even with tubes: it only ranks nodes for an approximate answer.
            margin = graph.goal_primitive.safe_roa.margin_batch(xs, self._goal_args[len(xs)])
            dist = np.maximum(0.0, -margin)
            final = int(np.lexsort((np.asarray(come), dist))[0])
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
            step = steps[node]
            assert step is not None  # only the root (node 0, never in chain) has no step
            k, xi, t0, dt = step
            elapsed += dt
            self._space.write(state, k, xs[node], elapsed)
            self._controls.encode(control, k, xi, t0, dt)
            path.append(state, control, 1.0)
        if found is not None:
            x_goal, dt_goal = found
            elapsed += dt_goal
            self._space.write(state, graph.goal_index, x_goal, elapsed)
            self._controls.encode(
                control, graph.goal_index, graph.goal_args, graph.goal.t0_s, dt_goal
            )
            path.append(state, control, 1.0)
        pdef = self.getProblemDefinition()
        producer = int(tree.producer[final])
        difference = (
            0.0
            if not approximate
            else graph.goal_distance(xs[final], producer if producer >= 0 else None)
        )
        pdef.addSolutionPath(path, approximate, difference, self.getName())
        return ob.PlannerStatus(
            ob.PlannerStatus.APPROXIMATE_SOLUTION
            if approximate
            else ob.PlannerStatus.EXACT_SOLUTION
        )


class _Tree:
    """The search tree's states (rows of a growing array) and memoised ξ-free verdicts."""

    def __init__(self, x0: np.ndarray, n_prims: int) -> None:
        self.x = np.empty((64, x0.size))
        self.x[0] = x0
        #: (capacity, K): -1 unknown, else whether node i is in primitive k's ξ-free part
        #: (of its entry set: robust to the tube of the primitive that predicted node i).
        self.verdicts = np.full((64, n_prims), -1, dtype=np.int8)
        #: (capacity,): the primitive whose prediction node i is; -1 for the start.
        self.producer = np.full(64, -1, dtype=np.intp)
        self.size = 1

    def append(self, xn: np.ndarray, k: int) -> int:
        if self.size == self.x.shape[0]:
            self.x = np.concatenate([self.x, np.empty_like(self.x)])
            self.verdicts = np.concatenate([self.verdicts, np.full_like(self.verdicts, -1)])
            self.producer = np.concatenate([self.producer, np.full_like(self.producer, -1)])
        self.x[self.size] = xn
        self.producer[self.size] = k
        self.size += 1
        return self.size - 1


class _Repeated:
    """``r[m]``: ξ_d repeated as (m, a) rows, kept between calls (the goal test's ξ)."""

    def __init__(self, xi: np.ndarray) -> None:
        self._xi = np.asarray(xi, dtype=float)
        self._rows = np.tile(self._xi, (64, 1))

    def __getitem__(self, m: int) -> np.ndarray:
        if m > self._rows.shape[0]:
            self._rows = np.tile(self._xi, (2 * m, 1))
        return self._rows[:m]


class _LivePairs:
    """The (node, primitive) pairs of the tree whose ξ-free part of S admits the node
    (all pairs of a primitive without a ξ-free part): the only draws that can act."""

    def __init__(self, split: list[tuple[StateSet | None, StateSet | None]], verdicts) -> None:
        self._split = split
        self._verdicts = verdicts  # FeasiblePathSearch._free_verdicts
        self.nodes = np.empty(256, dtype=np.intp)
        self.kinds = np.empty(256, dtype=np.intp)
        self.count = 0
        self.synced = 0  # nodes 0..synced-1 are accounted for

    def sync(self, tree: _Tree) -> None:
        """Account for the nodes added since the last call (verdicts memoised in tree)."""
        new = np.arange(self.synced, tree.size)
        if new.size == 0:
            return
        for k, (free, _) in enumerate(self._split):
            if free is None:
                ok = np.ones(new.size, dtype=bool)
            else:
                v = tree.verdicts[new, k]
                unknown = v < 0
                if unknown.any():
                    self._verdicts(tree, new[unknown], k)
                ok = tree.verdicts[new, k] == 1
            self._append(new[ok], k)
        self.synced = tree.size

    def _append(self, nodes: np.ndarray, k: int) -> None:
        end = self.count + nodes.size
        if end > self.nodes.size:
            cap = max(2 * self.nodes.size, end)
            self.nodes = np.resize(self.nodes, cap)
            self.kinds = np.resize(self.kinds, cap)
        self.nodes[self.count : end] = nodes
        self.kinds[self.count : end] = k
        self.count = end


_EMPTY_ARGS = np.empty((_BATCH_MAX, 0))


def _no_args(rows: int) -> np.ndarray:
    return _EMPTY_ARGS[:rows] if rows <= _BATCH_MAX else np.empty((rows, 0))


def _within(x: np.ndarray, bounds: tuple[tuple[float, float], ...]) -> bool:
    """Every x_i in [low_i, high_i]; NaN fails. Python floats: cheaper than NumPy here."""
    return all(lo <= v <= hi for v, (lo, hi) in zip(x.tolist(), bounds, strict=True))
