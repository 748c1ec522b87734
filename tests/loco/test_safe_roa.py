"""The safe-RoA estimates S are backed by the closed loop: seeded starts near S's boundary
(inside it) converge without leaving the safe set's contact and limit conditions."""

from __future__ import annotations

import numpy as np
import pytest

from control.kinematics import rpy_rows, world_velocity_rows
from control.primitives import PRIMITIVES
from loco.runner import run_primitive
from sim.initial_states import airborne_state, standing_state

pytestmark = pytest.mark.slow


def _unit(rng: np.random.Generator, n: int = 3, planar: bool = False) -> np.ndarray:
    u = rng.normal(size=n)
    if planar:
        u[2] = 0.0
    return u / np.linalg.norm(u)


def _kicked_standing(rng: np.random.Generator, speed: float, omega: float):
    st = standing_state()
    v = st.v.copy()
    v[0:3] = speed * _unit(rng, planar=True)
    v[3:6] = omega * _unit(rng)
    return st.q.copy(), v


def _rpy_max(q: np.ndarray) -> float:
    """Largest |roll| or |pitch| (rad) over the rows of q (n, 19)."""
    return float(np.abs(rpy_rows(q)[:, :2]).max())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_stand_converges_from_the_boundary_of_its_estimate(seed):
    rng = np.random.default_rng(seed)
    q, v = _kicked_standing(rng, speed=0.45, omega=1.35)  # S: 0.5 m/s, 1.5 rad/s
    x0 = np.concatenate([q, v])
    xi = np.array([0.25, 0.0, 0.0, 0.0])
    assert PRIMITIVES["stand"]().safe_roa.contains(x0, xi)
    r = run_primitive("stand", {"h": 0.25}, start=(q, v), duration_s=3.0, seed=seed)
    assert not r.fell and r.qp_failures == 0
    late = slice(2000, None)
    assert np.abs(r.log.q[late, 2] - 0.25).max() < 0.01
    assert _rpy_max(r.log.q[late]) < np.deg2rad(2.0)


@pytest.mark.parametrize("seed", [0, 1])
def test_walk_keeps_walking_from_the_boundary_of_its_estimate(seed):
    rng = np.random.default_rng(100 + seed)
    q, v = _kicked_standing(rng, speed=0.25, omega=0.9)  # S: 0.3 m/s off the command, 1 rad/s
    command = {"h": 0.25, "vx": 0.2, "vy": 0.0, "wz": 0.0}
    x0 = np.concatenate([q, v])
    # the velocity ball is centred on the command: shift the start's velocity onto it
    x0[19] += 0.2
    v[0] += 0.2
    assert PRIMITIVES["walk"]().safe_roa.contains(x0, np.array(list(command.values())))
    r = run_primitive("walk", command, start=(q, v), duration_s=4.0, seed=seed)
    assert not r.fell and r.qp_failures == 0
    half = r.log.t_s.size // 2
    fwd = (r.log.q[-1, 0] - r.log.q[half, 0]) / (r.log.t_s[-1] - r.log.t_s[half])
    assert abs(fwd - 0.2) < 0.04


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_land_stops_from_the_boundary_of_its_estimate(seed):
    rng = np.random.default_rng(200 + seed)
    tilt_axis = _unit(rng, planar=True)
    rpy = 0.25 * tilt_axis  # S: tilt <= 0.3 rad
    vel = 0.5 * _unit(rng, planar=True)
    omega = 0.8 * _unit(rng)  # S: 1 rad/s
    st = airborne_state(
        height_m=0.5, rpy_rad=rpy, velocity_world_mps=vel, angular_velocity_world_radps=omega
    )
    assert PRIMITIVES["land"]().safe_roa.contains(np.concatenate([st.q, st.v]), np.empty(0))
    r = run_primitive("land", start=(st.q, st.v), duration_s=2.5, seed=seed)
    assert not r.fell and r.max_abs_torque_nm <= r.torque_limit_nm
    assert r.stopped_after_touchdown_s is not None and r.stopped_after_touchdown_s < 1.5
    k = int(np.searchsorted(r.log.t_s, r.touchdown_s)) + 1500
    speed = np.linalg.norm(world_velocity_rows(r.log.q[k:], r.log.v[k:]), axis=1)
    assert speed.max() < 0.1


@pytest.mark.parametrize("seed", [0, 1])
def test_lie_reaches_its_pose_from_the_boundary_of_its_estimate(seed):
    rng = np.random.default_rng(300 + seed)
    q, v = _kicked_standing(rng, speed=0.9, omega=1.8)  # S: 1 m/s, 2 rad/s
    assert PRIMITIVES["lie"]().safe_roa.contains(np.concatenate([q, v]), np.empty(0))
    r = run_primitive("lie", start=(q, v), duration_s=2.5, seed=seed)
    assert r.max_abs_torque_nm <= r.torque_limit_nm
    assert np.abs(r.log.q[-1, 7:] - np.tile([0.0, 1.2, -2.6], 4)).max() < 0.05
    assert r.log.contacts[-1].any()
