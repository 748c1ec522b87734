"""Exceptions of the ``control`` package: one root, subclasses carry the offending data."""

from __future__ import annotations

from collections.abc import Iterable


class ControlError(Exception):
    """Root of every error raised by ``control``."""


class RobotDescriptionNotFoundError(ControlError):
    """The A1 URDF of example-robot-data was not found.

    Attributes:
        searched: the robot folders that were looked in.
    """

    def __init__(self, searched: list[str]) -> None:
        self.searched = list(searched)
        super().__init__(
            "a1_description/urdf/a1.urdf not found under "
            f"{', '.join(self.searched) or '(no site-packages)'}; "
            "install it with `pip install example-robot-data`"
        )


class ControlInputError(ControlError):
    """A state, contact vector or time handed to a controller is malformed.

    Attributes:
        field: which input (``"q"``, ``"v"``, ``"contacts"``, ``"t_s"``...).
        detail: what is wrong with it.
    """

    def __init__(self, field: str, detail: str) -> None:
        self.field = field
        self.detail = detail
        super().__init__(f"{field}: {detail}")


class ControllerNotResetError(ControlError):
    """A controller was asked for torques before ``reset(x0, xi, t0)``."""

    def __init__(self, controller: str) -> None:
        self.controller = controller
        super().__init__(f"{controller}: call reset(x0, xi, t0_s) before computing torques")


class UnknownChoiceError(ControlError):
    """A name (primitive, start state, QP solver...) is not one of the allowed ones.

    Attributes:
        kind: what was being named.
        name: the offending name.
        allowed: the valid names.
    """

    def __init__(self, kind: str, name: str, allowed: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.allowed = tuple(allowed)
        super().__init__(f"unknown {kind} {name!r}; choose one of: {', '.join(self.allowed)}")


class InvalidOptionError(ControlError):
    """A numeric option (duration, gain, seed...) is outside its allowed range.

    Attributes:
        name: the option.
        value: the offending value.
        allowed: the allowed range, human-readable.
    """

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{name}={value!r} not in {allowed}")


class QPSolverError(ControlError):
    """A QP solver could not be constructed through CasADi's conic interface.

    Attributes:
        solver: the CasADi conic plugin name.
        reason: the underlying error's message.
    """

    def __init__(self, solver: str, reason: str) -> None:
        self.solver = solver
        self.reason = reason
        super().__init__(f"QP solver {solver!r} unavailable: {reason}")
