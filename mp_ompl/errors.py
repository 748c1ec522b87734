"""Exceptions of :mod:`mp_ompl`: one root, subclasses carry the offending data.

Every message names the field, the value and what was allowed, so that the CLI can print
it as one line.
"""

from __future__ import annotations

from collections.abc import Iterable


class MpOmplError(Exception):
    """Root of every error the distribution raises (mp_ompl, robots, control, sim, loco).

    Each subclass also subclasses the matching builtin, so ``except ValueError`` works too.
    """


def _fmt(value: object) -> str:
    # numpy scalars print as np.float64(...) under repr(): show them as Python numbers
    if hasattr(value, "item") and getattr(value, "ndim", 1) == 0:
        value = value.item()
    return repr(value)


class UnknownNameError(MpOmplError, KeyError):
    """A name (primitive, planner, problem, arena, ...) is not one of the allowed ones.

    Attributes:
        kind: what was being named (``"primitive"``, ``"planner"``...): the field.
        name: the offending name.
        allowed: the valid names.
        hint: where the names come from or how to add one (may be empty), printed after
            them.
    """

    def __init__(self, kind: str, name: object, allowed: Iterable[str], hint: str = "") -> None:
        self.kind = kind
        self.name = name
        self.allowed = tuple(allowed)
        self.hint = hint
        super().__init__(kind, name)

    @property
    def field(self) -> str:
        return self.kind

    def __str__(self) -> str:  # KeyError's own __str__ would print the args tuple
        text = f"{self.kind}={self.name!r} not in {{{', '.join(self.allowed)}}}"
        return f"{text} ({self.hint})" if self.hint else text


class OutOfRangeError(MpOmplError, ValueError):
    """A value (parameter, option, argument, torque, duration ...) is outside its range.

    Attributes:
        field: the value's name, with its unit where it has one (``duration_s``).
        value: the offending value.
        allowed: the accepted range or set, as text (``(0, 600] s``).
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}={_fmt(value)} not in {allowed}")


class ArgumentOutOfRangeError(OutOfRangeError):
    """An argument value ξ_i lies outside the primitive's argument box Ξ.

    Attributes (besides :class:`OutOfRangeError`'s):
        primitive: the primitive's name; name: the argument's name.
        low, high: the allowed closed interval; unit: the argument's unit (may be empty).
    """

    def __init__(
        self, primitive: str, name: str, value: float, low: float, high: float, unit: str = ""
    ) -> None:
        self.primitive = primitive
        self.name = name
        self.low = low
        self.high = high
        self.unit = unit
        suffix = f" {unit}" if unit else ""
        self.field = f"{primitive}.{name}"
        self.value = float(value)
        self.allowed = f"[{low:g}, {high:g}]{suffix}"
        MpOmplError.__init__(self, f"{self.field}={self.value:g} not in {self.allowed}")


class MalformedArrayError(MpOmplError, ValueError):
    """A state, vector or array is malformed: wrong shape or length, NaN/Inf, bad norm.

    Attributes:
        field: which array or entry (``"x0"``, ``"q[3:7]"``, ``"xi"``).
        value: the offending value (a shape, a length, an entry).
        allowed: what was expected (``"shape (37,)"``, ``"finite"``).
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}={_fmt(value)} not in {allowed}")


class DuplicateNameError(MpOmplError, ValueError):
    """Two items that must be named uniquely (primitives of a graph...) share a name."""

    def __init__(self, kind: str, name: str) -> None:
        self.kind = kind
        self.field = kind
        self.name = name
        super().__init__(f"{kind}={name!r} not in unused names (names must be unique)")


class NotReadyError(MpOmplError, RuntimeError):
    """An object was used before the call that prepares it (``reset`` before ``compute``).

    Attributes:
        obj: what was used; needed: the call that must come first.
    """

    def __init__(self, obj: str, needed: str) -> None:
        self.obj = obj
        self.needed = needed
        super().__init__(f"{obj}: call {needed} first")


class SolverError(MpOmplError, RuntimeError):
    """A third-party solver or builder failed (a QP solver, CasADi, MuJoCo's compiler...).

    Attributes:
        solver: which one (``"daqp"``, ``"casadi"``, ``"mujoco"``).
        detail: what it said, or the invariant it broke.
    """

    def __init__(self, solver: str, detail: str) -> None:
        self.solver = solver
        self.detail = detail
        super().__init__(f"{solver}: {detail}")


class UnavailableError(MpOmplError, RuntimeError):
    """Something this machine lacks: offscreen rendering, a video encoder, a data file.

    Attributes:
        feature: what is missing (``"rendering"``, ``"A1 URDF"``).
        reason: one line saying why and how to get it.
    """

    def __init__(self, feature: str, reason: str) -> None:
        self.feature = feature
        self.reason = reason
        super().__init__(f"{feature} unavailable: {reason}")
