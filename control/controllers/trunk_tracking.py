"""The trunk-tracking core of Stand and Walk: pinocchio terms → PD + ID-QP → torques."""

from __future__ import annotations

import numpy as np

from control.dynamics import WholeBodyTerms
from control.model import GRAVITY_MPS2, Robot
from control.qp import InverseDynamicsQP, QPGains
from control.spline import cubic_basis


class TrunkTracker:
    """Holds the whole-body terms, the ID-QP and the trunk integrators of one controller.

    Each tick the owner writes the trunk reference (:meth:`set_trunk_cubic` or
    :meth:`set_trunk_reference`) and, for swing feet, ``qp.foot_ref``; :meth:`solve` does
    the rest. The integral actions accumulate the QP's reported trunk errors (one tick
    late), bounded by ``integral_limit``.

    Args:
        robot: the robot.
        gains: PD gains and QP weights.
        solver: CasADi conic plugin.
        ki_lin_per_s3: (3,) integral gains on the trunk position error (1/s³).
        ki_ang_per_s3: integral gain on the orientation error (1/s³); joint friction and
            model errors otherwise leave a steady attitude error.
        integral_limit: bound of each integral action (m/s², rad/s²).
        (The last three: None takes ``robot.params.trunk_integral``'s.)
    """

    def __init__(
        self,
        robot: Robot,
        gains: QPGains | None = None,
        solver: str = "daqp",
        ki_lin_per_s3=None,
        ki_ang_per_s3: float | None = None,
        integral_limit: float | None = None,
    ) -> None:
        self.robot = robot
        ki = robot.params.trunk_integral
        ki_lin_per_s3 = ki.ki_lin_per_s3 if ki_lin_per_s3 is None else ki_lin_per_s3
        ki_ang_per_s3 = ki.ki_ang_per_s3 if ki_ang_per_s3 is None else ki_ang_per_s3
        integral_limit = ki.integral_limit if integral_limit is None else integral_limit
        self.terms = WholeBodyTerms(robot)
        self.qp = InverseDynamicsQP(
            robot.tau_max, robot.mass_kg * GRAVITY_MPS2, robot.geometry, gains, solver
        )
        self.ki = np.concatenate(
            [np.asarray(ki_lin_per_s3, dtype=float), np.full(3, float(ki_ang_per_s3))]
        )
        self.integral_limit = float(integral_limit)
        self.integrate = True
        self._ki_dt = np.zeros(6)
        self._have_errors = False

    def reset_integrators(self) -> None:
        """Zero the integral actions (at a primitive's reset)."""
        self.qp.integral.fill(0.0)
        self._have_errors = False

    def set_trunk_cubic(self, p0, p1, rpy0, rpy1, duration_s: float, t_s: float) -> None:
        """Rest-to-rest cubic from (p0, rpy0) to (p1, rpy1) (m, rad; sequences of 3 floats)
        over duration_s, sampled at plan time t_s (s)."""
        s, ds, dds = cubic_basis(duration_s, t_s)
        ref = []
        for a, b in ((p0, p1), (rpy0, rpy1)):
            d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
            ref += [a[k] + s * d[k] for k in range(3)]
            ref += [ds * d[k] for k in range(3)]
            ref += [dds * d[k] for k in range(3)]
        self.qp.ref[:] = ref

    def set_trunk_reference(self, pos, vel, acc, rpy, rpy_rate, rpy_acc) -> None:
        """Trunk reference: position, velocity, acceleration (world, m, m/s, m/s²) and
        roll-pitch-yaw with rates and accelerations (rad, rad/s, rad/s²); 3 floats each."""
        self.qp.ref[:] = (*pos, *vel, *acc, *rpy, *rpy_rate, *rpy_acc)

    def solve(
        self,
        q: np.ndarray,
        v: np.ndarray,
        stance: np.ndarray,
        dt_s: float,
        out: np.ndarray,
    ) -> bool:
        """Torques (12,) into ``out``; False if the QP failed.

        Args:
            q, v: state (19,), (18,).
            stance: (4,) bool, the feet held by no-slip constraints; the others track
                ``qp.foot_ref``.
            dt_s: time since the previous tick (s), for the integrators.
        """
        terms = self.terms
        terms.update_dynamics(q, v)
        qp = self.qp
        qp.set_dynamics(terms.mass_matrix, terms.nle)
        qp.q[:] = q
        qp.v[:] = v
        qp.stance[:] = stance
        if self.integrate and self._have_errors and dt_s > 0.0:
            np.multiply(self.ki, dt_s, out=self._ki_dt)
            self._ki_dt *= qp.errors
            qp.integral += self._ki_dt
            np.clip(qp.integral, -self.integral_limit, self.integral_limit, out=qp.integral)
        ok = qp.solve()
        self._have_errors = ok
        out[:] = qp.tau
        return ok
