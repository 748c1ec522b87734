"""Controller contracts without the simulator: inputs checked, outputs finite and limited,
a QP failure falls back to the damping command and is counted."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from control.controllers.base import Controller
from control.controllers.land import LandController
from control.controllers.lie import LieController
from control.controllers.roll import RollController, rolls_over_left
from control.controllers.stand import StandController
from control.controllers.walk import WalkController
from control.model import Robot, default_robot
from control.qp import QPGains
from mp_ompl.errors import ArgumentOutOfRangeError, MalformedArrayError, NotReadyError

CONTROLLERS = {
    "lie": (LieController, ()),
    "stand": (StandController, (0.25, 0.0, 0.0, 0.0)),
    "walk": (WalkController, (0.25, 0.2, 0.0, 0.0)),
    "land": (LandController, ()),
    "roll": (RollController, ()),
}


def _standing_x() -> np.ndarray:
    q = pin.neutral(default_robot().model)
    q[2] = 0.2686
    q[7:] = default_robot().stand_joints()
    return np.concatenate([q, np.zeros(18)])


@pytest.mark.parametrize("name", CONTROLLERS)
def test_torques_finite_and_within_limits_on_perturbed_states(name):
    cls, xi = CONTROLLERS[name]
    ctrl: Controller = cls()
    rng = np.random.default_rng(7)
    x0 = _standing_x()
    ctrl.reset(x0, xi, 0.0)
    robot = default_robot()
    for k in range(50):
        x = x0.copy()
        x[7:19] += rng.normal(scale=0.1, size=12)
        x[19:] = rng.normal(scale=0.5, size=18)
        quat = x[3:7] + rng.normal(scale=0.05, size=4)
        x[3:7] = quat / np.linalg.norm(quat)
        contacts = rng.random(4) < 0.7
        tau = ctrl.compute(x[:19], x[19:], contacts, 0.001 * k)
        assert tau.shape == (12,)
        assert np.isfinite(tau).all()
        assert (np.abs(tau) <= robot.tau_max).all()
    assert ctrl.diagnostics.ticks == 50


def test_compute_before_reset_raises():
    with pytest.raises(NotReadyError, match="reset"):
        StandController().compute(np.zeros(19), np.zeros(18), np.ones(4, bool), 0.0)


def test_bad_state_raises_with_the_field():
    ctrl = LieController()
    with pytest.raises(MalformedArrayError, match=r"^x0\.shape=\(36,\) not in \(37,\)$"):
        ctrl.reset(np.zeros(36))
    x = _standing_x()
    x[20] = np.nan
    with pytest.raises(MalformedArrayError, match=r"^v\[1\]=nan not in finite values$"):
        ctrl.reset(x)
    x = _standing_x()
    x[6] = 0.5
    with pytest.raises(MalformedArrayError, match="quaternion norm"):
        ctrl.reset(x)
    ctrl.reset(_standing_x())
    q = _standing_x()[:19]
    q[0] = np.inf
    with pytest.raises(MalformedArrayError, match=r"^q\[0\]=inf not in finite values$"):
        ctrl.compute(q, np.zeros(18), np.ones(4, bool), 0.0)
    with pytest.raises(MalformedArrayError, match=r"^contacts\.shape=\(3,\) not in \(4,\) bool$"):
        ctrl.compute(_standing_x()[:19], np.zeros(18), [True, True, True], 0.0)
    # a list of flags is accepted
    tau = ctrl.compute(_standing_x()[:19], np.zeros(18), [1, 1, 1, 1], 0.0)
    assert tau.shape == (12,)


def test_arguments_outside_xi_raise_with_the_range():
    ctrl = StandController()
    lo, hi = default_robot().stand_args.low[0], default_robot().stand_args.high[0]
    with pytest.raises(
        ArgumentOutOfRangeError, match=rf"^stand\.h=0\.42 not in \[{lo:g}, {hi:g}\] m"
    ):
        ctrl.reset(_standing_x(), (0.42, 0.0, 0.0, 0.0))
    with pytest.raises(MalformedArrayError):
        ctrl.reset(_standing_x(), (0.25,))
    with pytest.raises(ArgumentOutOfRangeError, match=r"^walk\.vx=3 not in"):
        WalkController().reset(_standing_x(), (0.25, 3.0, 0.0, 0.0))


def test_qp_failure_sends_the_damping_fallback_and_is_counted():
    weak = Robot()
    weak.tau_max = np.full(12, 0.01)  # 0.01 N·m cannot press each foot with 60 N
    ctrl = StandController(QPGains(fz_min_n=60.0), robot=weak, fallback_damping_nms=2.0)
    x0 = _standing_x()
    ctrl.reset(x0, (0.25, 0.0, 0.0, 0.0))
    v = np.zeros(18)
    v[6:] = np.linspace(-1.0, 1.0, 12)
    tau = ctrl.compute(x0[:19], v, np.ones(4, bool), 0.001)
    np.testing.assert_allclose(tau, np.clip(-2.0 * v[6:], -0.01, 0.01))
    diag = ctrl.diagnostics
    assert diag.qp_failures == 1 and not diag.last_qp_ok


def _support_forces_n(robot: Robot, q: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Foot forces (4, 3) (world, N) that make τ a static equilibrium at q (v = 0, a = 0):
    the joint rows of g(q) = Sᵀτ + Jᵀf, solved for f (12 equations, 12 unknowns)."""
    data = robot.create_data()
    g = pin.computeGeneralizedGravity(robot.model, data, q)
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    J = np.vstack(
        [
            pin.getFrameJacobian(robot.model, data, int(f), pin.LOCAL_WORLD_ALIGNED)[:3]
            for f in robot.foot_frame_ids
        ]
    )  # (12, 18)
    f = np.linalg.solve(J[:, 6:].T, g[6:] - tau)
    return f.reshape(4, 3)


