"""The exponential envelope, ε and the floored Δt_min on traces with known answers."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mp_ompl import CASADI, ExponentialConvergence
from mp_ompl.errors import OutOfRangeError, SolverError
from mp_ompl.identify.envelope import (
    FlooredExponentialConvergence,
    Trace,
    choose_epsilon,
    dt_min_s,
    fit_convergence,
    fit_envelope,
    settled_errors,
)

TAU = np.linspace(0.0, 6.0, 601)  # (601,) s


def test_exact_exponentials_give_back_m_and_alpha():
    eps = 1e-3
    d0 = np.geomspace(0.01, 2.0, 30)
    traces = [Trace(TAU, 1.7 * np.sqrt(d**2 + eps**2) * np.exp(-2.5 * TAU), d) for d in d0]
    env = fit_envelope(traces, eps, eps)
    assert env.m == pytest.approx(1.7, rel=1e-6)
    assert env.alpha_per_s == pytest.approx(2.5, rel=1e-6)
    assert env.n_missed == 0 and env.n_runs == 30


def test_setpoint_starting_at_x0_gets_a_duration_that_holds():
    """e(t0) = 0 (x* starts at x0) but the error rises then decays: Δt_min must still bound
    the time after which e <= ε, which Proposition 1's d = e(t0) = 0 would not."""
    eps = 0.01
    peaks = np.linspace(0.05, 0.5, 12)
    traces = [Trace(TAU, a * (TAU * np.e) * np.exp(-TAU), 0.0) for a in peaks]  # peak a at 1 s
    env = fit_envelope(traces, eps, eps)
    dt = dt_min_s(np.zeros(len(traces)), env.m, env.alpha_per_s, eps, eps)
    for tr, d in zip(traces, dt, strict=True):
        assert np.all(tr.err[d <= TAU] <= eps)  # converged after the floored Δt_min
        assert d > TAU[np.flatnonzero(tr.err > eps)[-1]] - 1e-9
    # The paper's d = ||x0 - x*(t0)|| = 0 would promise convergence at once.
    plain = ExponentialConvergence(env.m, env.alpha_per_s, eps)
    assert plain.dt_min_from_sq(0.0) == 0.0
    assert env.m > 10.0  # the transient is carried by M


def test_floored_convergence_matches_dt_min_and_both_backends():
    conv = FlooredExponentialConvergence(m=2.0, alpha_per_s=3.0, epsilon=0.02, deviation_floor=0.02)
    assert conv.dt_min_from_sq(0.0) == pytest.approx(np.log1p(4.0) / 6.0)
    assert conv.dt_min_from_sq(0.09) == pytest.approx(
        dt_min_s(np.array([0.3]), 2.0, 3.0, 0.02, 0.02)[0]
    )
    x = ca.SX.sym("d2")
    f = ca.Function("f", [x], [conv.dt_min_from_sq(x, CASADI)])
    assert float(f(0.09)) == pytest.approx(conv.dt_min_from_sq(0.09))
    assert FlooredExponentialConvergence(2.0, 3.0, 0.02).dt_min_from_sq(0.09) == pytest.approx(
        ExponentialConvergence(2.0, 3.0, 0.02).dt_min_from_sq(0.09)
    )
    with pytest.raises(OutOfRangeError, match="deviation_floor=-1"):
        FlooredExponentialConvergence(deviation_floor=-1.0)


def test_epsilon_is_a_high_order_statistic_of_the_settled_error():
    rng = np.random.default_rng(4)
    levels = rng.uniform(0.01, 0.02, size=300)
    traces = [Trace(TAU, np.exp(-TAU) + lv, 1.0) for lv in levels]
    settled = settled_errors(traces, 0.25)  # sup over the last 1.5 s: e^-4.5 + level
    np.testing.assert_allclose(settled, np.exp(-4.5) + levels, rtol=1e-12)
    assert choose_epsilon(settled, 0.999) == pytest.approx(np.sort(settled)[-1])
    assert choose_epsilon(settled, 0.5) == pytest.approx(np.sort(settled)[150])
    conv = fit_convergence(traces, 0.999, 1.0, 0.25, epsilon_margin=2.0)
    assert conv.epsilon == pytest.approx(2.0 * np.sort(settled)[-1])
    with pytest.raises(OutOfRangeError, match="epsilon_quantile=0"):
        choose_epsilon(settled, 0.0)
    with pytest.raises(SolverError, match="no safe run"):
        choose_epsilon(np.array([]), 0.9)
    with pytest.raises(OutOfRangeError, match="settle_fraction=0"):
        settled_errors(traces, 0.0)


def test_no_decay_or_nothing_above_epsilon_is_an_error():
    growing = [Trace(TAU, 0.5 * np.exp(0.1 * TAU), 0.5)]
    with pytest.raises(SolverError, match="do not decay"):
        fit_envelope(growing, 0.1, 0.1)
    with pytest.raises(SolverError, match="no error trace exceeds"):
        fit_envelope(growing, 1.0, 1.0)


def test_envelope_quantile_lets_the_worst_runs_out():
    eps = 1e-3
    traces = [Trace(TAU, np.sqrt(1 + eps**2) * np.exp(-2.0 * TAU), 1.0) for _ in range(99)]
    traces.append(Trace(TAU, np.sqrt(1 + eps**2) * np.exp(-0.5 * TAU), 1.0))  # one slow run
    strict = fit_envelope(traces, eps, eps, 1.0)
    loose = fit_envelope(traces, eps, eps, 0.99)
    assert strict.alpha_per_s < 0.6 and strict.n_missed == 0
    assert loose.alpha_per_s == pytest.approx(2.0, rel=1e-6) and loose.n_missed == 1
