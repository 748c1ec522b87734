"""The empty set: what a primitive excluded from a path's first step takes over from."""

from __future__ import annotations

import numpy as np

from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.sets.base import StateSet


class Nowhere(StateSet):
    """No state; one margin, -1 everywhere.

    Args:
        like: the set this one replaces (None: none). The planner memoises and checks
            the ξ-free and ξ-dependent parts of an entry set separately, in the structure
            of S's own split (``split_by_args``); this set splits the same way, each part
            empty, so every check a part of S would get rejects.
    """

    n_margins = 1

    def __init__(self, like: StateSet | None = None) -> None:
        free, dep = (self, None) if like is None else like.split_by_args()
        self._has_free = free is not None
        self._has_dep = dep is not None

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        return ops.vector([-1.0]) if ops.symbolic else np.array([-1.0])

    def margins_batch(self, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        return np.full((x.shape[0], 1), -1.0)

    @property
    def depends_on_args(self) -> bool:
        return self._has_dep

    def split_by_args(self) -> tuple[StateSet | None, StateSet | None]:
        return (self if self._has_free else None, self if self._has_dep else None)

    def excludes_for_all_args(self, x: np.ndarray) -> bool:
        return True
