"""Closed-loop behaviour of the four primitives in the simulation (issue 4's list).

One set of gains (the controllers' defaults) serves every command below: several heights,
a pitch, forward, lateral and turning walks, two drops.
"""

from __future__ import annotations

import numpy as np
import pytest

from control.kinematics import rpy_rows
from control.model import default_robot
from control.primitives.lie import lie_height_m
from loco.runner import RunResult, run_primitive

pytestmark = pytest.mark.slow

ATTITUDE_TOL_RAD = np.deg2rad(2.0)
HEIGHT_TOL_M = 0.01


def _final_state(result: RunResult) -> tuple[np.ndarray, np.ndarray]:
    return result.log.q[-1].copy(), result.log.v[-1].copy()


def _check_common(result: RunResult) -> None:
    """Every run: no fall, no QP failure, every torque within its limit."""
    assert not result.fell, f"fell at {result.fall_time_s} s"
    assert result.qp_failures == 0
    assert result.max_abs_torque_nm <= result.torque_limit_nm
    assert np.isfinite(result.log.tau_nm).all()


def _after(result: RunResult, t_s: float) -> slice:
    return slice(int(np.searchsorted(result.log.t_s, result.log.t_s[0] + t_s)), None)


def test_stand_holds_height_and_attitude_from_standing():
    r = run_primitive("stand", {"h": 0.25}, start="standing", duration_s=3.0)
    _check_common(r)
    late = _after(r, 2.0)
    assert np.abs(r.log.q[late, 2] - 0.25).max() < HEIGHT_TOL_M
    assert np.abs(rpy_rows(r.log.q[late])).max() < ATTITUDE_TOL_RAD


def test_stand_tracks_a_height_change_from_020_to_030():
    low = run_primitive("stand", {"h": 0.20}, start="standing", duration_s=2.5)
    _check_common(low)
    assert abs(low.log.q[-1, 2] - 0.20) < HEIGHT_TOL_M
    high = run_primitive("stand", {"h": 0.30}, start=_final_state(low), duration_s=2.5)
    _check_common(high)
    late = _after(high, 2.0)
    assert np.abs(high.log.q[late, 2] - 0.30).max() < HEIGHT_TOL_M
    assert np.abs(rpy_rows(high.log.q[late])).max() < ATTITUDE_TOL_RAD


def test_stand_tracks_a_pitch_of_02_rad():
    r = run_primitive("stand", {"h": 0.25, "theta_y": 0.2}, start="standing", duration_s=3.0)
    _check_common(r)
    late = _after(r, 2.0)
    rpy = rpy_rows(r.log.q[late])
    assert np.abs(rpy[:, 1] - 0.2).max() < ATTITUDE_TOL_RAD
    assert np.abs(rpy[:, [0, 2]]).max() < ATTITUDE_TOL_RAD
    assert np.abs(r.log.q[late, 2] - 0.25).max() < HEIGHT_TOL_M


def test_lie_from_standing_reaches_the_lying_pose_and_stand_gets_up_again():
    lie = run_primitive("lie", start="standing", duration_s=2.5)
    _check_common(lie)
    assert lie.tracking["joints"] < 0.03
    assert np.abs(lie.log.q[-1, 7:] - np.tile([0.0, 1.2, -2.6], 4)).max() < 0.03
    assert abs(lie.log.q[-1, 2] - lie_height_m(default_robot())) < HEIGHT_TOL_M
    assert lie.log.contacts[-1].all()
    stand = run_primitive("stand", {"h": 0.25}, start=_final_state(lie), duration_s=3.0)
    _check_common(stand)
    late = _after(stand, 2.0)
    assert np.abs(stand.log.q[late, 2] - 0.25).max() < HEIGHT_TOL_M
    assert np.abs(rpy_rows(stand.log.q[late])).max() < ATTITUDE_TOL_RAD


def test_stand_gets_up_from_the_unactuated_lying_start():
    r = run_primitive("stand", {"h": 0.25}, start="lying", duration_s=3.0)
    assert r.qp_failures == 0 and r.max_abs_torque_nm <= r.torque_limit_nm
    late = _after(r, 2.5)
    assert np.abs(r.log.q[late, 2] - 0.25).max() < HEIGHT_TOL_M
    assert np.abs(rpy_rows(r.log.q[late])).max() < ATTITUDE_TOL_RAD


