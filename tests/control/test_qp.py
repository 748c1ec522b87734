"""The ID-QP on the real problem: dynamics, contacts, friction, torque limits, failure."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from control.dynamics import WholeBodyTerms
from control.model import GRAVITY_MPS2, default_robot
from control.qp import FEASIBILITY_TOL_SQ, SOLVER_OPTIONS, InverseDynamicsQP, QPGains


def _standing():
    q = pin.neutral(default_robot().model)
    q[2] = 0.2686
    q[7:] = default_robot().stand_joints()
    return q, np.zeros(18)


def _load(qp: InverseDynamicsQP, terms: WholeBodyTerms, q, v, stance) -> None:
    terms.update(q, v)
    qp.set_dynamics(terms.mass_matrix, terms.nle)
    qp.q[:] = q
    qp.v[:] = v
    qp.stance[:] = stance
    qp.ref[0:3] = q[0:3]


@pytest.mark.parametrize("solver", ["daqp", "qpoases", "osqp"])
def test_standing_solution_satisfies_dynamics_and_constraints(solver):
    robot = default_robot()
    qp = InverseDynamicsQP(
        robot.tau_max, robot.mass_kg * GRAVITY_MPS2, robot.geometry, solver=solver
    )
    terms = WholeBodyTerms(robot)
    q, v = _standing()
    _load(qp, terms, q, v, np.ones(4))
    qp.ref[2] += 0.02  # ask to rise: a nonzero trunk acceleration
    assert qp.solve()
    vdot, f = qp.z[:18], qp.z[18:].reshape(4, 3)
    # the returned τ with the forces reproduces the accelerations through pinocchio
    tau_full = np.concatenate([np.zeros(6), qp.tau])
    lhs = terms.mass_matrix @ vdot + terms.nle
    rhs = tau_full + terms.J_feet.T @ f.ravel()
    np.testing.assert_allclose(lhs, rhs, atol=1e-5)
    # no slip on the stance feet, friction cones, torque limits
    np.testing.assert_allclose(terms.J_feet @ vdot + terms.drift_feet, 0.0, atol=1e-6)
    assert (np.abs(f[:, :2]) <= 0.6 * f[:, 2:3] + 1e-6).all()
    assert (np.abs(qp.tau) <= robot.tau_max + 1e-6).all()
    # rising: the feet push more than the weight
    assert f[:, 2].sum() > robot.mass_kg * GRAVITY_MPS2
    assert qp.violation_sq[0] <= FEASIBILITY_TOL_SQ


def test_swing_feet_carry_no_force():
    robot = default_robot()
    qp = InverseDynamicsQP(robot.tau_max, robot.mass_kg * GRAVITY_MPS2, robot.geometry)
    terms = WholeBodyTerms(robot)
    q, v = _standing()
    _load(qp, terms, q, v, np.array([1.0, 0.0, 0.0, 1.0]))
    qp.foot_ref[:, 0:3] = terms.foot_pos_world
    qp.foot_ref[1, 2] += 0.05
    assert qp.solve()
    f = qp.z[18:].reshape(4, 3)
    np.testing.assert_allclose(f[[1, 2]], 0.0, atol=1e-9)
    assert (f[[0, 3], 2] > 0).all()


def test_infeasible_problem_is_reported():
    """0.01 N·m motors cannot press each foot with 60 N: no feasible point exists."""
    robot = default_robot()
    weak = np.full(12, 0.01)
    gains = QPGains(fz_min_n=60.0)
    qp = InverseDynamicsQP(weak, robot.mass_kg * GRAVITY_MPS2, robot.geometry, gains=gains)
    terms = WholeBodyTerms(robot)
    q, v = _standing()
    _load(qp, terms, q, v, np.ones(4))
    assert not qp.solve()
    assert qp.violation_sq[0] > FEASIBILITY_TOL_SQ


def test_every_listed_solver_solves_the_standing_problem_to_the_same_answer():
    """Every solver in SOLVER_OPTIONS builds, solves a rising stance within the
    feasibility tolerance and agrees with daqp's solution (one convex QP, one optimum)."""
    robot = default_robot()
    terms = WholeBodyTerms(robot)
    q, v = _standing()
    answers = {}
    for solver in SOLVER_OPTIONS:
        qp = InverseDynamicsQP(
            robot.tau_max, robot.mass_kg * GRAVITY_MPS2, robot.geometry, solver=solver
        )
        _load(qp, terms, q, v, np.ones(4))
        qp.ref[2] += 0.02
        assert qp.solve(), solver
        assert qp.violation_sq[0] <= FEASIBILITY_TOL_SQ, solver
        answers[solver] = (qp.tau.copy(), qp.z[18:].copy())
    tau_ref, f_ref = answers["daqp"]
    for solver, (tau, f) in answers.items():
        np.testing.assert_allclose(tau, tau_ref, atol=1e-3, err_msg=solver)  # N·m
        np.testing.assert_allclose(f, f_ref, atol=1e-2, err_msg=solver)  # N
