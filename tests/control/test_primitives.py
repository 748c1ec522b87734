"""The A1 primitives through mp_ompl's interface: Ξ, setpoints (both backends), sets."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from control.kinematics import feet_world
from control.model import default_robot
from control.primitives import PRIMITIVES, LandPrimitive, LiePrimitive, StandPrimitive
from control.primitives.lie import lie_height_m
from mp_ompl import CASADI, MotionPrimitive
from sim.initial_states import airborne_state, standing_state

XI = {
    "lie": np.empty(0),
    "stand": np.array([0.22, 0.1, -0.15, 0.1]),
    "walk": np.array([0.25, 0.2, -0.1, 0.3]),
    "land": np.empty(0),
}


def _x(state) -> np.ndarray:
    return np.concatenate([state.q, state.v])


@pytest.fixture(scope="module")
def primitives():
    return {name: cls() for name, cls in PRIMITIVES.items()}


def test_every_primitive_is_a_motion_primitive(primitives):
    for name, p in primitives.items():
        assert isinstance(p, MotionPrimitive)
        assert p.name == name and p.state_dim == 37
    assert default_robot().stand_args.names == ("h", "theta_x", "theta_y", "theta_z")
    assert default_robot().walk_args.names == ("h", "vx", "vy", "wz")


def _pose_ok_by_pinocchio(robot, h: float, rpy, feet_world_m: np.ndarray) -> bool:
    """Whether the trunk at (0, 0, h), attitude rpy, reaches the feet (4, 3) by pinocchio's
    account: the joints the analytic IK proposes must place the feet there under
    pinocchio's forward kinematics (1e-6 m), keep the URDF's limits with the 0.1 rad
    margin, and keep every thigh-joint-to-foot distance within 90% of thigh + calf."""
    from control.primitives.base import joints_for_feet
    from mp_ompl.ops import NUMPY

    joints = np.array(joints_for_feet(robot, (0.0, 0.0, h), rpy, feet_world_m, NUMPY), float)
    if not np.isfinite(joints).all():
        return False
    q = pin.neutral(robot.model)
    q[2] = h
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(*rpy)).coeffs()
    q[7:] = joints
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, q)
    geom = robot.geometry
    for i, fid in enumerate(robot.foot_frame_ids):
        if np.linalg.norm(data.oMf[int(fid)].translation - feet_world_m[i]) > 1e-6:
            return False  # the IK had to project the target: out of reach
        thigh = data.oMi[robot.model.getJointId(f"{robot.description.leg_names[i]}_thigh_joint")]
        reach = np.linalg.norm(feet_world_m[i] - thigh.translation)
        if reach > 0.9 * (geom.thigh_length_m + geom.calf_length_m) + 1e-9:
            return False
    lo = robot.model.lowerPositionLimit[7:] + 0.1
    hi = robot.model.upperPositionLimit[7:] - 0.1
    return bool(((joints >= lo - 1e-9) & (joints <= hi + 1e-9)).all())


def test_stand_height_bounds_are_the_kinematic_limits():
    """Ξ's h range checked by pinocchio (its FK, its URDF limits), not by the scan that
    made it: feasible at the bounds at every attitude corner, infeasible 5 mm beyond."""
    robot = default_robot()
    feet = np.zeros((4, 3))
    feet[:, :2] = robot.geometry.nominal_feet_base
    feet[:, 2] = robot.foot_radius_m
    box = robot.stand_args
    lo, hi = box.low[0], box.high[0]
    corners = [(r, p, y) for r in (-0.2, 0.2) for p in (-0.22, 0.22) for y in (-0.2, 0.2)]

    def ok(h):
        return all(_pose_ok_by_pinocchio(robot, h, c, feet) for c in corners)

    assert ok(lo) and ok(hi) and ok(0.5 * (lo + hi))
    assert not ok(lo - 0.005) and not ok(hi + 0.005)
    assert lo <= 0.20 and hi >= 0.30  # the range the tests command
    assert box.low[1:] == (-0.2, -0.22, -0.2)  # the attitude box the corners above use


def test_stand_setpoint_reaches_the_goal(primitives):
    p: StandPrimitive = primitives["stand"]
    x0 = _x(standing_state())
    xi = XI["stand"]
    np.testing.assert_allclose(p.setpoint(x0, xi, 0.0)[:19], x0[:19], atol=1e-9)
    x_end = p.setpoint(x0, xi, 10.0)
    robot = default_robot()
    R = pin.Quaternion(x_end[3:7]).toRotationMatrix()
    rpy = pin.rpy.matrixToRpy(R)
    np.testing.assert_allclose(rpy, xi[1:], atol=1e-9)  # the feet's heading is 0 here
    # the feet roll on the ground: each sphere's centre stays at its height and moves by
    # r (Δθ_y, -Δθ_x) for its lower leg's world rotation Δθ (pinocchio's frames); x* takes
    # two fixed-point steps (small-angle rotation), within 0.1 mm
    # of the 2-4 mm roll here
    data0, data = robot.create_data(), robot.create_data()
    pin.framesForwardKinematics(robot.model, data0, x0[:19])
    pin.framesForwardKinematics(robot.model, data, x_end[:19])
    feet0 = np.array(feet_world(x0, robot.geometry))
    for i, fid in enumerate(robot.foot_frame_ids):
        turn = data.oMf[int(fid)].rotation @ data0.oMf[int(fid)].rotation.T
        th = pin.log3(turn)
        rolled = feet0[i] + robot.foot_radius_m * np.array([th[1], -th[0], 0.0])
        np.testing.assert_allclose(data.oMf[int(fid)].translation, rolled, atol=1e-4)
        assert data.oMf[int(fid)].translation[2] == pytest.approx(feet0[i][2], abs=1e-9)
    # height above the ground under the feet, CoM over their centroid (within the constant
    # CoM offset's approximation, a few mm)
    ground = feet0[:, 2].mean() - default_robot().foot_radius_m
    assert x_end[2] - ground == pytest.approx(xi[0], abs=1e-12)
    com = pin.centerOfMass(robot.model, data, x_end[:19])
    assert np.linalg.norm(com[:2] - feet0[:, :2].mean(axis=0)) < 0.005
    np.testing.assert_allclose(x_end[19:], 0.0, atol=1e-9)


def test_lie_setpoint_ends_lying(primitives):
    p: LiePrimitive = primitives["lie"]
    x_end = p.setpoint(_x(standing_state()), XI["lie"], 10.0)
    assert x_end[2] == pytest.approx(lie_height_m(default_robot()))
    feet = np.array(feet_world(x_end, default_robot().geometry))
    assert feet[:, 2].min() - default_robot().foot_radius_m == pytest.approx(0.0, abs=1e-12)
    assert p.safe_set.contains(x_end, XI["lie"])


def test_land_setpoint_follows_the_flight(primitives):
    p: LandPrimitive = primitives["land"]
    x0 = _x(airborne_state(height_m=0.5, velocity_world_mps=(0.5, 0.0, 0.0)))
    x = p.setpoint(x0, XI["land"], 0.1)
    assert x[0] == pytest.approx(0.05) and x[2] == pytest.approx(0.5 - 0.5 * 9.81 * 0.01)
    x_end = p.setpoint(x0, XI["land"], 5.0)
    np.testing.assert_allclose(x_end[19:], 0.0, atol=1e-9)
    assert 0.2 < x_end[2] < 0.3


def test_safe_sets_separate_contact_states(primitives):
    standing = _x(standing_state())
    flying = _x(airborne_state(height_m=0.5))
    assert primitives["stand"].safe_set.contains(standing, XI["stand"])
    assert not primitives["stand"].safe_set.contains(flying, XI["stand"])
    assert primitives["lie"].safe_set.contains(standing, XI["lie"])
    assert not primitives["lie"].safe_set.contains(flying, XI["lie"])
    assert primitives["walk"].safe_set.contains(standing, XI["walk"])
    assert primitives["land"].safe_set.contains(flying, XI["land"])
    assert primitives["land"].safe_roa.contains(flying, XI["land"])
    # one foot lifted ~9 cm: still Lie-safe, no longer Stand-safe
    lifted = standing.copy()
    lifted[9] -= 0.5  # FL calf folded: the foot rises
    assert primitives["lie"].safe_set.contains(lifted, XI["lie"])
    assert not primitives["stand"].safe_set.contains(lifted, XI["stand"])
    # a joint beyond its limit leaves every C
    over = standing.copy()
    over[9] = -2.8
    for name, p in primitives.items():
        assert not p.safe_set.contains(over, XI[name]), name


@pytest.mark.parametrize("name", list(PRIMITIVES))
def test_casadi_setpoint_and_margins_equal_numpy(primitives, name):
    p = primitives[name]
    rng = np.random.default_rng(11)
    X = ca.SX.sym("x", 37)
    XI_ = ca.SX.sym("xi", p.args.dim)
    T = ca.SX.sym("t")
    sp = p.setpoint(X, XI_, T, CASADI)
    mg = p.safe_roa.margins(X, XI_, CASADI)
    fn = ca.Function("f", [X, XI_, T], [sp, mg, ca.jacobian(sp, ca.vertcat(XI_, T))])
    for start in (standing_state(), airborne_state(height_m=0.45)):
        x0 = _x(start)
        x0[19:] += rng.normal(scale=0.05, size=18)
        for t in (0.0, 0.3, 2.0):
            s, m, jac = fn(x0, XI[name], t)
            np.testing.assert_allclose(np.array(s).ravel(), p.setpoint(x0, XI[name], t), atol=1e-9)
            np.testing.assert_allclose(
                np.array(m).ravel(), p.safe_roa.margins(x0, XI[name]), atol=1e-9
            )
            assert np.isfinite(np.array(jac)).all()


def test_transfer_applies_only_inside_the_safe_roa(primitives):
    p = primitives["stand"]
    x0 = _x(standing_state())
    out = p.transfer(x0, XI["stand"], 0.0, 5.0)
    np.testing.assert_allclose(out, p.setpoint(x0, XI["stand"], 5.0))
    flying = _x(airborne_state(height_m=0.5))
    np.testing.assert_allclose(p.transfer(flying, XI["stand"], 0.0, 5.0), flying)


def test_a_data_file_fitted_after_a_dead_time_needs_a_primitive_with_one():
    """A file whose envelope starts after a dead time (Land's flight) would let a primitive
    without one claim convergence before the fitted envelope begins."""
    import dataclasses

    from mp_ompl.errors import OutOfRangeError
    from mp_ompl.identify import IdentifiedRoa

    land_file = LandPrimitive().identification
    land = LandPrimitive(identified=dataclasses.replace(land_file, dead_time=True))
    flying = _x(airborne_state(height_m=0.5))
    dead_s = land.dead_time_s(flying, XI["land"])
    assert dead_s > 0.2  # a 0.5 m drop: the envelope starts at touchdown
    assert land.dt_min(flying, XI["land"]) >= dead_s + land.convergence.dt_min_from_sq(0.0)
    stand_file = StandPrimitive().identification
    with pytest.raises(OutOfRangeError) as info:
        StandPrimitive(identified=dataclasses.replace(stand_file, dead_time=True))
    assert str(info.value) == (
        "stand data file dead_time=True not in False (the primitive has none)"
    )
    doc = stand_file.to_dict()
    doc.pop("dead_time")  # files made before the field: no dead time
    assert IdentifiedRoa.from_dict(doc).dead_time is False


def test_land_setpoint_is_the_same_after_x0_changes_in_place():
    """Land keeps the last x0's flight start; an x0 edited in place must not reuse it."""
    s = airborne_state(height_m=0.5, velocity_world_mps=(0.4, 0.0, 0.2))
    x0 = np.concatenate([s.q, s.v])
    land, fresh = LandPrimitive(), LandPrimitive()
    xi = np.zeros(0)
    land.setpoint(x0, xi, 0.3)
    x0[2] += 0.2  # higher: a later touchdown
    np.testing.assert_array_equal(land.setpoint(x0, xi, 0.3), fresh.setpoint(x0, xi, 0.3))
    assert land.dead_time_s(x0, xi) == fresh.dead_time_s(x0.copy(), xi) > 0.2
