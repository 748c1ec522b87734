"""Base class of the A1 primitives' control laws (the objects that run at 1 kHz)."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple

import numpy as np

from control.model import Robot, default_robot
from mp_ompl.arguments import EMPTY, ArgumentBox
from mp_ompl.errors import MalformedArrayError, NotReadyError

#: How far from 1 a quaternion's norm may be in a controller's input.
QUAT_NORM_TOL = 1e-3


class ControllerDiagnostics(NamedTuple):
    """Counters since the last reset.

    Attributes:
        ticks: calls of :meth:`Controller.compute`.
        qp_failures: ticks whose QP had no finite feasible solution; each of them sent the
            damping fallback instead (0 for controllers without a QP).
        saturated_ticks: ticks where a feedback torque was clipped to its limit (PD
            controllers; a QP respects the limits as constraints).
        last_qp_ok: whether the latest tick's QP succeeded (True without a QP).
    """

    ticks: int
    qp_failures: int
    saturated_ticks: int
    last_qp_ok: bool


class Controller(ABC):
    """k(x, ξ, t): ``reset(x0, xi, t0_s)`` once, then ``compute(q, v, contacts, t_s)`` per tick.

    Every tick returns 12 finite joint torques (N·m, pinocchio joint order) within
    ``tau_max``. A tick whose law fails (QP infeasible, non-finite output) sends the
    fallback ``-damping · q̇`` (clipped) and counts it in :attr:`diagnostics`.

    Args:
        robot: the robot (:func:`control.model.default_robot`, the A1, by default).
        fallback_damping_nms: joint damping of the fallback command (N·m·s/rad).
    """

    #: Primitive name ("lie", "stand", "walk", "land").
    name: ClassVar[str]

    @classmethod
    def argument_box(cls, robot: Robot) -> ArgumentBox:
        """Ξ of the primitive this controller implements, for ``robot`` (none by default)."""
        return EMPTY

    def __init__(self, robot: Robot | None = None, fallback_damping_nms: float = 2.0) -> None:
        self.robot = robot or default_robot()
        self.args = self.argument_box(self.robot)
        self.tau_max = self.robot.tau_max.copy()
        self._neg_tau_max = -self.tau_max
        nj = self.robot.nj
        self._nq, self._nv, self._nx = self.robot.nq, self.robot.nv, self.robot.nx
        self._tau_clipped = np.zeros(nj)
        self.fallback_damping_nms = float(fallback_damping_nms)
        self._tau = np.zeros(nj)
        self._ready = False
        self._ticks = 0
        self._qp_failures = 0
        self._saturated = 0
        self._last_ok = True
        self.xi = np.empty(0)
        self.t0_s = 0.0

    # -- lifecycle ---------------------------------------------------------------------

    def reset(self, x0: object, xi: object = (), t0_s: float = 0.0) -> None:
        """Start the primitive from state x0 = (q, v) (37,) with arguments ξ at time t0_s (s).

        Raises:
            MalformedArrayError: x0 malformed (shape, NaN/Inf, quaternion norm) or t0_s
                not finite.
            mp_ompl.errors.ArgumentOutOfRangeError / MalformedArrayError: ξ not in Ξ.
        """
        x = np.array(x0, dtype=float).reshape(-1)
        if x.shape != (self._nx,):
            raise MalformedArrayError("x0.shape", np.shape(x0), f"({self._nx},)")
        q, v = x[: self._nq], x[self._nq :]
        self._check(q, v)
        if not np.isfinite(t0_s):
            raise MalformedArrayError("t0_s", t0_s, "finite values")
        self.xi = self.args.check(xi, self.name)
        self.t0_s = float(t0_s)
        self._ticks = self._qp_failures = self._saturated = 0
        self._last_ok = True
        self._reset(q, v, self.xi, self.t0_s)
        self._ready = True

    def compute(self, q: np.ndarray, v: np.ndarray, contacts: np.ndarray, t_s: float):
        """Joint torques τ (12,) (N·m) at configuration q (19,), velocity v (18,), foot
        contacts (4,) bool (LEG_NAMES order) and time t_s (s).

        Raises:
            NotReadyError: before :meth:`reset`.
            MalformedArrayError: q, v or contacts of the wrong shape, or q, v not finite.
        """
        if not self._ready:
            raise NotReadyError(type(self).__name__, "reset(x0, xi, t0_s)")
        if q.shape != (self._nq,):
            raise MalformedArrayError("q.shape", q.shape, f"({self._nq},)")
        if v.shape != (self._nv,):
            raise MalformedArrayError("v.shape", v.shape, f"({self._nv},)")
        if not isinstance(contacts, np.ndarray) or contacts.dtype != bool:
            contacts = np.asarray(contacts, dtype=bool)
        if contacts.shape != (4,):
            raise MalformedArrayError("contacts.shape", contacts.shape, "(4,) bool")
        # One dot product is finite exactly when every entry is (for |x| < 1e150), and it
        # is cheaper than np.isfinite(...).all() on the 1 kHz path.
        if not math.isfinite(float(q @ q) + float(v @ v)):
            self._check(q, v)
        self._ticks += 1
        ok = self._compute(q, v, contacts, float(t_s), self._tau)
        tau = self._tau
        if ok and math.isfinite(float(tau @ tau)):
            np.clip(tau, self._neg_tau_max, self.tau_max, out=self._tau_clipped)
            if self._tau_clipped.tobytes() != tau.tobytes():
                self._saturated += 1
                tau[:] = self._tau_clipped
        else:
            self._qp_failures += 1
            ok = False
            self.fallback(v, tau)
        self._last_ok = ok
        return tau.copy()

    __call__ = compute

    def fallback(self, v: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The defined damping command -d·q̇ (12,), clipped to the limits (N·m)."""
        np.multiply(v[6:], -self.fallback_damping_nms, out=out)
        np.clip(out, -self.tau_max, self.tau_max, out=out)
        return out

    @property
    def diagnostics(self) -> ControllerDiagnostics:
        return ControllerDiagnostics(self._ticks, self._qp_failures, self._saturated, self._last_ok)

    # -- for subclasses ----------------------------------------------------------------

    @abstractmethod
    def _reset(self, q0: np.ndarray, v0: np.ndarray, xi: np.ndarray, t0_s: float) -> None:
        """Plan from the validated start (q0 (19,), v0 (18,)) and ξ."""

    @abstractmethod
    def _compute(
        self, q: np.ndarray, v: np.ndarray, contacts: np.ndarray, t_s: float, out: np.ndarray
    ) -> bool:
        """Write τ into ``out`` (12,); False when the law failed this tick."""

    @staticmethod
    def _check(q: np.ndarray, v: np.ndarray) -> None:
        for label, arr in (("q", q), ("v", v)):
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise MalformedArrayError(f"{label}[{bad[0]}]", float(arr[bad[0]]), "finite values")
        norm = float(np.linalg.norm(q[3:7]))
        if abs(norm - 1.0) > QUAT_NORM_TOL:
            raise MalformedArrayError("quaternion norm |q[3:7]|", norm, "[0.999, 1.001]")
