"""Lie: joint-space PD along a cubic spline from the start pose to the lying pose."""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from control.compiled import CompiledFunction
from control.controllers.base import Controller
from control.dynamics import WholeBodyTerms
from control.feet import foot_terms
from control.kinematics import LegGeometry
from control.model import GRAVITY_MPS2, LieParams, Robot
from control.spline import cubic_basis
from mp_ompl.ops import NUMPY, Ops, Scalar


def lie_duration_s(
    q0_joints: Sequence[Scalar], goal: Sequence[float], params: LieParams, ops: Ops = NUMPY
) -> Scalar:
    """Duration (s) of Lie's spline from joints q0 to ``goal`` (nj,): the largest joint
    travel at ``params.joint_speed_radps``, at least ``params.min_duration_s`` (either
    backend)."""
    duration = params.min_duration_s
    speed = params.joint_speed_radps
    for i in range(len(goal)):
        duration = ops.fmax(duration, ops.fabs(q0_joints[i] - goal[i]) / speed)
    return duration


def _lie_law(geom: LegGeometry, kp: float, kd: float, weight_n: float) -> ca.Function:
    """τ = Kp (q* - q) + Kd (q̇* - q̇) + h_j - Σ_contact (R J_l)ᵀ (0, 0, m g / n), as SX."""
    q = ca.SX.sym("q", 19)
    v = ca.SX.sym("v", 18)
    contacts = ca.SX.sym("contacts", 4)
    q_ref = ca.SX.sym("q_ref", 12)
    dq_ref = ca.SX.sym("dq_ref", 12)
    h_j = ca.SX.sym("h_j", 12)
    feet = foot_terms(q, v, geom)
    n = ca.fmax(contacts[0] + contacts[1] + contacts[2] + contacts[3], 1.0)
    f = ca.SX.zeros(12)
    for i in range(4):
        f[3 * i + 2] = contacts[i] * weight_n / n
    tau = kp * (q_ref - q[7:]) + kd * (dq_ref - v[6:]) + h_j - ca.mtimes(feet.J[:, 6:].T, f)
    return ca.Function(
        "lie_law",
        [q, v, contacts, q_ref, dq_ref, h_j],
        [tau],
        ["q", "v", "contacts", "q_ref", "dq_ref", "h_j"],
        ["tau"],
    )


class LieController(Controller):
    """τ = Kp (q*(t) - q) + Kd (q̇*(t) - q̇) + τ_ff with q*(t) a cubic from q0 to the lying
    pose, clipped to the torque limits.

    τ_ff = h_j - Σ_contact J_iᵀ f_i holds the legs' own weight (h_j, pinocchio) and shares
    the trunk's weight evenly among the feet in contact (f_i = (0, 0, m g / n)); without
    it the PD sags ~0.09 rad under the body's weight. The law is one compiled CasADi
    function (the foot Jacobians analytic, :mod:`control.feet`).

    Args:
        kp_nm_per_rad: joint stiffness (N·m/rad); None: ``robot.params.lie``'s.
        kd_nms_per_rad: joint damping (N·m·s/rad); None: ``robot.params.lie``'s.
        robot, fallback_damping_nms: see :class:`Controller`.
    """

    name = "lie"

    def __init__(
        self,
        kp_nm_per_rad: float | None = None,
        kd_nms_per_rad: float | None = None,
        robot: Robot | None = None,
        fallback_damping_nms: float = 2.0,
    ) -> None:
        super().__init__(robot, fallback_damping_nms)
        self.params = self.robot.params.lie
        self.kp = float(self.params.kp_nm_per_rad if kp_nm_per_rad is None else kp_nm_per_rad)
        self.kd = float(self.params.kd_nms_per_rad if kd_nms_per_rad is None else kd_nms_per_rad)
        self.q_goal = self.robot.lie_joints()
        self._q0 = np.zeros(12)
        self._dq = np.zeros(12)
        self.duration_s = self.params.min_duration_s
        self.terms = WholeBodyTerms(self.robot)
        weight = self.robot.mass_kg * GRAVITY_MPS2
        self._law = CompiledFunction(_lie_law(self.robot.geometry, self.kp, self.kd, weight))
        self._in = self._law.inputs

    def _reset(self, q0, v0, xi, t0_s) -> None:
        self._q0 = q0[7:].copy()
        # The profile starts at rest: a moving start (after a fall) would fling the legs.
        self._dq = self.q_goal - self._q0
        self.duration_s = float(lie_duration_s(self._q0, self.q_goal, self.params))

    def reference(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(q*, q̇*) (12,), (12,) at time t_s (s)."""
        s, ds, _ = cubic_basis(self.duration_s, t_s - self.t0_s)
        return self._q0 + s * self._dq, ds * self._dq

    def _compute(self, q, v, contacts, t_s, out) -> bool:
        s, ds, _ = cubic_basis(self.duration_s, t_s - self.t0_s)
        ins = self._in
        np.multiply(self._dq, s, out=ins["q_ref"])
        ins["q_ref"] += self._q0
        np.multiply(self._dq, ds, out=ins["dq_ref"])
        ins["q"][:] = q
        ins["v"][:] = v
        ins["contacts"][:] = contacts
        self.terms.update_gravity(q, v)
        ins["h_j"][:] = self.terms.nle[6:]
        self._law()
        out[:] = self._law.outputs["tau"]
        return True
