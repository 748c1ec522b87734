"""The A1's inverse-dynamics QP with its task-space PD, solved through CasADi's conic
interface.

Decision variables z = (v̇ (18), f (12)): generalised accelerations and the ground forces
on the four feet (world frame, N). Joint torques are eliminated, τ = M_j v̇ + h_j - J_jᵀ f
(rows 6: of the dynamics), so the QP has 30 variables whatever the contact set and the
torque limits become linear rows. Constraints (46 rows):

* rows 0-5: the unactuated base dynamics M_b v̇ + h_b = J_bᵀ f (equality);
* rows 6-17: -τ_max <= τ = M_j v̇ + h_j - J_jᵀ f <= τ_max;
* rows 18-29: per stance foot, J_i v̇ = -J̇_i v - k_slip v_foot (no slip; free for swing);
* rows 30-45: friction pyramids |f_x|, |f_y| <= μ f_z.

Swing feet have f = 0 through the variable bounds. Cost ½ zᵀHz + gᵀz =
Σ_k w_k (v̇_k - b_k)² / 2 over the base coordinates (the trunk task), plus
w_foot ||J_i v̇ + J̇_i v - a_i||² / 2 per swing foot with v̇_base at its target b (so the
task acts on the leg's joints), plus small regularisation of the joint accelerations and
of the forces' distance to an even share of the weight.

Tasks (the PD inside the same function): trunk a_lin = p̈* + Kp (p* - p) + Kd (ṗ* - ṗ) + i_lin
and ω̇ = ω̇* + Kp_R log(R* Rᵀ) + Kd_R (ω* - ω) + i_ang (world), turned into targets b for
pinocchio's base-frame v̇[0:6] (world linear acceleration = R (v̇_lin + ω × v_lin)); swing
feet a = p̈*_f + Kp_f (p*_f - p_f) + Kd_f (ṗ*_f - ṗ_f) (world).

Speed: everything after pinocchio's M and h — the feet's kinematics (analytic, see
:mod:`control.feet`), the PD, assembling H, g, A and the bounds with their structural
sparsity, the solve, recovering τ and checking the solution — is one CasADi Function (SX
assembly, the conic plugin, SX recovery) evaluated through a FunctionBuffer over
preallocated NumPy arrays: a dict call of the bare plugin, or the same assembly in NumPy,
costs far more per-call overhead (benchmarks/bench_control.py prints the figures).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from control.compiled import CompiledFunction
from control.feet import foot_terms
from control.kinematics import LegGeometry
from control.model import QPGains
from mp_ompl.errors import SolverError, UnknownNameError

#: Plugins accepted for the QP, with the options that silence them.
SOLVER_OPTIONS: dict[str, dict] = {
    "daqp": {},
    "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-6, "eps_rel": 1e-6, "polish": True}},
    "qpoases": {"printLevel": "none", "sparse": False},
    "proxqp": {},
    "qrqp": {"print_iter": False, "print_header": False, "print_info": False},
    "highs": {"highs": {"output_flag": False}},
}

N_VAR = 30
N_CON = 46
#: Largest squared constraint violation accepted in a returned solution ((N, N·m, m/s²)²).
FEASIBILITY_TOL_SQ = 1e-6


def mass_matrix_sparsity() -> ca.Sparsity:
    """Structural non-zeros of the A1's M (18, 18): base rows and columns, and one 3×3
    block per leg (the legs hang off the base independently)."""
    mask = np.zeros((18, 18), dtype=bool)
    mask[:6, :] = True
    mask[:, :6] = True
    for i in range(4):
        mask[6 + 3 * i : 9 + 3 * i, 6 + 3 * i : 9 + 3 * i] = True
    return _sparsity_of(mask)


def _sparsity_of(mask: np.ndarray) -> ca.Sparsity:
    rows, cols = np.nonzero(mask)
    return ca.Sparsity.triplet(mask.shape[0], mask.shape[1], rows.tolist(), cols.tolist())


def _c_order_indices(sp: ca.Sparsity) -> np.ndarray:
    """Indices into a C-ordered flat array of the entries of ``sp``, in CasADi's order."""
    rows, cols = sp.get_triplet()
    return np.asarray(rows, dtype=np.intp) * sp.size2() + np.asarray(cols, dtype=np.intp)


