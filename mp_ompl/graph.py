"""The motion primitive graph: primitives, a transition cost and a goal primitive P_d(ξ_d)."""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mp_ompl.cost import Cost
from mp_ompl.errors import (
    DuplicateNameError,
    MalformedArrayError,
    MpOmplError,
    OutOfRangeError,
    UnknownNameError,
)
from mp_ompl.primitive import MotionPrimitive
from mp_ompl.sets.base import StateSet
from mp_ompl.sets.nowhere import Nowhere
from mp_ompl.validation import check_finite_scalar


@dataclass(frozen=True)
class GoalSpec:
    """The commanded primitive P_d(ξ_d), entered at its initial time ``t0_s``.

    Attributes:
        primitive: name of P_d.
        args: ξ_d (a_d,), in Ξ_d.
        t0_s: t0 of the final transfer (s).
    """

    primitive: str
    args: tuple[float, ...] = ()
    t0_s: float = 0.0


@dataclass(frozen=True)
class StateBounds:
    """Box bounds of the state (the OMPL state space's bounds); may be open per coordinate.

    Attributes:
        low, high: (n,) bounds; OMPL needs finite ones, so infinite entries are rejected.
        names: optional coordinate names, for printing.
    """

    low: tuple[float, ...]
    high: tuple[float, ...]
    names: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        low = tuple(float(v) for v in self.low)
        high = tuple(float(v) for v in self.high)
        if len(low) != len(high) or not low:
            raise OutOfRangeError("state bounds", (self.low, self.high), "equal lengths >= 1")
        for i, (lo, hi) in enumerate(zip(low, high, strict=True)):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise OutOfRangeError(f"state bounds[{i}]", (lo, hi), "finite, low < high")
        if self.names and len(self.names) != len(low):
            raise OutOfRangeError("state bound names", self.names, f"{len(low)} names")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @property
    def dim(self) -> int:
        return len(self.low)

    def contains(self, x: np.ndarray) -> bool:
        return bool(np.all(x >= self.low) and np.all(x <= self.high))


