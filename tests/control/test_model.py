"""The pinocchio model, its limits and the leg geometry read from it."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from control.model import default_robot
from robots import A1


def test_model_dimensions_and_joint_order():
    robot = default_robot()
    assert (robot.model.nq, robot.model.nv) == (A1.nq, A1.nv)
    assert tuple(robot.model.names[2:]) == A1.joint_names


def test_limits_from_urdf():
    robot = default_robot()
    np.testing.assert_allclose(robot.tau_max, 33.5)
    np.testing.assert_allclose(robot.dq_max, 21.0)
    np.testing.assert_allclose(robot.q_min[2::3], -2.69653369, atol=1e-8)
    assert 13.5 < robot.mass_kg < 14.0


def test_geometry_matches_urdf_offsets():
    g = default_robot().geometry
    assert g.thigh_length_m == 0.2 and g.calf_length_m == 0.2
    np.testing.assert_allclose(g.hips[:, 0], [0.1805, 0.1805, -0.1805, -0.1805])
    np.testing.assert_allclose(g.abduction_offsets_m, [0.0838, -0.0838, 0.0838, -0.0838])


def test_armature_enters_the_mass_matrix():
    robot = default_robot()
    data = robot.create_data()
    q = pin.neutral(robot.model)
    pin.crba(robot.model, data, q)
    with_armature = data.M.copy()
    bare = robot.model.copy()
    bare.armature[:] = 0.0
    bare_data = bare.createData()
    pin.crba(bare, bare_data, q)
    np.testing.assert_allclose(np.diag(with_armature - bare_data.M)[6:], A1.armature_kgm2)
