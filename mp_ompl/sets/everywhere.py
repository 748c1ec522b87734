"""The whole state space: the set with no constraint."""

from __future__ import annotations

import numpy as np

from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.sets.base import StateSet


class Everywhere(StateSet):
    """Every state; no margins, so :meth:`margin` is ``+inf``."""

    n_margins = 0

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        return ops.vector([]) if ops.symbolic else np.empty(0)

    @property
    def depends_on_args(self) -> bool:
        return False
