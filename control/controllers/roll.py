"""Roll: joint PD through a leg pose that rolls a robot lying on its back or side onto its
belly, then along a cubic to Lie's folded pose."""

from __future__ import annotations

import numpy as np

from control.controllers.base import Controller
from control.model import Robot
from control.spline import cubic_basis


def rolls_over_left(q: np.ndarray) -> bool:
    """Whether a robot at configuration q (19,) rolls over its trunk's left side: true when
    the left side is the lower one (the world z of the trunk's y axis is negative, from
    q's quaternion (x, y, z, w)), so the legs push the raised right side up and over.
    Pushing on the lower side instead turns a side-lying robot back onto its back
    (tests/loco/test_roll.py)."""
    x, y, z, w = (float(c) for c in q[3:7])
    return 2.0 * (y * z + w * x) < 0.0


class RollController(Controller):
    """Self-righting (Ξ = ∅): τ = Kp (q*(t) - q) + Kd (q̇*(t) - q̇), clipped.

    q*(t) runs three segments from the start's joints (the profile starts at rest, so a
    robot still tumbling does not fling its legs):

    1. a cubic to the roll pose (:meth:`control.model.Robot.roll_joints`, side chosen
       at reset by :func:`rolls_over_left`) in ``push_s``: the pushing legs press on the
       ground beside the raised side and turn the trunk over the lower one;
    2. a hold of ``robot.params.roll.hold_s``;
    3. a cubic to Lie's folded pose (``robot.lie_joints()``) in ``fold_s``; held after.

    No gravity feed-forward: upside down the legs carry no body weight, and the PD's
    stiffness is what pushes. Not a primitive of the graph (no S is identified for it):
    the executive runs it as a fallback for a robot at rest past 60° of tilt, where no
    primitive's S reaches, and plans again once it lies on its belly; the state machine
    runs it past 90°, as Cheetah-Software's RecoveryStand does.

    Args:
        kp_nm_per_rad: joint stiffness (N·m/rad); None: ``robot.params.roll``'s.
        kd_nms_per_rad: joint damping (N·m·s/rad); None: ``robot.params.roll``'s.
        robot, fallback_damping_nms: see :class:`Controller`.

    Segment timing: ``robot.params.roll`` (:class:`control.model.RollParams`).

    Attributes (after reset):
        over_left: the side it rolls over.
        push_s, fold_s: segment durations (s); ``done_s``: when the fold ends (sim time, s).
    """

    name = "roll"

    def __init__(
        self,
        kp_nm_per_rad: float | None = None,
        kd_nms_per_rad: float | None = None,
        robot: Robot | None = None,
        fallback_damping_nms: float = 2.0,
    ) -> None:
        super().__init__(robot, fallback_damping_nms)
        self.params = p = self.robot.params.roll
        self.kp = float(p.kp_nm_per_rad if kp_nm_per_rad is None else kp_nm_per_rad)
        self.kd = float(p.kd_nms_per_rad if kd_nms_per_rad is None else kd_nms_per_rad)
        self.q_fold = self.robot.lie_joints()
        self.over_left = True
        self._q0 = np.zeros(12)
        self._q_roll = np.zeros(12)
        self._d1 = np.zeros(12)  # push segment: q_roll - q0
        self._d2 = np.zeros(12)  # fold segment: q_fold - q_roll
        self._ref = np.zeros(12)
        self._dref = np.zeros(12)
        self._tmp = np.zeros(12)
        self.push_s = p.push_min_s
        self.fold_s = p.fold_min_s
        self.done_s = 0.0

    def _reset(self, q0, v0, xi, t0_s) -> None:
        self.over_left = rolls_over_left(q0)
        self._q0[:] = q0[7:]
        self._q_roll[:] = self.robot.roll_joints(self.over_left)
        np.subtract(self._q_roll, self._q0, out=self._d1)
        np.subtract(self.q_fold, self._q_roll, out=self._d2)
        p = self.params
        self.push_s = max(p.push_min_s, float(np.abs(self._d1).max()) / p.push_speed_radps)
        self.fold_s = max(p.fold_min_s, float(np.abs(self._d2).max()) / p.fold_speed_radps)
        self.done_s = t0_s + self.push_s + p.hold_s + self.fold_s

    def reference(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(q*, q̇*) (12,), (12,) at time t_s (s)."""
        self._fill_reference(t_s)
        return self._ref.copy(), self._dref.copy()

    def _fill_reference(self, t_s: float) -> None:
        tau = t_s - self.t0_s
        fold_start = self.push_s + self.params.hold_s
        if tau < fold_start:
            s, ds, _ = cubic_basis(self.push_s, tau)
            base, delta = self._q0, self._d1
        else:
            s, ds, _ = cubic_basis(self.fold_s, tau - fold_start)
            base, delta = self._q_roll, self._d2
        np.multiply(delta, s, out=self._ref)
        self._ref += base
        np.multiply(delta, ds, out=self._dref)

    def _compute(self, q, v, contacts, t_s, out) -> bool:
        self._fill_reference(t_s)
        np.subtract(self._ref, q[7:], out=out)
        out *= self.kp
        np.subtract(self._dref, v[6:], out=self._tmp)
        self._tmp *= self.kd
        out += self._tmp
        return True
