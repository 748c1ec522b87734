"""Base class of the A1 primitives' control laws (the objects that run at 1 kHz)."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple

import numpy as np

from control.errors import ControlInputError, ControllerNotResetError
from control.model import NJ, NQ, NV, NX, A1Model, a1_model
from mp_ompl.arguments import EMPTY, ArgumentBox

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
        model: the pinocchio A1 model (the shared one by default).
        fallback_damping_nms: joint damping of the fallback command (N·m·s/rad).
    """

    #: Primitive name ("lie", "stand", "walk", "land").
    name: ClassVar[str]
    #: Ξ of the primitive the controller implements.
    args: ClassVar[ArgumentBox] = EMPTY

    def __init__(self, model: A1Model | None = None, fallback_damping_nms: float = 2.0) -> None:
        self.robot = model or a1_model()
        self.tau_max = self.robot.tau_max.copy()
        self._neg_tau_max = -self.tau_max
        self._tau_clipped = np.zeros(NJ)
        self.fallback_damping_nms = float(fallback_damping_nms)
        self._tau = np.zeros(NJ)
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
            ControlInputError: x0 malformed (shape, NaN/Inf, quaternion norm) or t0_s not
                finite.
            mp_ompl.errors.ArgumentOutOfRangeError / ArgumentCountError: ξ not in Ξ.
        """
        x = np.array(x0, dtype=float).reshape(-1)
        if x.shape != (NX,):
            raise ControlInputError("x0", f"shape {np.shape(x0)}, expected ({NX},)")
        q, v = x[:NQ], x[NQ:]
        self._check(q, v)
        if not np.isfinite(t0_s):
            raise ControlInputError("t0_s", f"{t0_s} is not finite")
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
            ControllerNotResetError: before :meth:`reset`.
            ControlInputError: q, v or contacts of the wrong shape, or q, v not finite.
        """
        if not self._ready:
            raise ControllerNotResetError(type(self).__name__)
        if q.shape != (NQ,) or v.shape != (NV,):
            raise ControlInputError("q, v", f"shapes {q.shape}, {v.shape}; expected (19,), (18,)")
        if not isinstance(contacts, np.ndarray) or contacts.dtype != bool:
            contacts = np.asarray(contacts, dtype=bool)
        if contacts.shape != (4,):
            raise ControlInputError("contacts", f"shape {contacts.shape}, expected (4,) bool")
        # One dot product is finite exactly when every entry is (for |x| < 1e150): a few
        # µs cheaper than np.isfinite(...).all() on this machine.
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
                raise ControlInputError(f"{label}[{bad[0]}]", f"{arr[bad[0]]} is not finite")
        norm = float(np.linalg.norm(q[3:7]))
        if abs(norm - 1.0) > QUAT_NORM_TOL:
            raise ControlInputError("q[3:7]", f"quaternion norm {norm:.6f}, expected 1 ± 1e-3")
