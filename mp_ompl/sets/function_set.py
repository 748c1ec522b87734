"""A state set given by a user's margin function."""

from __future__ import annotations

from collections.abc import Callable

from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.sets.base import StateSet

MarginsFn = Callable[[Vector, Vector, Ops], Vector]


class FunctionSet(StateSet):
    """{x : margins_fn(x, ξ, ops) >= 0} for a user function written against ``ops``.

    Args:
        margins_fn: ``(x, xi, ops) -> (n_margins,)``, smooth, >= 0 inside.
        n_margins: length of its output.
        args_independent: the margins don't depend on ξ (enables the infeasibility proof).
    """

    def __init__(self, margins_fn: MarginsFn, n_margins: int, args_independent: bool = False):
        self._fn = margins_fn
        self.n_margins = int(n_margins)
        self._args_independent = args_independent

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        return self._fn(x, xi, ops)

    @property
    def depends_on_args(self) -> bool:
        return not self._args_independent
