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

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        parts = [s.margins(x, xi, ops) for s in self.sets if s.n_margins]
        if not parts:
            return np.empty(0) if not ops.symbolic else ops.vector([])
        return ops.concat(parts)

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

    def excludes_for_all_args(self, x: np.ndarray) -> bool:
        return any(s.excludes_for_all_args(x) for s in self.sets)
