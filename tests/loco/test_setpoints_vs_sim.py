"""Each A1 primitive's setpoint x*(x0, ξ, t) against its own closed loop in the simulator.

Every run starts from a seeded state (standing with perturbed base velocities; airborne
tosses for Land), runs the controller (loco.runner, flat arena) and compares the logged
state with x*(x0, ξ, t) along the run (loco.setpoint_tracking): the weighted error
e(t) = ||W (x - x*)|| once settled, and the physical components in their units. The
negative controls run the same comparison against a deliberately wrong setpoint (Walk
with vy's sign flipped, Walk with the yaw frozen while wz ≠ 0, Stand 3 cm too high) and
assert that it rejects them.

Tolerances: about 1.5-2× what the closed loop achieves on these starts, and far below
what the wrong setpoints produce.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pytest

from control.primitives import PRIMITIVES
from control.primitives.base import QuadrupedPrimitive
from loco.runner import RunResult, run_primitive
from loco.setpoint_tracking import Setpoint, TrackingTrace, tracking_trace
from sim.initial_states import airborne_state, standing_state


class Tolerance(NamedTuple):
    """What "x* says what the closed loop does" means for one primitive.

    Attributes:
        settle_s: the weighted error is checked from this primitive time on (s).
        weighted: bound on e(t) = ||W (x - x*)|| for t >= settle_s.
        height_m, velocity_mps, yaw_rad, yaw_rate_radps, tilt_rad, joints_rad: bounds on
            |z - z*|, ||v - v*|| (world), |yaw - yaw*|, the yaw-rate error, the tilt error
            and the largest joint error, for t >= components_from_s (None: not checked).
        components_from_s: where the component checks start (s).
    """

    settle_s: float
    weighted: float
    height_m: float | None = None
    velocity_mps: float | None = None
    yaw_rad: float | None = None
    yaw_rate_radps: float | None = None
    tilt_rad: float | None = None
    joints_rad: float | None = None
    components_from_s: float = 0.0


def compare(trace: TrackingTrace, tol: Tolerance) -> dict[str, float]:
    """The checks the trace fails: name → the measured worst value (empty: it passes)."""
    failed = {}
    settled = trace.after(tol.settle_s)
    if settled.weighted.max() > tol.weighted:
        failed["weighted"] = float(settled.weighted.max())
    part = trace.after(tol.components_from_s)
    components = {
        "height_m": np.abs(part.height_m),
        "velocity_mps": np.linalg.norm(part.velocity_heading_mps, axis=1),
        "yaw_rad": np.abs(part.yaw_rad),
        "yaw_rate_radps": np.abs(part.yaw_rate_radps),
        "tilt_rad": part.tilt_rad,
        "joints_rad": part.joints_rad,
    }
    for name, values in components.items():
        bound = getattr(tol, name)
        if bound is not None and values.max() > bound:
            failed[name] = float(values.max())
    return failed


def _run(
    name: str, args: dict, start, duration_s: float, seed: int
) -> tuple[RunResult, QuadrupedPrimitive]:
    r = run_primitive(name, args, start=start, duration_s=duration_s, seed=seed)
    assert not r.fell and r.qp_failures == 0, (name, args, r.fall_time_s, r.qp_failures)
    return r, PRIMITIVES[name]()


def _trace(r: RunResult, p: QuadrupedPrimitive, setpoint: Setpoint | None = None) -> TrackingTrace:
    xi = p.args.from_mapping(r.args, p.name)
    return tracking_trace(p, xi, r.log.t_s, r.log.q, r.log.v, setpoint=setpoint, stride=10)


def _standing_start(seed: int, lin_mps: float = 0.08, ang_radps: float = 0.2):
    """Standing at rest plus seeded base velocities (base frame), as the runner takes it."""
    rng = np.random.default_rng(seed)
    s = standing_state()
    v = s.v.copy()
    v[0:3] += rng.normal(scale=lin_mps, size=3) * np.array([1.0, 1.0, 0.3])
    v[3:6] += rng.normal(scale=ang_radps, size=3)
    return s.q.copy(), v


def _airborne_start(seed: int):
    """A seeded toss: 0.4-0.55 m, up to 1 m/s horizontal, ±0.3 m/s vertical, tilt and spin."""
    rng = np.random.default_rng(seed)
    s = airborne_state(
        height_m=float(rng.uniform(0.4, 0.55)),
        velocity_world_mps=(*rng.uniform(-1.0, 1.0, 2), float(rng.uniform(-0.3, 0.3))),
        rpy_rad=(*rng.uniform(-0.1, 0.1, 2), float(rng.uniform(-np.pi, np.pi))),
        angular_velocity_world_radps=tuple(rng.uniform(-0.3, 0.3, 3)),
    )
    return s.q, s.v


# -- Stand ---------------------------------------------------------------------------------

STAND_TOL = Tolerance(
    settle_s=2.5,
    weighted=0.05,
    height_m=0.01,
    velocity_mps=0.06,
    yaw_rad=0.03,
    tilt_rad=0.02,
    joints_rad=0.05,
    components_from_s=0.3,
)
STAND_CASES = [
    ({"h": 0.30, "theta_y": 0.1}, 1),
    ({"h": 0.22, "theta_x": 0.12}, 2),
    ({"h": 0.26, "theta_z": 0.15}, 3),
]


@pytest.mark.parametrize(("args", "seed"), STAND_CASES)
def test_stand_setpoint_follows_the_closed_loop(args, seed):
    r, p = _run("stand", args, _standing_start(seed), 3.5, seed)
    assert compare(_trace(r, p), STAND_TOL) == {}


def test_stand_at_the_wrong_height_fails_the_comparison():
    r, p = _run("stand", STAND_CASES[0][0], _standing_start(1), 3.5, 1)

    def too_high(x0, xi, t):
        return p.setpoint(x0, xi + np.array([0.03, 0.0, 0.0, 0.0]), t)

    failed = compare(_trace(r, p, too_high), STAND_TOL)
    assert "weighted" in failed and "height_m" in failed, failed


# -- Walk ----------------------------------------------------------------------------------

WALK_TOL = Tolerance(
    settle_s=1.0,
    weighted=0.13,
    height_m=0.01,
    velocity_mps=0.15,
    yaw_rad=0.03,
    yaw_rate_radps=0.2,
    tilt_rad=0.03,
    components_from_s=1.0,
)
WALK_CASES = [
    ({"h": 0.25, "vx": 0.2}, 4),
    ({"h": 0.25, "vx": 0.3, "vy": 0.15, "wz": 0.4}, 5),
    ({"h": 0.27, "vx": -0.1, "vy": -0.15, "wz": -0.3}, 6),
]


@pytest.mark.parametrize(("args", "seed"), WALK_CASES)
def test_walk_setpoint_follows_the_closed_loop(args, seed):
    r, p = _run("walk", args, _standing_start(seed), 3.0, seed)
    assert compare(_trace(r, p), WALK_TOL) == {}


def test_wrong_walk_setpoints_fail_the_comparison():
    """Flipped vy and frozen yaw (the setpoint of wz = 0 while the robot turns)."""
    r, p = _run("walk", WALK_CASES[1][0], _standing_start(5), 3.0, 5)
    assert compare(_trace(r, p), WALK_TOL) == {}  # the right one passes on this very run

    def flipped_vy(x0, xi, t):
        return p.setpoint(x0, xi * np.array([1.0, 1.0, -1.0, 1.0]), t)

    def frozen_yaw(x0, xi, t):
        return p.setpoint(x0, xi * np.array([1.0, 1.0, 1.0, 0.0]), t)

    failed = compare(_trace(r, p, flipped_vy), WALK_TOL)
    assert "weighted" in failed and "velocity_mps" in failed, failed
    failed = compare(_trace(r, p, frozen_yaw), WALK_TOL)
    assert "weighted" in failed and "yaw_rad" in failed, failed


@pytest.mark.parametrize("swing_s", [0.04, 0.11])
def test_walk_setpoint_follows_a_restart_mid_trot(swing_s):
    """Walk restarted with a new ξ while a diagonal pair is in the air (a replan during a
    trot), early and late in that pair's swing. The trunk height and the touchdowns must
    come from the pair on the ground: taken from all four feet, the ground sits halfway up
    the swinging pair, the feet land late and the trot turns into a flying trot that
    bounces at ±0.3 m/s, well past the weighted-error bound."""
    from control.kinematics import feet_world
    from control.model import A1_CONTROL, default_robot
    from control.plans import diagonal_pair_heights

    lead, _ = _run(
        "walk",
        {"h": 0.25, "vx": 0.3},
        _standing_start(9),
        4 * A1_CONTROL.walk.period_s + swing_s,
        9,
    )
    q0, v0 = lead.log.q[-1].copy(), lead.log.v[-1].copy()
    pair0_z, pair1_z = diagonal_pair_heights(feet_world(q0, default_robot().geometry))
    assert pair0_z - pair1_z > 0.01  # FL, RR in the air
    r, p = _run("walk", WALK_CASES[1][0], (q0, v0), 3.0, 9)
    assert compare(_trace(r, p), WALK_TOL) == {}


# -- Lie -----------------------------------------------------------------------------------

LIE_TOL = Tolerance(
    settle_s=2.5,
    weighted=0.04,
    height_m=0.015,
    velocity_mps=0.1,
    yaw_rad=0.02,
    tilt_rad=0.03,
    joints_rad=0.05,
    components_from_s=0.3,
)


@pytest.mark.parametrize("seed", [7, 8])
def test_lie_setpoint_follows_the_closed_loop(seed):
    r, p = _run("lie", {}, _standing_start(seed), 3.0, seed)
    assert compare(_trace(r, p), LIE_TOL) == {}


# -- Land ----------------------------------------------------------------------------------

# Tossed, tilted, spinning landings: the feet touch down one by one and slip, so during
# the second after touchdown x* is a rough account (the height is still within 4 cm and
# the flight within 5 mm); at rest the legs are within ~0.08 rad of the rest posture.
LAND_TOL = Tolerance(
    settle_s=2.0,
    weighted=0.2,
    height_m=0.04,
    velocity_mps=0.8,
    tilt_rad=0.35,
)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_land_setpoint_follows_the_closed_loop(seed):
    q, v = _airborne_start(seed)
    r, p = _run("land", {}, (q, v), 2.5, seed)
    trace = _trace(r, p)
    assert compare(trace, LAND_TOL) == {}
    # touchdown where x* puts it: the flight is ballistic to within 5 mm
    td = r.touchdown_s - r.log.t_s[0]
    flight = trace.t_s < td
    assert np.abs(trace.height_m[flight]).max() < 0.005
    # Land's dead time (Δt_min counts it) is x*'s touchdown: never before the first
    # contact, and at most 30 ms after it (a tilted body lands on one foot first; a fall to
    # the trunk's own height would be about 0.1 s late).
    dead = p.dead_time_s(np.concatenate([q, v]), np.zeros(0))
    assert 0.0 <= dead - td <= 0.03, (dead, td)


# -- properties of x* that the comparison relies on ------------------------------------------


@pytest.mark.parametrize("name", list(PRIMITIVES))
def test_setpoint_quaternion_takes_x0s_sign(name):
    """q and -q are one attitude; x* must start on x0's side or e(t) would read ~2."""
    p = PRIMITIVES[name]()
    q, v = _standing_start(3) if name != "land" else _airborne_start(3)
    x0 = np.concatenate([q, v])
    flipped = x0.copy()
    flipped[3:7] *= -1.0
    xi = p.args.from_mapping({}, name)
    for t in (0.0, 0.7, 2.0):
        a, b = p.setpoint(x0, xi, t), p.setpoint(flipped, xi, t)
        np.testing.assert_allclose(b[3:7], -a[3:7], atol=1e-12)
        np.testing.assert_allclose(np.delete(b, range(3, 7)), np.delete(a, range(3, 7)), atol=1e-9)
    assert np.linalg.norm(p.setpoint(flipped, xi, 0.0)[3:7] - flipped[3:7]) < 0.1


def test_land_setpoint_gradient_is_finite_for_a_robot_at_rest():
    """Land from a robot resting on its feet (no drop, no speed): the touchdown time's
    square root sits at 0 there; its CasADi gradient must stay finite."""
    import casadi as ca

    from mp_ompl import CASADI

    p = PRIMITIVES["land"]()
    X, T = ca.SX.sym("x", 37), ca.SX.sym("t")
    sp = p.setpoint(X, ca.SX.sym("xi", 0), T, CASADI)
    jac = ca.Function("j", [X, T], [ca.jacobian(sp, ca.vertcat(X, T))])
    s = standing_state()
    x0 = np.concatenate([s.q, s.v])
    for t in (0.0, 0.1, 1.0):
        assert np.isfinite(np.array(jac(x0, t))).all()
