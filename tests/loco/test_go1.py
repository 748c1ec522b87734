"""The Go1's bundle: found by its entry point, its models built from its own URDF, and
its parameters differing from the A1's exactly where they were chosen for the Go1."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from control.model import A1_CONTROL
from loco.robots import robot_bundle, robot_names
from loco.robots.a1 import A1
from loco.robots.go1 import GO1, GO1_STAND_HEIGHT_M

#: The ControlParams fields the Go1 chooses itself; every other one is the A1's.
GO1_OWN_CONTROL_FIELDS = {"lie_leg_rad", "land"}


def test_the_go1_is_found_through_its_entry_point():
    assert "go1" in robot_names(), (
        "no 'mp_ompl.robots' entry point 'go1' installed: reinstall the distribution "
        "(pip install -e .) so that its metadata has pyproject.toml's entry points"
    )
    assert robot_bundle("go1") is GO1
    assert GO1.roa_data_dir.parts[-2:] == ("roa", "go1")


def test_the_go1_models_build_from_its_urdf_with_its_torque_limits():
    robot = GO1.robot()
    assert robot.description.urdf_relative == "go1_description/urdf/go1.urdf"
    # example-robot-data's go1.urdf: 23.7 N·m on hip and thigh, 35.55 N·m on the calf.
    np.testing.assert_allclose(robot.tau_max, np.tile([23.7, 23.7, 35.55], 4))
    assert abs(robot.mass_kg - A1.robot().mass_kg) > 0.3  # its own inertias, not the A1's
    assert robot.geometry.thigh_length_m == robot.geometry.calf_length_m == 0.213
    sim = GO1.make_sim()
    np.testing.assert_allclose(sim.torque_limit_nm, robot.tau_max)
    np.testing.assert_allclose(sim.model.body_mass.sum(), robot.mass_kg, atol=1e-6)


def test_the_go1_control_params_differ_from_the_a1s_where_chosen():
    differing = {
        f.name
        for f in fields(A1_CONTROL)
        if getattr(GO1.control, f.name) != getattr(A1_CONTROL, f.name)
    }
    assert differing == GO1_OWN_CONTROL_FIELDS
    robot = GO1.robot()
    # Lie's fold stays inside the Go1's calf range (which reaches further than the A1's).
    calf_min = robot.q_min[2]
    assert calf_min < A1.robot().q_min[2]
    assert calf_min + GO1.control.joint_margin_rad <= GO1.control.lie_leg_rad[2]
    assert GO1.control.lie_leg_rad[2] < A1_CONTROL.lie_leg_rad[2]  # folds further
    # Land comes to rest at about Stand's height; the legs reach it.
    legs_m = robot.geometry.thigh_length_m + robot.geometry.calf_length_m
    assert GO1.control.land.rest_depth_m < GO1.control.land.air_depth_m < legs_m
    assert abs(GO1.control.land.rest_depth_m - GO1_STAND_HEIGHT_M) < 0.02


def test_the_go1_commands_are_inside_its_argument_boxes():
    robot = GO1.robot()
    for box, xi in (
        (robot.stand_args, GO1.commands.stand_xi),
        (robot.walk_args, GO1.commands.walk_xi),
    ):
        assert all(lo <= v <= hi for lo, v, hi in zip(box.low, xi, box.high, strict=True))
    assert GO1.commands.stand_xi[0] > A1.commands.stand_xi[0]  # longer legs, taller stance
