"""The SX foot terms (positions, Jacobians, velocities, drift) against pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from control.feet import foot_terms_function
from control.model import default_robot


def test_foot_terms_match_pinocchio():
    robot = default_robot()
    fn = foot_terms_function(robot.geometry)
    data = robot.create_data()
    rng = np.random.default_rng(5)
    lwa = pin.LOCAL_WORLD_ALIGNED
    for _ in range(100):
        q = pin.randomConfiguration(
            robot.model, np.r_[-np.ones(7), robot.q_min], np.r_[np.ones(7), robot.q_max]
        )
        v = rng.normal(size=18)
        pin.forwardKinematics(robot.model, data, q, v, np.zeros(18))
        pin.computeJointJacobians(robot.model, data, q)
        pin.updateFramePlacements(robot.model, data)
        pos, J, vel, drift = (np.array(o) for o in fn(q, v))
        for i, fid in enumerate(int(f) for f in robot.foot_frame_ids):
            rows = slice(3 * i, 3 * i + 3)
            np.testing.assert_allclose(pos[rows, 0], data.oMf[fid].translation, atol=1e-12)
            Jp = pin.getFrameJacobian(robot.model, data, fid, lwa)[:3]
            np.testing.assert_allclose(J[rows], Jp, atol=1e-12)
            np.testing.assert_allclose(vel[rows, 0], Jp @ v, atol=1e-12)
            acc = pin.getFrameClassicalAcceleration(robot.model, data, fid, lwa).linear
            np.testing.assert_allclose(drift[rows, 0], acc, atol=1e-10)