@pytest.mark.parametrize("name", ["lie", "stand", "walk"])
def test_standing_still_the_torques_carry_the_robots_weight(name):
    """Physics, not the code: at rest on four feet, the torques a stance controller sends
    must be those of feet pushing up with the robot's weight m·g (pinocchio's gravity
    terms, independent of the controllers). A zero-torque or wrong-sign law fails this:
    with τ = 0 the feet would carry only the legs' own weight."""
    cls, xi = CONTROLLERS[name]
    robot = default_robot()
    ctrl = cls()
    x0 = _standing_x()
    ctrl.reset(x0, xi, 0.0)
    tau = ctrl.compute(x0[:19], x0[19:], np.ones(4, bool), 0.0)
    f = _support_forces_n(robot, x0[:19], tau)
    weight_n = robot.mass_kg * 9.81
    assert f[:, 2].sum() == pytest.approx(weight_n, rel=0.15)
    if name == "walk":  # a trot: one diagonal pair (FL+RR or FR+RL) carries the weight
        pair = max(f[[0, 3], 2].sum(), f[[1, 2], 2].sum())
        assert pair > 0.85 * weight_n
    else:
        assert (f[:, 2] > 0.1 * weight_n / 4).all()  # every foot pushes (none pulls)
    zero = _support_forces_n(robot, x0[:19], np.zeros(12))
    assert zero[:, 2].sum() < 0.5 * weight_n  # the check can tell a limp robot


def _rolled_x(roll_rad: float) -> np.ndarray:
    x = _standing_x()
    x[3:7] = (np.sin(roll_rad / 2), 0.0, 0.0, np.cos(roll_rad / 2))  # about the trunk's x
    return x


def test_roll_goes_over_the_lower_side_with_mirrored_poses():
    robot = default_robot()
    assert rolls_over_left(_rolled_x(-2.0)[:19])  # left side down (its y axis points down)
    assert not rolls_over_left(_rolled_x(2.0)[:19])
    left, right = robot.roll_joints(True), robot.roll_joints(False)
    # over the right side: the left legs take the right legs' roles, hips mirrored
    for a, b in ((0, 1), (2, 3)):  # FL-FR, RL-RR in pinocchio's leg order
        np.testing.assert_array_equal(
            right[3 * a : 3 * a + 3], left[3 * b : 3 * b + 3] * (-1, 1, 1)
        )
    ctrl = RollController()
    ctrl.reset(_rolled_x(-2.0), (), 1.0)
    assert ctrl.over_left
    q_ref, dq_ref = ctrl.reference(1.0 + ctrl.push_s + 0.1)  # holding the roll pose
    np.testing.assert_allclose(q_ref, left)
    np.testing.assert_allclose(dq_ref, 0.0)
    q_ref, _ = ctrl.reference(ctrl.done_s + 1.0)  # folded, then held
    np.testing.assert_allclose(q_ref, robot.lie_joints())
    assert ctrl.done_s == pytest.approx(1.0 + ctrl.push_s + ctrl.params.hold_s + ctrl.fold_s)
