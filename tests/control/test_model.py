"""The pinocchio model, its limits and the leg geometry read from it."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from control.description import JOINT_NAMES
from control.model import ARMATURE_KGM2, NQ, NV, a1_model


def test_model_dimensions_and_joint_order():
    robot = a1_model()
    assert (robot.model.nq, robot.model.nv) == (NQ, NV)
    assert tuple(robot.model.names[2:]) == JOINT_NAMES


def test_limits_from_urdf():
    robot = a1_model()
    np.testing.assert_allclose(robot.tau_max, 33.5)
    np.testing.assert_allclose(robot.dq_max, 21.0)
    np.testing.assert_allclose(robot.q_min[2::3], -2.69653369, atol=1e-8)
    assert 13.5 < robot.mass_kg < 14.0


def test_geometry_matches_urdf_offsets():
    g = a1_model().geometry
    assert g.thigh_length_m == 0.2 and g.calf_length_m == 0.2
    np.testing.assert_allclose(g.hips[:, 0], [0.1805, 0.1805, -0.1805, -0.1805])
    np.testing.assert_allclose(g.abduction_offsets_m, [0.0838, -0.0838, 0.0838, -0.0838])


def test_armature_enters_the_mass_matrix():
    robot = a1_model()
    data = robot.create_data()
    q = pin.neutral(robot.model)
    pin.crba(robot.model, data, q)
    with_armature = data.M.copy()
    bare = robot.model.copy()
    bare.armature[:] = 0.0
    bare_data = bare.createData()
    pin.crba(bare, bare_data, q)
    np.testing.assert_allclose(np.diag(with_armature - bare_data.M)[6:], ARMATURE_KGM2)