def _mean_heading_velocity(r: RunResult) -> tuple[float, float, float]:
    """Mean forward, lateral (heading frame, m/s) and yaw rate (rad/s) over the run's
    second half, from the trunk's displacement."""
    half = r.log.t_s.size // 2
    q = r.log.q[half:]
    yaw = np.unwrap(rpy_rows(q)[:, 2])
    dt = r.log.t_s[-1] - r.log.t_s[half]
    d = np.diff(q[:, 0:2], axis=0)
    c, s = np.cos(yaw[:-1]), np.sin(yaw[:-1])
    fwd = (c * d[:, 0] + s * d[:, 1]).sum() / dt
    lat = (-s * d[:, 0] + c * d[:, 1]).sum() / dt
    return fwd, lat, (yaw[-1] - yaw[0]) / dt


@pytest.mark.parametrize(
    "command",
    [
        {"h": 0.25, "vx": 0.2, "vy": 0.0, "wz": 0.0},
        {"h": 0.25, "vx": 0.0, "vy": 0.15, "wz": 0.0},
        {"h": 0.25, "vx": 0.0, "vy": 0.0, "wz": 0.5},
    ],
    ids=["vx", "vy", "wz"],
)
def test_walk_follows_the_command_for_10_s(command):
    r = run_primitive("walk", command, start="standing", duration_s=10.0)
    _check_common(r)
    fwd, lat, yaw_rate = _mean_heading_velocity(r)
    for measured, key in ((fwd, "vx"), (lat, "vy"), (yaw_rate, "wz")):
        target = command[key]
        if target:
            assert abs(measured - target) <= 0.2 * abs(target), (key, measured)
        else:
            assert abs(measured) < 0.05, (key, measured)
    assert r.tracking["h"] < HEIGHT_TOL_M


@pytest.mark.parametrize("vx", [0.0, 0.5])
def test_land_from_05_m_touches_down_on_its_feet_and_stops(vx):
    from sim.initial_states import airborne_state

    start = airborne_state(height_m=0.5, velocity_world_mps=(vx, 0.0, 0.0))
    r = run_primitive("land", start=(start.q, start.v), duration_s=2.5)
    _check_common(r)  # no trunk, hip or thigh contact
    assert r.touchdown_s is not None
    k_td = int(np.searchsorted(r.log.t_s, r.touchdown_s))
    assert r.log.contacts[k_td:].any(axis=1).all()  # on its feet from touchdown on
    assert r.stopped_after_touchdown_s is not None
    assert r.stopped_after_touchdown_s < 1.5
    # and it stays stopped: speed below 0.1 m/s from 1.5 s after touchdown to the end
    from control.kinematics import world_velocity_rows

    later = slice(k_td + 1500, None)
    speed = np.linalg.norm(world_velocity_rows(r.log.q[later], r.log.v[later]), axis=1)
    assert speed.max() < 0.1


@pytest.mark.parametrize(
    "args",
    [
        {"h": 0.194, "theta_x": 0.2, "theta_y": 0.22, "theta_z": 0.2},
        {"h": 0.31, "theta_x": -0.2, "theta_y": -0.22, "theta_z": -0.2},
    ],
    ids=["low-corner", "high-corner"],
)
def test_stand_reaches_corners_of_its_argument_box(args):
    """Ξ's bounds come from the kinematics; the controller must reach them too."""
    r = run_primitive("stand", args, start="standing", duration_s=3.0)
    _check_common(r)
    assert r.tracking["h"] < HEIGHT_TOL_M
    for key in ("theta_x", "theta_y", "theta_z"):
        assert r.tracking[key] < ATTITUDE_TOL_RAD, key


@pytest.mark.parametrize(
    "command",
    [
        {"h": 0.204, "vx": -0.4, "vy": 0.25, "wz": 0.6},
        {"h": 0.329, "vx": 0.4, "vy": 0.0, "wz": 0.0},
    ],
    ids=["low-fast-turning", "high-fast"],
)
def test_walk_at_corners_of_its_argument_box(command):
    r = run_primitive("walk", command, start="standing", duration_s=6.0)
    _check_common(r)
    assert r.tracking["h"] < HEIGHT_TOL_M
    fwd, _, yaw_rate = _mean_heading_velocity(r)
    assert abs(fwd - command["vx"]) <= 0.2 * abs(command["vx"])
    if command["wz"]:
        assert abs(yaw_rate - command["wz"]) <= 0.2 * abs(command["wz"])
