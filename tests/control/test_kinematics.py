"""Analytic kinematics (both backends) against pinocchio."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from control import kinematics as kin
from control.model import default_robot
from mp_ompl.ops import CASADI


@pytest.fixture(scope="module")
def robot():
    return default_robot()


def _random_q(robot, rng: np.random.Generator, thigh_max: float = np.pi - 0.1) -> np.ndarray:
    q = np.empty(19)
    q[0:3] = rng.uniform(-1.0, 1.0, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    hi = robot.q_max.copy()
    hi[1::3] = np.minimum(hi[1::3], thigh_max)
    q[7:] = rng.uniform(robot.q_min, hi)
    return q


def test_feet_world_match_pinocchio(robot):
    rng = np.random.default_rng(0)
    data = robot.create_data()
    for _ in range(200):
        q = _random_q(robot, rng, thigh_max=robot.q_max[1])
        pin.framesForwardKinematics(robot.model, data, q)
        feet = np.array(kin.feet_world(q, robot.geometry))
        for i, fid in enumerate(robot.foot_frame_ids):
            np.testing.assert_allclose(feet[i], data.oMf[int(fid)].translation, atol=1e-12)


def test_inverse_kinematics_inverts_forward(robot):
    """On the legs' working branch: the foot below the thigh joint in the leg's plane."""
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(400):
        q = _random_q(robot, rng)
        for leg in range(4):
            q_leg = q[7 + 3 * leg : 10 + 3 * leg]
            z_sagittal = -0.2 * np.cos(q_leg[1]) - 0.2 * np.cos(q_leg[1] + q_leg[2])
            if z_sagittal > -0.02:
                continue
            checked += 1
            foot = kin.leg_forward(leg, q_leg, robot.geometry)
            np.testing.assert_allclose(kin.leg_inverse(leg, foot, robot.geometry), q_leg, atol=1e-9)
    assert checked > 500


def test_rotations_match_pinocchio():
    rng = np.random.default_rng(2)
    for _ in range(100):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        R = pin.Quaternion(quat).toRotationMatrix()  # coefficients x, y, z, w
        np.testing.assert_allclose(kin.quat_to_matrix(*quat), R, atol=1e-12)
        rpy = kin.quat_to_rpy(*quat)
        np.testing.assert_allclose(rpy, pin.rpy.matrixToRpy(R), atol=1e-9)
        np.testing.assert_allclose(kin.rpy_to_matrix(*rpy), R, atol=1e-9)
        back = np.array(kin.rpy_to_quat(*rpy))
        assert min(np.abs(back - quat).max(), np.abs(back + quat).max()) < 1e-9


def test_body_rates_match_pinocchio_jacobian():
    rng = np.random.default_rng(3)
    for _ in range(50):
        rpy = rng.uniform(-1.0, 1.0, 3)
        rates = rng.normal(size=3)
        omega = kin.rpy_rates_to_body_omega(rpy, rates)
        expected = pin.rpy.computeRpyJacobian(rpy, pin.LOCAL) @ rates
        np.testing.assert_allclose(omega, expected, atol=1e-12)


def test_casadi_backend_equals_numpy(robot):
    rng = np.random.default_rng(4)
    x = ca.SX.sym("q", 19)
    expr = ca.vertcat(*[c for f in kin.feet_world(x, robot.geometry, CASADI) for c in f])
    ik = ca.vertcat(*kin.leg_inverse(2, [x[0], x[1], x[2]], robot.geometry, CASADI))
    fn = ca.Function("feet", [x], [expr, ik, ca.jacobian(expr, x)])
    for _ in range(20):
        q = _random_q(robot, rng)
        feet, ik_val, jac = fn(q)
        np.testing.assert_allclose(
            np.array(feet).ravel(), np.ravel(kin.feet_world(q, robot.geometry)), atol=1e-12
        )
        p = np.array([-0.2, 0.13, -0.25])
        assert np.isfinite(np.array(jac)).all()
        q_ik = np.array(fn(np.r_[p, np.zeros(16)])[1]).ravel()
        np.testing.assert_allclose(q_ik, kin.leg_inverse(2, p, robot.geometry), atol=1e-12)
        del ik_val
