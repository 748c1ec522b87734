"""Exceptions of :mod:`mp_ompl`: one root, subclasses carry the offending data.

Every message names the field, the value and what was allowed, so that the CLI can print
it as one line.
"""

from __future__ import annotations

from collections.abc import Iterable


class MpOmplError(Exception):
    """Root of every error raised by :mod:`mp_ompl`."""


class InvalidStateError(MpOmplError):
    """A state vector is malformed: wrong shape, or NaN/Inf in it.

    Attributes:
        field: where the state came from (``"start state"``, ``"x0"``...).
        detail: what is wrong with it.
    """

    def __init__(self, field: str, detail: str) -> None:
        self.field = field
        self.detail = detail
        super().__init__(f"{field}: {detail}")


class ArgumentOutOfRangeError(MpOmplError):
    """An argument value ξ_i lies outside the primitive's argument box Ξ.

    Attributes:
        primitive: the primitive's name.
        name: the argument's name.
        value: the offending value.
        low, high: the allowed closed interval.
        unit: the argument's unit (may be empty).
    """

    def __init__(
        self, primitive: str, name: str, value: float, low: float, high: float, unit: str = ""
    ) -> None:
        self.primitive = primitive
        self.name = name
        self.value = value
        self.low = low
        self.high = high
        self.unit = unit
        suffix = f" {unit}" if unit else ""
        super().__init__(f"{primitive}: {name}={value:g} not in [{low:g}, {high:g}]{suffix}")


class ArgumentCountError(MpOmplError):
    """An argument vector has the wrong number of entries for its primitive."""

    def __init__(self, primitive: str, got: int, names: tuple[str, ...]) -> None:
        self.primitive = primitive
        self.got = got
        self.names = names
        expected = ", ".join(names) if names else "none"
        super().__init__(
            f"{primitive}: got {got} argument value(s), expected {len(names)} ({expected})"
        )


class UnknownNameError(MpOmplError):
    """A name (primitive, planner, problem, ...) is not one of the allowed ones.

    Attributes:
        kind: what was being named (``"primitive"``, ``"planner"``...).
        name: the offending name.
        allowed: the valid names.
    """

    def __init__(self, kind: str, name: str, allowed: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.allowed = tuple(allowed)
        super().__init__(f"unknown {kind} {name!r}; choose one of: {', '.join(self.allowed)}")


class StateDimensionMismatchError(MpOmplError):
    """Primitives (or a state and a graph) disagree on the state dimension."""

    def __init__(self, what: str, dim: int, expected: int) -> None:
        self.what = what
        self.dim = dim
        self.expected = expected
        super().__init__(f"{what} has state dimension {dim}, expected {expected}")


class DuplicatePrimitiveError(MpOmplError):
    """Two primitives of a graph share a name."""

    def __init__(self, name: str) -> None:
        self.name = name
        super().__init__(f"duplicate primitive name {name!r}: primitive names must be unique")


class MalformedArgumentBoxError(MpOmplError):
    """An argument box Ξ is malformed (mismatched lengths, NaN, low > high, bad names)."""

    def __init__(self, field: str, detail: str) -> None:
        self.field = field
        self.detail = detail
        super().__init__(f"argument box {field}: {detail}")


class InvalidParameterError(MpOmplError):
    """A numeric parameter is outside its allowed range.

    Attributes:
        name: the parameter.
        value: the offending value.
        allowed: a human-readable description of the allowed range.
    """

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{name}={value!r} not in {allowed}")


class NoControlLawError(MpOmplError):
    """A primitive without a control-law handle was asked for a control input."""

    def __init__(self, primitive: str) -> None:
        self.primitive = primitive
        super().__init__(f"primitive {primitive!r} has no control law k(x, xi, t)")
