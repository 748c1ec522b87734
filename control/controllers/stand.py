"""Stand: ID-QP tracking a task-space PD on a cubic trunk trajectory, four feet fixed."""

from __future__ import annotations

import numpy as np

from control.controllers.base import Controller
from control.controllers.trunk_tracking import TrunkTracker
from control.kinematics import feet_world
from control.model import Robot
from control.plans import stand_plan
from control.qp import QPGains
from mp_ompl.arguments import ArgumentBox


class StandController(Controller):
    """Drives the trunk to height h and attitude (θx, θy, θz), CoM over the feet's centroid.

    Each tick: trunk reference from the cubic plan (:func:`control.plans.stand_plan`);
    desired trunk accelerations from a task-space PD; an ID-QP (full-body dynamics,
    no-slip on the feet in contact, friction pyramids, torque limits) finds the torques.
    Feet not in contact are sent back to the ground where they started (swing task), and
    the plan's clock waits until at least ``min_contacts_to_rise`` feet touch (settings:
    ``robot.params.stand``, :class:`control.model.StandParams`).

    Args:
        gains: PD gains and QP weights (None: ``robot.params.stand.gains``).
        solver: CasADi conic plugin of the ID-QP.
        robot, fallback_damping_nms: see :class:`Controller`.
    """

    name = "stand"

    @classmethod
    def argument_box(cls, robot: Robot) -> ArgumentBox:
        return robot.stand_args

    def __init__(
        self,
        gains: QPGains | None = None,
        solver: str = "daqp",
        robot: Robot | None = None,
        fallback_damping_nms: float = 2.0,
    ) -> None:
        super().__init__(robot, fallback_damping_nms)
        self.params = self.robot.params.stand
        self.tracker = TrunkTracker(self.robot, gains or self.params.gains, solver)
        self.plan = None
        self._clock_s = 0.0
        self._t_prev = 0.0
        self._p0 = self._p1 = self._rpy0 = self._rpy1 = (0.0, 0.0, 0.0)
        self._duration = 1.0

    def _reset(self, q0, v0, xi, t0_s) -> None:
        plan = stand_plan(q0, xi, self.robot)
        self.plan = plan
        self._p0 = tuple(float(c) for c in plan.p0)
        self._p1 = tuple(float(c) for c in plan.p1)
        self._rpy0 = tuple(float(c) for c in plan.rpy0)
        self._rpy1 = tuple(float(c) for c in plan.rpy1)
        self._duration = float(plan.duration_s)
        self._clock_s = 0.0
        self._t_prev = t0_s
        tr = self.tracker
        tr.reset_integrators()
        # A foot out of contact goes back down where it is, aiming just below the ground
        # (estimated under the feet) so that it presses until the contact closes.
        ground = self._p1[2] - float(xi[0])
        foot_ref = tr.qp.foot_ref
        foot_ref.fill(0.0)
        foot_ref[:, 0:3] = feet_world(q0, self.robot.geometry)
        foot_ref[:, 2] = ground + self.robot.foot_radius_m - self.params.foot_press_depth_m

    def _compute(self, q, v, contacts, t_s, out) -> bool:
        dt = min(max(t_s - self._t_prev, 0.0), 0.01)
        self._t_prev = t_s
        tr = self.tracker
        rising = int(np.count_nonzero(contacts)) >= self.params.min_contacts_to_rise
        if rising:
            self._clock_s += dt
        tr.integrate = rising
        tr.set_trunk_cubic(
            self._p0, self._p1, self._rpy0, self._rpy1, self._duration, self._clock_s
        )
        return tr.solve(q, v, contacts, dt, out)
