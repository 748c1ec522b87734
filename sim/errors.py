"""Exceptions of the ``sim`` package: one root, subclasses carry the offending data.

This module imports nothing heavy, so the CLI can list these types without loading MuJoCo.
"""

from __future__ import annotations

from collections.abc import Iterable


class SimError(Exception):
    """Root of every error raised by ``sim``."""


class InvalidArgumentError(SimError, ValueError):
    """A value given to ``sim`` is outside what it accepts.

    Attributes:
        field: the argument's name, with its unit where it has one (``duration_s``).
        value: the value that was given.
        allowed: the accepted range or set, as text (``(0, 600] s``).
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}={value!r} not in {allowed}")


class UnknownNameError(SimError, KeyError):
    """A name (arena, scenario, controller, initial state, ...) is not registered.

    Attributes:
        kind: what was looked up (``"scenario"``).
        name: the name that was given.
        valid: the registered names, sorted.
    """

    def __init__(self, kind: str, name: object, valid: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.valid = tuple(sorted(valid))
        super().__init__(kind, name)

    def __str__(self) -> str:
        return f"unknown {self.kind} {self.name!r}; valid: {', '.join(self.valid)}"


class InvalidTorqueError(SimError, ValueError):
    """A commanded joint torque is NaN, infinite or beyond the actuator's limit.

    Attributes:
        joint: the joint's name (pinocchio order, ``control.description.JOINT_NAMES``).
        value_nm: the commanded torque, N·m.
        limit_nm: the actuator's symmetric limit, N·m.
    """

    def __init__(self, joint: str, value_nm: float, limit_nm: float) -> None:
        self.joint = joint
        self.value_nm = float(value_nm)
        self.limit_nm = float(limit_nm)
        super().__init__(
            f"tau_nm[{joint}]={self.value_nm!r} not in [{-self.limit_nm}, {self.limit_nm}] N·m"
        )


class InvalidStateError(SimError, ValueError):
    """A state (q, v) handed to the simulator is malformed or outside the joint limits.

    Attributes:
        field: which entry is wrong (``"q[FL_calf_joint]"``, ``"quaternion norm"``).
        value: the offending value.
        allowed: the accepted range, as text.
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}={value!r} not in {allowed}")


class PhysicsDivergedError(SimError, RuntimeError):
    """MuJoCo flagged the state as invalid (NaN/huge position, velocity or acceleration).

    MuJoCo's automatic reset is disabled in our models, so the diverged state stays in
    ``physics.data`` for inspection instead of being silently replaced by the initial one.

    Attributes:
        time_s: simulation time at which it was detected, s.
        warnings: names of the MuJoCo warnings raised (``("mjWARN_BADQACC",)``).
    """

    def __init__(self, time_s: float, warnings: Iterable[str]) -> None:
        self.time_s = float(time_s)
        self.warnings = tuple(warnings)
        super().__init__(
            f"simulation diverged at t={self.time_s:.4f} s (MuJoCo: {', '.join(self.warnings)})"
        )


class RenderingUnavailableError(SimError, RuntimeError):
    """No working offscreen OpenGL backend (or no video encoder) on this machine.

    Attributes:
        reason: one line saying what is missing and how to get it.
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(reason)


class ModelBuildError(SimError, RuntimeError):
    """MuJoCo could not compile the A1 with its arena, or the result breaks an invariant.

    Attributes:
        arena: the arena's name.
        detail: MuJoCo's message, or the broken invariant.
    """

    def __init__(self, arena: str, detail: str) -> None:
        self.arena = arena
        self.detail = detail
        super().__init__(f"cannot build the A1 in arena {arena!r}: {detail}")
