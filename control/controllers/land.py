"""Land: a high-damping task-space PD on the feet, targets placed by a SLIP-style law."""

from __future__ import annotations

import casadi as ca
import numpy as np

from control.compiled import CompiledFunction
from control.controllers.base import Controller
from control.dynamics import WholeBodyTerms
from control.feet import foot_terms
from control.kinematics import LegGeometry, leg_forward
from control.model import GRAVITY_MPS2, LandParams, Robot
from mp_ompl.ops import CASADI


class LandController(Controller):
    """Feet as stiff, heavily damped springs to targets under the hips (Ξ = ∅).

    Each foot i: F_i = R (Kp (p*_i - r_i) - Kd ṙ_i) + F_ff (world), with r_i the foot's
    position relative to the base in the base frame and ṙ_i its rate of change there;
    τ = J_legᵀ F + h_j (leg gravity). Targets keep a constant support polygon (the
    nominal footprint under the hips, at depth ``air_depth_m``) whose offset from the
    body is ``placement_s`` · v_xy (the SLIP neutral point plus a braking lead), so the
    stance phase removes the horizontal velocity while the spring-dampers absorb the fall
    and level the trunk. The offset is set in flight and fades out over ``settle_s``
    after touchdown, while the depth moves to ``rest_depth_m``. In contact each foot also
    pushes the body's weight share, F_ff = (0, 0, -mg/n), and its force is kept unilateral
    (it pushes, never pulls) and within a friction cone of ``mu``. Settings:
    ``robot.params.land`` (:class:`control.model.LandParams`).

    Args:
        kp_n_per_m: (3,) foot stiffness, world x, y, z (N/m); None: the params'.
        kd_ns_per_m: (3,) foot damping (N·s/m); None: the params'.
        robot, fallback_damping_nms: see :class:`Controller`.
    """

    name = "land"

    def __init__(
        self,
        kp_n_per_m=None,
        kd_ns_per_m=None,
        robot: Robot | None = None,
        fallback_damping_nms: float = 2.0,
    ) -> None:
        super().__init__(robot, fallback_damping_nms)
        self.params = p = self.robot.params.land
        self.kp = np.asarray(p.kp_n_per_m if kp_n_per_m is None else kp_n_per_m, dtype=float)
        self.kd = np.asarray(p.kd_ns_per_m if kd_ns_per_m is None else kd_ns_per_m, dtype=float)
        self.terms = WholeBodyTerms(self.robot)
        weight = self.robot.mass_kg * GRAVITY_MPS2
        self._law = CompiledFunction(_land_law(self.robot.geometry, self.kp, self.kd, weight, p))
        self._in = self._law.inputs
        self.touchdown_s: float | None = None
        self._offset = np.zeros(2)

    def _reset(self, q0, v0, xi, t0_s) -> None:
        self.touchdown_s = None
        self._offset.fill(0.0)
        # the first tick's placement comes from x0's velocity
        self._in["q"][:] = q0
        self._in["v"][:] = v0
        self._law()

    def _compute(self, q, v, contacts, t_s, out) -> bool:
        ins, outs = self._in, self._law.outputs
        ins["q"][:] = q
        ins["v"][:] = v
        ins["contacts"][:] = contacts
        if self.touchdown_s is None:
            # Flight: the footprint follows the velocity (the law's "offset_air" output of
            # the previous tick: SLIP placement); the first contact freezes it.
            self._offset[:] = outs["offset_air"]
            if contacts.any():
                self.touchdown_s = t_s
        p = self.params
        if self.touchdown_s is None:
            depth, fade = p.air_depth_m, 1.0
        else:
            # Stance: the placement is done; the offset fades out and the legs shorten to
            # the rest depth (feeding the stance velocity back into the targets would
            # rock the trunk through the horizontal springs' moment).
            s = min((t_s - self.touchdown_s) / p.settle_s, 1.0)
            blend = s * s * (3 - 2 * s)
            depth = p.air_depth_m + (p.rest_depth_m - p.air_depth_m) * blend
            fade = 1.0 - blend
        np.multiply(self._offset, fade, out=ins["offset"])
        ins["depth"][0] = depth
        self.terms.update_gravity(q, v)
        ins["h_j"][:] = self.terms.nle[6:]
        self._law()
        out[:] = outs["tau"]
        return True


def _land_law(
    geom: LegGeometry, kp: np.ndarray, kd: np.ndarray, weight_n: float, params: LandParams
) -> ca.Function:
    """Land's foot springs as SX (see :class:`LandController`).

    In the base frame the foot's position relative to the base is r_b(q_l) and its rate
    of change is J_l q̇_l (the base's own motion cancels), so F_b = Kp (p* - r_b) - Kd J_l q̇_l;
    τ_l = (R J_l)ᵀ F_world. Outputs also the flight placement offset of this state.
    """
    q = ca.SX.sym("q", 19)
    v = ca.SX.sym("v", 18)
    contacts = ca.SX.sym("contacts", 4)
    offset = ca.SX.sym("offset", 2)
    depth = ca.SX.sym("depth")
    h_j = ca.SX.sym("h_j", 12)
    feet = foot_terms(q, v, geom)
    R = feet.R
    n = ca.fmax(contacts[0] + contacts[1] + contacts[2] + contacts[3], 1.0)
    share = weight_n / n
    off_b = ca.mtimes(R.T, ca.vertcat(offset, 0.0))
    nominal = geom.nominal_feet_base
    tau = []
    for i in range(4):
        q_l = q[7 + 3 * i : 10 + 3 * i]
        dq_l = v[6 + 3 * i : 9 + 3 * i]
        r_b = ca.vertcat(*leg_forward(i, [q_l[0], q_l[1], q_l[2]], geom, CASADI))
        J_l = ca.jacobian(r_b, q_l)
        target = ca.vertcat(nominal[i, 0], nominal[i, 1], -depth) + off_b
        F_b = ca.DM(kp) * (target - r_b) - ca.DM(kd) * ca.mtimes(J_l, dq_l)
        F = ca.mtimes(R, F_b)
        # A foot on the ground pushes (never pulls), within the friction cone of mu.
        fz = ca.fmin(F[2] - share, 0.0)
        fxy = ca.sqrt(F[0] * F[0] + F[1] * F[1] + 1e-12)
        scale = ca.fmin(1.0, params.mu * -fz / fxy)
        on = contacts[i] > 0.5
        F = ca.vertcat(
            ca.if_else(on, F[0] * scale, F[0]),
            ca.if_else(on, F[1] * scale, F[1]),
            ca.if_else(on, fz, F[2]),
        )
        tau.append(ca.mtimes(ca.mtimes(R, J_l).T, F))
    v_world = ca.mtimes(R, v[0:3])
    lim = params.max_offset_m
    offset_air = ca.fmin(ca.fmax(params.placement_s * v_world[0:2], -lim), lim)
    return ca.Function(
        "land_law",
        [q, v, contacts, offset, depth, h_j],
        [h_j + ca.vertcat(*tau), offset_air],
        ["q", "v", "contacts", "offset", "depth", "h_j"],
        ["tau", "offset_air"],
    )
