"""Transfer functions (Definition 2), Δt_min (Proposition 1) and composition."""

import math

import casadi as ca
import numpy as np
import pytest

from mp_ompl import CASADI, ExponentialConvergence, Step, path_cost, reaches_goal, rollout
from mp_ompl.errors import ArgumentOutOfRangeError, MalformedArrayError, OutOfRangeError
from mp_ompl.problems import load_problem

GRAPH = load_problem("chain").graph
START = load_problem("chain").start
SETTLE, RISE, MOVE, DOCK = (GRAPH.primitive(n) for n in ("settle", "rise", "move", "dock"))
RNG = np.random.default_rng(7)


def test_identity_outside_safe_roa():
    x0 = np.array([2.0, 2.0])  # outside settle's S (||x|| > 1.2)
    assert not SETTLE.safe_roa.contains(x0, np.empty(0))
    np.testing.assert_array_equal(SETTLE.transfer(x0, [], 0.0, 10.0), x0)


def test_setpoint_inside_safe_roa_after_dt_min():
    x0 = np.array([0.1, -0.1])
    xi = np.array([1.5])
    dt = RISE.dt_min(x0, xi) + 0.1
    np.testing.assert_allclose(RISE.transfer(x0, xi, 0.0, dt), [0.1, 1.5])


def test_dt_min_respected():
    x0 = np.array([0.0, 1.5])
    xi, t0 = np.array([0.5]), 0.8
    dt_min = MOVE.dt_min(x0, xi, t0)
    assert dt_min > 0.0
    np.testing.assert_array_equal(MOVE.transfer(x0, xi, t0, 0.999 * dt_min), x0)
    np.testing.assert_allclose(MOVE.transfer(x0, xi, t0, dt_min), [0.5 * (t0 + dt_min), 1.5])


@pytest.mark.parametrize("dist", [1e-4, 1e-2, 0.1, 1.0, 10.0])
def test_smooth_dt_min_bounds_proposition_1(dist):
    conv = ExponentialConvergence(m=2.0, alpha_per_s=3.0, epsilon=0.01)
    exact = max(0.0, math.log(conv.m * dist / conv.epsilon) / conv.alpha_per_s)
    smooth = conv.dt_min_from_sq(dist**2)
    assert exact <= smooth <= exact + math.log(2.0) / (2 * conv.alpha_per_s) + 1e-12
    # At Δt_min the bound M e^{-αΔt} d of Proposition 1 is below ε.
    assert conv.m * math.exp(-conv.alpha_per_s * smooth) * dist <= conv.epsilon * (1 + 1e-12)


def test_time_varying_setpoint_is_a_flow():
    # x*(x0, ξ, t + t0) = φ_t(x*(x0, ξ, t0)): move's setpoint advances at v.
    x0, xi = np.array([0.2, 1.4]), np.array([0.7])
    a = MOVE.setpoint(x0, xi, 1.0)
    b = MOVE.setpoint(x0, xi, 1.5)
    np.testing.assert_allclose(b - a, [0.35, 0.0])


def test_composition_equals_chained_transfers():
    steps = [
        Step("settle", (), 0.0, 2.0),
        Step("rise", (1.5,), 0.0, 2.0),
        Step("move", (1.0,), 0.5, 1.5),
        Step("dock", (2.0,), 0.0, 2.0),
    ]
    roll = rollout(GRAPH, START, steps)
    x = START
    for s, expected in zip(steps, roll.states[1:], strict=True):
        x = GRAPH.primitive(s.primitive).transfer(x, s.args, s.t0_s, s.dt_s)
        np.testing.assert_allclose(x, expected)
    assert roll.all_applied
    assert reaches_goal(GRAPH, START, steps)
    assert path_cost(GRAPH, roll.states) == pytest.approx(math.hypot(1, 0.5) + 1.5 + 2.0, abs=1e-3)


def test_composition_stops_at_a_transfer_that_does_not_apply():
    steps = [Step("rise", (1.5,), 0.0, 2.0), Step("settle", (), 0.0, 2.0)]
    roll = rollout(GRAPH, START, steps)
    np.testing.assert_array_equal(roll.applied, [False, True])
    np.testing.assert_allclose(roll.states[1], START)
    assert not reaches_goal(GRAPH, START, steps)


def test_transfer_rejects_bad_input():
    with pytest.raises(MalformedArrayError, match=r"^rise: x0\[1\]=nan not in finite values$"):
        RISE.transfer([0.0, float("nan")], [1.0], 0.0, 1.0)
    with pytest.raises(ArgumentOutOfRangeError, match=r"^rise.z=2.5 not in \[0, 2\] m$"):
        RISE.transfer([0.0, 0.0], [2.5], 0.0, 1.0)
    with pytest.raises(OutOfRangeError, match=r"^rise: dt_s=-1.0 not in \[0, inf\]$"):
        RISE.transfer([0.0, 0.0], [1.0], 0.0, -1.0)
    with pytest.raises(MalformedArrayError, match=r"^rise: x0\.shape=\(3,\) not in \(2,\)$"):
        RISE.transfer([0.0, 0.0, 0.0], [1.0], 0.0, 1.0)


@pytest.mark.parametrize("name", ["settle", "rise", "move", "dock"])
def test_numpy_and_casadi_setpoints_and_dt_min_agree(name):
    prim = GRAPH.primitive(name)
    x0 = ca.SX.sym("x0", 2)
    xi = ca.SX.sym("xi", prim.args.dim)
    t = ca.SX.sym("t")
    f = ca.Function(
        "f", [x0, xi, t], [prim.setpoint(x0, xi, t, CASADI), prim.dt_min(x0, xi, t, CASADI)]
    )
    jac = ca.Function(
        "j", [x0, xi, t], [ca.jacobian(prim.setpoint(x0, xi, t, CASADI), ca.vertcat(xi, t))]
    )
    for _ in range(10):
        x = RNG.uniform(-1, 2, 2)
        a = prim.args.denormalize(RNG.random(prim.args.dim))
        tt = float(RNG.uniform(0, 2))
        sp, dtm = f(x, a, tt)
        np.testing.assert_allclose(np.asarray(sp).ravel(), prim.setpoint(x, a, tt), atol=1e-12)
        assert float(dtm) == pytest.approx(prim.dt_min(x, a, tt), abs=1e-12)
        # The CasADi Jacobian matches finite differences of the NumPy setpoint.
        J = np.asarray(jac(x, a, tt))
        z = np.concatenate([a, [tt]])
        h = 1e-6
        for j in range(z.size):
            zp, zm = z.copy(), z.copy()
            zp[j] += h
            zm[j] -= h
            fd = (prim.setpoint(x, zp[:-1], zp[-1]) - prim.setpoint(x, zm[:-1], zm[-1])) / (2 * h)
            np.testing.assert_allclose(J[:, j], fd, atol=1e-6)


def test_goal_step_must_match_goal_arguments_and_initial_time():
    base = [Step("settle", (), 0.0, 2.0), Step("rise", (1.5,), 0.0, 2.0)]
    base.append(Step("move", (1.0,), 0.5, 1.5))
    assert reaches_goal(GRAPH, START, [*base, Step("dock", (2.0,), 0.0, 2.0)])
    assert not reaches_goal(GRAPH, START, [*base, Step("dock", (1.9,), 0.0, 2.0)])
    assert not reaches_goal(GRAPH, START, [*base, Step("dock", (2.0,), 0.3, 2.0)])
