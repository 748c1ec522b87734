"""Errors of :mod:`mp_ompl.refine` (subclasses of the package root :class:`MpOmplError`)."""

from __future__ import annotations

from mp_ompl.errors import MpOmplError


class InfeasiblePathError(MpOmplError):
    """A path handed to refinement is not feasible: a transfer does not apply, or it does
    not end in the goal primitive with ξ_d.

    Attributes:
        index: the offending step (-1 for an empty path).
        reason: what is wrong there.
    """

    def __init__(self, index: int, reason: str) -> None:
        self.index = index
        self.reason = reason
        where = "path" if index < 0 else f"path step {index}"
        super().__init__(f"{where}: {reason}; refinement needs a feasible path to the goal")


class SymbolicModelError(MpOmplError):
    """A primitive's setpoint, margins or Δt_min cannot be built as a CasADi expression.

    Attributes:
        primitive: the primitive's name.
        detail: what went wrong (the CasADi or Python error).
    """

    def __init__(self, primitive: str, detail: str) -> None:
        self.primitive = primitive
        self.detail = detail
        super().__init__(f"primitive {primitive!r}: cannot build its CasADi model: {detail}")
