"""Errors of :mod:`mp_ompl.refine` that carry data of their own (see :mod:`mp_ompl.errors`)."""

from __future__ import annotations

from mp_ompl.errors import MalformedArrayError, SolverError


class InfeasiblePathError(MalformedArrayError):
    """A path handed to refinement is not feasible: a transfer does not apply, or it does
    not end in the goal primitive with ξ_d.

    Attributes (besides :class:`~mp_ompl.errors.MalformedArrayError`'s):
        index: the offending step (-1 for an empty path).
        reason: what is wrong there.
    """

    def __init__(self, index: int, reason: str) -> None:
        self.index = index
        self.reason = reason
        where = "path" if index < 0 else f"path[{index}]"
        super().__init__(where, reason, "a feasible path to the goal (refinement needs one)")


class SymbolicModelError(SolverError):
    """A primitive's setpoint, margins or Δt_min cannot be built as a CasADi expression.

    Attributes (besides :class:`~mp_ompl.errors.SolverError`'s):
        primitive: the primitive's name.
    """

    def __init__(self, primitive: str, detail: str) -> None:
        self.primitive = primitive
        super().__init__("casadi", f"primitive {primitive!r}: cannot build its model: {detail}")