def _rpy_to_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = ca.cos(r), ca.sin(r), ca.cos(p), ca.sin(p), ca.cos(y), ca.sin(y)
    return ca.vertcat(
        ca.horzcat(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        ca.horzcat(sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        ca.horzcat(-sp, cp * sr, cp * cr),
    )


def _log3(R):
    """Rotation vector of R (rad); exact away from π, smooth through 0."""
    cos_t = ca.fmin(ca.fmax(0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0), -1.0), 1.0)
    theta = ca.acos(cos_t)
    vee = 0.5 * ca.vertcat(R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1])
    small = theta < 1e-4
    scale = ca.if_else(small, 1.0 + theta * theta / 6.0, theta / ca.sin(ca.fmax(theta, 1e-4)))
    return scale * vee


def _build_function(
    solver: str, tau_max: np.ndarray, k: QPGains, weight_n: float, geom: LegGeometry
) -> ca.Function:
    """The whole tick after pinocchio's M and h as one CasADi Function (see module doc)."""
    SX = ca.SX
    M = SX.sym("M", mass_matrix_sparsity())
    nle = SX.sym("nle", 18)
    q = SX.sym("q", 19)
    v = SX.sym("v", 18)
    stance = SX.sym("stance", 4)
    ref = SX.sym("ref", 18)  # p*, ṗ*, p̈* (world); rpy*, rpy rates, rpy accelerations
    foot_ref = SX.sym("foot_ref", 36)  # per foot p*, ṗ*, p̈* (world), feet stacked
    integral = SX.sym("integral", 6)  # integral actions (m/s², rad/s²)
    inputs = [M, nle, q, v, stance, ref, foot_ref, integral]
    feet = foot_terms(q, v, geom)
    J, drift, foot_pos, foot_vel = feet.J, feet.drift, feet.pos, feet.vel

    # Trunk PD → base-frame acceleration targets b.
    R = feet.R
    v_lin, w_loc = v[0:3], v[3:6]
    p_ref, v_ref, a_ref = ref[0:3], ref[3:6], ref[6:9]
    rpy, rpy_d, rpy_dd = ref[9:12], ref[12:15], ref[15:18]
    R_ref = _rpy_to_matrix(rpy[0], rpy[1], rpy[2])
    cr, sr, cp, sp = ca.cos(rpy[0]), ca.sin(rpy[0]), ca.cos(rpy[1]), ca.sin(rpy[1])
    E = ca.vertcat(ca.horzcat(1, 0, -sp), ca.horzcat(0, cr, sr * cp), ca.horzcat(0, -sr, cr * cp))
    w_ref = ca.mtimes(R_ref, ca.mtimes(E, rpy_d))
    dw_ref = ca.mtimes(R_ref, ca.mtimes(E, rpy_dd))
    e_p = p_ref - q[0:3]
    e_R = _log3(ca.mtimes(R_ref, R.T))
    kp_lin, kd_lin = ca.DM(k.kp_lin_per_s2), ca.DM(k.kd_lin_per_s)
    a_lin = a_ref + kp_lin * e_p + kd_lin * (v_ref - ca.mtimes(R, v_lin)) + integral[0:3]
    a_ang = dw_ref + k.kp_ang_per_s2 * e_R + k.kd_ang_per_s * (w_ref - ca.mtimes(R, w_loc))
    a_ang += integral[3:6]
    b = ca.vertcat(ca.mtimes(R.T, a_lin) - ca.cross(w_loc, v_lin), ca.mtimes(R.T, a_ang))

    # Feet: swing accelerations, slip right-hand sides.
    on = ca.vertcat(*[stance[i // 3] for i in range(12)]) > 0.5
    slip = -drift - k.k_slip_per_s * foot_vel
    fr = ca.reshape(foot_ref, 9, 4)
    pf_ref = ca.vec(fr[0:3, :])
    vf_ref = ca.vec(fr[3:6, :])
    af_ref = ca.vec(fr[6:9, :])
    a_sw = af_ref + k.kp_foot_per_s2 * (pf_ref - foot_pos) + k.kd_foot_per_s * (vf_ref - foot_vel)

    # Cost.
    w_b = ca.DM(k.w_trunk)
    H_v = SX(ca.diag(ca.vertcat(w_b, k.w_reg_acc * ca.DM.ones(12))))
    g_v = ca.vertcat(-w_b * b, SX.zeros(12))
    # Swing feet: the task ||J_b v̇_b + J_l q̈_l + J̇v - a||² with the base acceleration taken
    # at its target b, i.e. ||J_l q̈_l - (a - J̇v - J_b b)||² on the leg's own joints. This
    # drops the base coupling from H (half of the function's operations) at the cost of
    # the swing leg assuming the trunk task is met.
    for i in range(4):
        rows = slice(3 * i, 3 * i + 3)
        J_b, J_l = J[rows, 0:6], J[rows, 6 + 3 * i : 9 + 3 * i]
        w_i = k.w_foot * (1.0 - stance[i])
        target = a_sw[rows] - drift[rows] - ca.mtimes(J_b, b)
        legs = slice(6 + 3 * i, 9 + 3 * i)
        H_v[legs, legs] += w_i * ca.mtimes(J_l.T, J_l)
        g_v[legs] -= w_i * ca.mtimes(J_l.T, target)
    n_stance = ca.fmax(stance[0] + stance[1] + stance[2] + stance[3], 1.0)
    f_ref = ca.vertcat(*[(stance[i // 3] if i % 3 == 2 else 0.0) for i in range(12)])
    f_ref = f_ref * weight_n / n_stance
    H = ca.diagcat(H_v, k.w_reg_force * SX.eye(12))
    g = ca.vertcat(g_v, -k.w_reg_force * f_ref)

    # Constraints.
    fric = np.zeros((16, 12))
    for i in range(4):
        for j, (col, sign) in enumerate(((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0))):
            fric[4 * i + j, 3 * i + col] = sign
            fric[4 * i + j, 3 * i + 2] = -k.mu
    A = ca.vertcat(
        ca.horzcat(M, -J.T),
        ca.horzcat(J, SX(12, 12)),
        ca.horzcat(SX(16, 18), ca.DM(fric)),
    )
    pad = np.concatenate([np.zeros(6), tau_max])
    lba = ca.vertcat(-nle - pad, ca.if_else(on, slip, -ca.inf), -ca.inf * ca.DM.ones(16))
    uba = ca.vertcat(-nle + pad, ca.if_else(on, slip, ca.inf), ca.DM.zeros(16))
    fxy = k.mu * k.fz_max_n
    f_lo = ca.DM([-fxy, -fxy, k.fz_min_n] * 4)
    f_hi = ca.DM([fxy, fxy, k.fz_max_n] * 4)
    lbx = ca.vertcat(-ca.inf * ca.DM.ones(18), ca.if_else(on, f_lo, 0.0))
    ubx = ca.vertcat(ca.inf * ca.DM.ones(18), ca.if_else(on, f_hi, 0.0))
    errors = ca.vertcat(e_p, e_R)
    assemble = ca.Function(
        "id_qp_assemble",
        inputs,
        [H, g, A, lba, uba, lbx, ubx, errors, J, slip],
    )

    # Recovery: τ, and the returned point's violation of every constraint, row block by
    # row block (cheaper than forming A z).
    J = SX.sym("J", J.sparsity())
    slip = SX.sym("slip", 12)
    z = SX.sym("z", N_VAR)
    z_v, z_f = z[:18], z[18:]
    dyn = ca.mtimes(M, z_v) + nle - ca.mtimes(J.T, z_f)  # (18,): base residual, then τ
    tau = dyn[6:]
    slip_res = ca.if_else(on, ca.mtimes(J, z_v) - slip, 0.0)
    viol = (
        ca.sumsqr(dyn[:6])
        + ca.sumsqr(ca.fmax(ca.fabs(tau) - ca.DM(tau_max), 0.0))
        + ca.sumsqr(slip_res)
        + ca.sumsqr(ca.fmax(ca.mtimes(ca.DM(fric), z_f), 0.0))
        + ca.sumsqr(z_f - ca.fmin(ca.fmax(z_f, lbx[18:]), ubx[18:]))
    )
    recover = ca.Function("id_qp_recover", [M, nle, J, slip, stance, z], [tau, viol])

    opts = dict(SOLVER_OPTIONS[solver], error_on_fail=False)
    try:
        conic = ca.conic(
            "id_qp_conic",
            solver,
            {"h": H.sparsity(), "a": A.sparsity()},  # structural: no dense copies
            opts,
        )
    except RuntimeError as exc:
        raise SolverError(solver, str(exc).strip().splitlines()[-1]) from exc

    names = ["M", "nle", "q", "v", "stance", "ref", "foot_ref", "integral"]
    mx_in = [ca.MX.sym(n, s.sparsity()) for n, s in zip(names, inputs, strict=True)]
    Hm, gm, Am, lbam, ubam, lbxm, ubxm, errm, Jm, slipm = assemble(*mx_in)
    sol = conic(h=Hm, g=gm, a=Am, lba=lbam, uba=ubam, lbx=lbxm, ubx=ubxm)
    zm = sol["x"]
    taum, violm = recover(mx_in[0], mx_in[1], Jm, slipm, mx_in[4], zm)
    return ca.Function(
        "id_qp", mx_in, [taum, zm, violm, errm], names, ["tau", "z", "violation_sq", "errors"]
    )


class InverseDynamicsQP:
    """The PD + ID-QP above over preallocated inputs; :meth:`solve` fills :attr:`tau`.

    Per tick, fill (shapes in brackets; world frame unless said):

    * :meth:`set_dynamics`: M (18, 18) and h (18,) from pinocchio;
    * ``q`` (19,), ``v`` (18,): the state (the feet's kinematics are computed inside);
    * ``stance`` (4,): 1.0 for a stance foot (no slip, force allowed), 0.0 for swing;
    * ``ref`` (18,): trunk p*, ṗ*, p̈* (m, m/s, m/s²), roll-pitch-yaw*, their rates and
      accelerations (rad, rad/s, rad/s²);
    * ``foot_ref`` (4, 9): per foot p*, ṗ*, p̈* of its swing target (ignored in stance);
    * ``integral`` (6,): integral actions added to the trunk accelerations (m/s², rad/s²).

    Outputs after :meth:`solve`: ``tau`` (12,) (N·m), ``z`` (30,), ``violation_sq`` (1,),
    ``errors`` (6,) = trunk position error (m) and rotation error log(R* Rᵀ) (rad).

    Args:
        tau_max: (12,) torque limits (N·m).
        weight_n: the robot's weight (N), shared evenly by the force regularisation.
        geom: the leg geometry (from the pinocchio model).
        gains: task gains and weights.
        solver: a CasADi conic plugin among :data:`SOLVER_OPTIONS`.

    Raises:
        UnknownNameError: solver not among the supported plugins.
        SolverError: CasADi could not build the plugin.
    """

    def __init__(
        self,
        tau_max: np.ndarray,
        weight_n: float,
        geom: LegGeometry,
        gains: QPGains | None = None,
        solver: str = "daqp",
    ) -> None:
        if solver not in SOLVER_OPTIONS:
            raise UnknownNameError("QP solver", solver, SOLVER_OPTIONS)
        self.solver_name = solver
        self.gains = gains or QPGains()
        self.tau_max = np.asarray(tau_max, dtype=float).copy()
        fn = _build_function(solver, self.tau_max, self.gains, float(weight_n), geom)
        self._fn = CompiledFunction(fn)
        # M enters as its structural non-zeros (CasADi's order), gathered with one np.take.
        self._M_idx = _c_order_indices(mass_matrix_sparsity())
        ins, outs = self._fn.inputs, self._fn.outputs
        self.M_nz, self.nle = ins["M"], ins["nle"]
        self.q, self.v, self.stance = ins["q"], ins["v"], ins["stance"]
        self.ref, self.integral = ins["ref"], ins["integral"]
        self.foot_ref = ins["foot_ref"].reshape(4, 9)  # a view: writes go to the input
        self.tau, self.z = outs["tau"], outs["z"]
        self.violation_sq, self.errors = outs["violation_sq"], outs["errors"]

    def set_dynamics(self, M: np.ndarray, nle: np.ndarray) -> None:
        """Load M (18, 18) (symmetric, any memory order) and h (18,)."""
        np.take(M.reshape(-1, order="A"), self._M_idx, out=self.M_nz)
        np.copyto(self.nle, nle)

    def solve(self) -> bool:
        """Solve with the current inputs; True when the solution is finite and feasible
        (violation² <= FEASIBILITY_TOL_SQ). The check runs on the returned point, so a
        plugin that fails silently is caught the same way for every solver."""
        self._fn()
        return bool(self.violation_sq[0] <= FEASIBILITY_TOL_SQ)