class MotionPrimitiveGraph:
    """A set of primitives over one state space, a cost J and a goal P_d(ξ_d).

    Args:
        primitives: the primitives; their names must be unique and their state dimensions
            equal.
        cost: J(x_a, x_b).
        goal: the commanded primitive and its arguments.
        state_bounds: bounds of x, used by OMPL's state space.
        projection_dims: state coordinates of the default OMPL projection (KPIECE1, EST);
            the first two when None.

    Raises:
        MpOmplError subclasses: no primitive, duplicate names, dimension mismatch, unknown
            goal primitive, ξ_d outside Ξ_d.
    """

    def __init__(
        self,
        primitives: Sequence[MotionPrimitive],
        cost: Cost,
        goal: GoalSpec,
        state_bounds: StateBounds,
        projection_dims: Sequence[int] | None = None,
    ) -> None:
        primitives = tuple(primitives)
        if not primitives:
            raise MpOmplError("a motion primitive graph needs at least one primitive")
        seen: set[str] = set()
        for p in primitives:
            if not isinstance(p, MotionPrimitive):
                raise OutOfRangeError("primitive", type(p).__name__, "MotionPrimitive")
            if p.name in seen:
                raise DuplicateNameError("primitive", p.name)
            seen.add(p.name)
        n = primitives[0].state_dim
        for p in primitives[1:]:
            if p.state_dim != n:
                raise MalformedArrayError(f"{p.name}.state_dim", p.state_dim, f"{{{n}}}")
        if state_bounds.dim != n:
            raise MalformedArrayError("state_bounds.dim", state_bounds.dim, f"{{{n}}}")
        self.primitives = primitives
        self.names = tuple(p.name for p in primitives)
        self._index = {name: i for i, name in enumerate(self.names)}
        self.state_dim = n
        self.cost = cost
        self.state_bounds = state_bounds
        goal_index = self.index(goal.primitive)
        goal_xi = self.primitives[goal_index].args.check(goal.args, goal.primitive)
        check_finite_scalar("goal t0_s", goal.t0_s, 0.0, math.inf)
        self.goal = GoalSpec(goal.primitive, tuple(float(v) for v in goal_xi), float(goal.t0_s))
        self.goal_index = goal_index
        self.goal_args = goal_xi
        dims = (0, 1) if projection_dims is None else tuple(int(d) for d in projection_dims)
        dims = tuple(d for d in dims if d < n) or (0,)
        if any(d < 0 for d in dims):
            raise OutOfRangeError("projection_dims", projection_dims, f"[0, {n - 1}]")
        self.projection_dims = dims
        self.max_args = max(p.args.dim for p in primitives)
        self._entry: dict[tuple[int, int | None], StateSet] = {}
        #: Primitives that may not take over the measured start (indices).
        self.start_excluded: frozenset[int] = frozenset()
        self._memo: dict[object, dict] = {}
        for j in range(len(primitives)):  # a tube that does not fit fails here, not mid-search
            for k in range(len(primitives)):
                self.entry_set(j, k)

    @property
    def goal_primitive(self) -> MotionPrimitive:
        return self.primitives[self.goal_index]

    def index(self, name: str) -> int:
        """Index of the primitive called ``name``.

        Raises:
            UnknownNameError: no such primitive (the message lists the valid names).
        """
        try:
            return self._index[name]
        except KeyError:
            raise UnknownNameError("primitive", name, self.names) from None

    def primitive(self, name: str) -> MotionPrimitive:
        return self.primitives[self.index(name)]

    def excluding_at_start(self, names: str | Sequence[str]) -> MotionPrimitiveGraph:
        """This graph with the primitives ``names`` barred from a path's first step.

        For replanning after a missed hand-over: the primitive that has run its Δt and
        left the state outside the next step's S would, planned again from the same
        state, be offered the same path. Everything else (primitives, cost, goal, tubes)
        is shared with this graph.

        Raises:
            UnknownNameError: a name that is not one of the graph's primitives.
        """
        if isinstance(names, str):  # one name, not its characters
            names = (names,)
        excluded = frozenset(self.index(name) for name in names)
        if excluded == self.start_excluded:
            return self
        view = copy.copy(self)
        view.start_excluded = excluded
        view._entry = {key: s for key, s in self._entry.items() if key[1] is not None}
        view._memo = {}
        return view

    def memo(self, owner: object) -> dict:
        """A dict for ``owner``'s objects derived from this graph (symbolic paths,
        solvers), kept on the graph and freed with it.

        An external cache keyed weakly by the graph would never free it, because what it
        caches refers to the graph; held here, the two form a cycle the collector frees.
        ``owner`` is any hashable key (an object that owns one cache).
        """
        found = self._memo.get(owner)
        if found is None:
            found = self._memo[owner] = {}
        return found

    def entry_set(self, k: int, producer: int | None) -> StateSet:
        """The set a state must lie in for primitive k to take it over: S_k for a measured
        state (``producer`` None; empty if k is in :attr:`start_excluded`), else S_k
        robust to the exit tube of primitive ``producer``, whose prediction the state is
        (:mod:`mp_ompl.tube`).

        Raises:
            UnknownNameError / OutOfRangeError: the tube shares no feature with S_k's.
        """
        key = (k, producer)
        found = self._entry.get(key)
        if found is None:
            s = self.primitives[k].safe_roa
            if producer is not None:
                s = s.robust_to(self.primitives[producer].exit_tube)
            elif k in self.start_excluded:
                s = Nowhere(like=s)
            found = self._entry[key] = s
        return found

    @property
    def has_exit_tubes(self) -> bool:
        """Whether any primitive carries an exit tube (else composition is point-wise)."""
        return any(p.exit_tube is not None for p in self.primitives)

    def goal_transfer(
        self, x: np.ndarray, producer: int | None = None
    ) -> tuple[np.ndarray, float] | None:
        """(x*_d, Δt_d) if the goal primitive applies from x with Δt = Δt_min, else None.

        ``producer``: the primitive whose prediction x is (None: a measured state)."""
        p = self.goal_primitive
        if not self.entry_set(self.goal_index, producer).contains(x, self.goal_args):
            return None
        t0 = self.goal.t0_s
        dt = p.dt_min(x, self.goal_args, t0)
        return p.setpoint(x, self.goal_args, t0 + dt), dt

    def goal_distance(self, x: np.ndarray, producer: int | None = None) -> float:
        """How far x is from admitting the goal transfer: max(0, -margin of S_d(ξ_d)), of
        its entry set when x is primitive ``producer``'s prediction."""
        return max(0.0, -self.entry_set(self.goal_index, producer).margin(x, self.goal_args))

    def cost_to_go(self, x: np.ndarray) -> float:
        """The heuristic J(x, x*_d(x, ξ_d, t0_d)) of Algorithm 1."""
        p = self.goal_primitive
        return float(self.cost(x, p.setpoint(x, self.goal_args, self.goal.t0_s)))
