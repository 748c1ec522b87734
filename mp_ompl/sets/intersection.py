"""The intersection of several state sets."""

from __future__ import annotations

import numpy as np

from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.sets.base import StateSet


class Intersection(StateSet):
    """All of ``sets`` at once; its margins are theirs, concatenated."""

    def __init__(self, *sets: StateSet) -> None:
        self.sets = tuple(sets)
        self.n_margins = sum(s.n_margins for s in self.sets)
        self._by_cost = sorted(self.sets, key=lambda s: s.depends_on_args)

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        parts = [s.margins(x, xi, ops) for s in self.sets if s.n_margins]
        if not parts:
            return np.empty(0) if not ops.symbolic else ops.vector([])
        return ops.concat(parts)

    def margins_batch(self, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        parts = [s.margins_batch(x, xi) for s in self.sets if s.n_margins]
        return np.concatenate(parts, axis=1) if parts else np.empty((x.shape[0], 0))

    def margin_batch(self, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        m = np.full(x.shape[0], np.inf)
        for s in self.sets:
            if s.n_margins:
                np.minimum(m, s.margin_batch(x, xi), out=m)
        return m

    def contains(self, x: np.ndarray, xi: np.ndarray) -> bool:
        # Sign only: stop at the first set that excludes x, trying ξ-free sets first.
        return all(s.contains(x, xi) for s in self._by_cost)

    def margin(self, x: np.ndarray, xi: np.ndarray) -> float:
        m = float("inf")
        for s in self.sets:
            v = s.margin(x, xi)
            if v < m:
                m = v
        return m

    @property
    def depends_on_args(self) -> bool:
        return any(s.depends_on_args for s in self.sets)

    def split_by_args(self) -> tuple[StateSet | None, StateSet | None]:
        free = [s for s in self.sets if not s.depends_on_args]
        dependent = [s for s in self.sets if s.depends_on_args]

        def join(parts: list[StateSet]) -> StateSet | None:
            if not parts:
                return None
            return parts[0] if len(parts) == 1 else Intersection(*parts)

        return join(free), join(dependent)

    def robust_to(self, tube):
        if tube is None:
            return self
        parts = [s.robust_to(tube) for s in self.sets]
        if all(a is b for a, b in zip(parts, self.sets, strict=True)):
            return self
        return Intersection(*parts)

    def excludes_for_all_args(self, x: np.ndarray) -> bool:
        return any(s.excludes_for_all_args(x) for s in self.sets)
