"""Walk: a diagonal-pair trot; ID-QP for the stance pair, Raibert-placed swing feet."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pinocchio as pin

from control.compiled import CompiledFunction
from control.controllers.base import Controller
from control.controllers.trunk_tracking import TrunkTracker
from control.feet import foot_terms
from control.kinematics import feet_world
from control.model import Robot
from control.plans import diagonal_pair_heights, stance_ground_z
from control.qp import QPGains
from control.spline import cubic_basis
from mp_ompl.arguments import ArgumentBox


class WalkController(Controller):
    """Trots at forward/lateral speed (vx, vy) (m/s, heading frame) and yaw rate wz (rad/s)
    at trunk height h (m).

    Trunk reference: level, height h over the ground under the standing diagonal pair at
    reset (:func:`control.plans.stance_ground_z`), yaw integrating wz, planar position
    integrating the commanded velocity (leading the trunk by at most ``max_lead_m``).
    The stance pair is held by no-slip constraints in the ID-QP; each swing foot follows a
    smooth arc from where it lifted to a Raibert target: under its hip at touchdown, plus
    v·T_stance/2 and ``raibert_gain_s``·(v - v*), within the step offsets Ξ's height
    range allows. A reset with one pair in the air (a restart mid-trot) lets that pair
    finish its swing first. Gains and gait timing: ``robot.params.walk``
    (:class:`control.model.WalkParams`).

    Args:
        gains: PD gains and QP weights (None: ``robot.params.walk.gains``).
        solver: CasADi conic plugin of the ID-QP.
        period_s: trot period (s); None: ``robot.params.walk.period_s``.
        robot, fallback_damping_nms: see :class:`Controller`.
    """

    name = "walk"

    @classmethod
    def argument_box(cls, robot: Robot) -> ArgumentBox:
        return robot.walk_args

    def __init__(
        self,
        gains: QPGains | None = None,
        solver: str = "daqp",
        period_s: float | None = None,
        robot: Robot | None = None,
        fallback_damping_nms: float = 2.0,
    ) -> None:
        super().__init__(robot, fallback_damping_nms)
        self.params = p = self.robot.params.walk
        self.tracker = TrunkTracker(self.robot, gains or p.gains, solver)
        self.period_s = float(p.period_s if period_s is None else period_s)
        self._pair = tuple(int(i) for i in p.pair)
        self._swing_fn = CompiledFunction(_swing_function(self.robot, 0.5 * self.period_s))
        self._sw_in, self._sw_out = self._swing_fn.inputs, self._swing_fn.outputs
        self._lift = self._sw_in["lift"].reshape(4, 3)  # a view: liftoffs go to the input
        self._stance = np.ones(4, dtype=bool)
        self._sched_prev = np.ones(4, dtype=bool)
        self._t_prev = 0.0
        self._pos_ref = np.zeros(2)
        self._yaw_ref = 0.0
        self._z0 = 0.0
        self._ground = 0.0
        self._phase0 = 0.0  # the schedule's phase at reset (0: pair 0 swings first)
        # A foot out of contact is pressed this far above the ground's level (m).
        self._press_offset_m = self.robot.foot_radius_m - 2 * p.touchdown_depth_m

    @property
    def ground_z_m(self) -> float:
        """Height of the ground under the feet at the last reset (m), which h is above."""
        return self._ground

    def _reset(self, q0, v0, xi, t0_s) -> None:
        self._ground = float(stance_ground_z(q0, self.robot.geometry))
        self._z0 = float(q0[2])
        self._pos_ref[:] = q0[0:2]
        R = pin.Quaternion(q0[3:7]).toRotationMatrix()
        self._yaw_ref = math.atan2(R[1, 0], R[0, 0])
        self._lift[:] = feet_world(q0, self.robot.geometry)
        # A restart mid-trot (a new ξ, a replan) finds one pair in the air: that pair
        # finishes its swing first, from where it is, while the other keeps standing.
        # Lifting the standing pair instead drops the trunk with no support.
        pair0_z, pair1_z = diagonal_pair_heights(self._lift)
        self._phase0 = 0.5 if pair1_z > pair0_z + self.params.swing_detect_m else 0.0
        self._sw_out["foot_pos"][:] = self._lift.reshape(-1)
        self._sw_in["ground"][0] = self._ground
        self._sched_prev[:] = True
        self._stance[:] = True
        self._t_prev = t0_s
        self.tracker.reset_integrators()

    def _compute(self, q, v, contacts, t_s, out) -> bool:
        h, vx_cmd, vy_cmd, wz_cmd = self.xi
        p = self.params
        tr = self.tracker
        dt = min(max(t_s - self._t_prev, 0.0), 0.01)
        self._t_prev = t_s
        t = t_s - self.t0_s
        ramp, dramp, _ = cubic_basis(p.ramp_s, t)
        # Trunk reference.
        self._yaw_ref += ramp * wz_cmd * dt
        cy, sy = math.cos(self._yaw_ref), math.sin(self._yaw_ref)
        vxw = ramp * (cy * vx_cmd - sy * vy_cmd)
        vyw = ramp * (sy * vx_cmd + cy * vy_cmd)
        self._pos_ref[0] += vxw * dt
        self._pos_ref[1] += vyw * dt
        lead = self._pos_ref - q[0:2]
        n = math.hypot(lead[0], lead[1])
        if n > p.max_lead_m:
            self._pos_ref[:] = q[0:2] + lead * (p.max_lead_m / n)
        z_goal = self._ground + h
        z_ref = self._z0 + ramp * (z_goal - self._z0)
        vz_ref = dramp * (z_goal - self._z0)
        tr.set_trunk_reference(
            (self._pos_ref[0], self._pos_ref[1], z_ref),
            (vxw, vyw, vz_ref),
            (0.0, 0.0, 0.0),
            (0.0, 0.0, self._yaw_ref),
            (0.0, 0.0, ramp * wz_cmd),
            (0.0, 0.0, 0.0),
        )
        # Gait schedule: pair 0 swings in the first half of the period, pair 1 in the second
        # (shifted by half a period when pair 1 was the one in the air at reset).
        phase = (t / self.period_s + self._phase0) % 1.0
        sw = self._sw_in["sw_phase"]
        pair = self._pair
        for i in range(4):
            sw[i] = 2.0 * phase - pair[i]
        feet_now = self._sw_out["foot_pos"].reshape(4, 3)  # previous tick's, 1 ms old
        stance = self._stance
        for i in range(4):
            swing = 0.0 <= sw[i] < 1.0
            if swing and self._sched_prev[i]:
                self._lift[i] = feet_now[i]  # liftoff: remember where from
            self._sched_prev[i] = not swing
            if swing:
                # a foot touching down late in its swing is taken as in stance
                stance[i] = bool(contacts[i]) and sw[i] > p.early_contact_phase
            else:
                # stance, or a late touchdown (no contact yet: keep pressing down)
                stance[i] = bool(contacts[i])
        ins = self._sw_in
        ins["q"][:] = q
        ins["v"][:] = v
        ins["v_des"][0], ins["v_des"][1] = vxw, vyw
        ins["heading"][0], ins["heading"][1] = cy, sy
        self._swing_fn()
        foot_ref = tr.qp.foot_ref
        targets = self._sw_out["foot_ref"].reshape(4, 9)
        for i in range(4):
            if 0.0 <= sw[i] < 1.0:
                foot_ref[i] = targets[i]
            elif not stance[i]:
                foot_ref[i, 2] = self._ground + self._press_offset_m
                foot_ref[i, 3:] = 0.0
        return tr.solve(q, v, stance, dt, out)


def _swing_function(robot: Robot, half_s: float) -> ca.Function:
    """Raibert targets and swing arcs of all four feet as SX (see :class:`WalkController`).

    Inputs: q (19,), v (18,), sw_phase (4,) (clamped to [0, 1] inside), lift (12,)
    liftoff positions, v_des (2,) commanded world velocity, heading (2,) = (cos, sin) of
    the yaw reference, ground (1,) height. Outputs: foot_ref (36,) = per foot p*, ṗ*, p̈*;
    foot_pos (12,) current foot positions (world, m).
    """
    geom = robot.geometry
    max_ox, max_oy = robot.params.walk_step_offset_m
    walk = robot.params.walk
    q = ca.SX.sym("q", robot.nq)
    v = ca.SX.sym("v", robot.nv)
    sw_phase = ca.SX.sym("sw_phase", 4)
    lift = ca.SX.sym("lift", 12)
    v_des = ca.SX.sym("v_des", 2)
    heading = ca.SX.sym("heading", 2)
    ground = ca.SX.sym("ground")
    feet = foot_terms(q, v, geom)
    R = feet.R
    v_world = ca.mtimes(R, v[0:3])
    w_world = ca.mtimes(R, v[3:6])
    cy, sy = heading[0], heading[1]
    hips = geom.hips.copy()
    hips[:, 1] += np.array(geom.abduction_offsets_m)
    k1, k2 = 1.0 / half_s, 1.0 / (half_s * half_s)
    refs = []
    for i in range(4):
        s = ca.fmin(ca.fmax(sw_phase[i], 0.0), 1.0)
        r_hip = ca.mtimes(R, ca.DM(hips[i]))
        hip = q[0:3] + r_hip
        hip_v = v_world + ca.cross(w_world, r_hip)
        t_left = (1.0 - s) * half_s
        d = hip_v[0:2] * (t_left + 0.5 * half_s) + walk.raibert_gain_s * (v_world[0:2] - v_des)
        # step offsets bounded in the heading frame (the reach Ξ was derived for)
        ox = ca.fmin(ca.fmax(cy * d[0] + sy * d[1], -max_ox), max_ox)
        oy = ca.fmin(ca.fmax(-sy * d[0] + cy * d[1], -max_oy), max_oy)
        td = ca.vertcat(
            hip[0] + cy * ox - sy * oy,
            hip[1] + sy * ox + cy * oy,
            ground + geom.foot_radius_m - walk.touchdown_depth_m,
        )
        b, db, ddb, c, dc, ddc = swing_profile(s)
        lo = lift[3 * i : 3 * i + 3]
        delta = td - lo
        lift_dir = ca.DM([0.0, 0.0, robot.params.walk_swing_height_m])
        refs += [
            lo + b * delta + c * lift_dir,
            k1 * (db * delta + dc * lift_dir),
            k2 * (ddb * delta + ddc * lift_dir),
        ]
    return ca.Function(
        "walk_swing",
        [q, v, sw_phase, lift, v_des, heading, ground],
        [ca.vertcat(*refs), feet.pos],
        ["q", "v", "sw_phase", "lift", "v_des", "heading", "ground"],
        ["foot_ref", "foot_pos"],
    )


def swing_profile(s):
    """(b, ḃ, b̈, c, ċ, c̈) per unit phase s in [0, 1] (float or SX): b = 3s² - 2s³ blends
    liftoff → touchdown, c = 64 s³(1-s)³ is the lift bump (1 at mid-swing); both start
    and end at rest."""
    u = s * (1.0 - s)
    du = 1.0 - 2.0 * s
    return (
        s * s * (3.0 - 2.0 * s),
        6.0 * u,
        6.0 - 12.0 * s,
        64.0 * u**3,
        192.0 * u * u * du,
        192.0 * (2.0 * u * du * du - 2.0 * u * u),
    )
