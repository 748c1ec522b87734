"""ε and (M, α) from error traces: what the closed loop achieves, and its tightest envelope.

Why this envelope (Proposition 1). The planner asks one question of a primitive: how long
after t0 is the state within ε of x*? Proposition 1 answers Δt_min = (1/α) log(M d / ε)
from e(t) <= M d e^{-α(t - t0)}, where e(t) = ||W (x(t) - x*(x0, ξ, t))||. The bound is
only useful if d is known before the run, so d must be a function of (x0, ξ, t0). The
paper's d = e(t0) = ||W (x0 - x*(x0, ξ, t0))|| is 0 when the setpoint starts at x0 (a
stand-up that ramps from the current pose), and then the bound claims e(t) = 0 for all t,
which the robot never achieves: the error grows while the ramp leads and decays after.
We therefore fit the envelope to the whole trace, with

    d = sqrt(e(t0)² + d_floor²),   d_floor = ε,

so that e(t) <= M d e^{-α(t - t0)} wherever e(t) > ε, along every run. For a start on the
setpoint (e(t0) = 0) M carries the transient: Δt_min = (1/α) log(M) is the time to rise
and settle back within ε; for a large initial deviation d ≈ e(t0) and the bound is the
paper's. Wherever the envelope holds, e(t) <= ε for all t >= t0 + Δt_min: the envelope is
exactly the statement "converged" that identification checks on held-out runs. The planner
uses the smooth Δt_min = (1/2α) log(1 + (M d / ε)²) >= Prop. 1's (see
:class:`FlooredExponentialConvergence`).

Tightest: among lines log M - α τ above every point (τ, log(e/d)) with e > ε (and log M
>= 0, i.e. M >= 1), the one lowest at τ_c, the median over runs of the last time each
exceeded ε: the envelope is tightest where the typical run enters the ε-ball, which is
where Δt_min is read off. Equivalently, the tangent at τ_c of the upper concave hull of
the normalised traces; where the hull has a vertex at τ_c (a range of tangents), the
shallowest, whose M is smallest. With ``quantile`` < 1 the envelope
may miss the worst (1 - quantile) of the runs (their spikes then count as not converged).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.errors import OutOfRangeError, SolverError
from mp_ompl.ops import NUMPY, Ops, Scalar


@dataclass(frozen=True)
class FlooredExponentialConvergence(ExponentialConvergence):
    """Exponential convergence with d² = ||W (x0 - x*)||² + d_floor² (see module text).

    Attributes (besides ExponentialConvergence's):
        deviation_floor: d_floor >= 0 (state units); 0 gives back Proposition 1's d.
    """

    deviation_floor: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.deviation_floor) and self.deviation_floor >= 0.0):
            raise OutOfRangeError("convergence deviation_floor", self.deviation_floor, "[0, inf)")

    def dt_min_from_sq(self, dist_sq: Scalar, ops: Ops = NUMPY) -> Scalar:
        return super().dt_min_from_sq(dist_sq + self.deviation_floor**2, ops)

    def dt_min_from_sq_batch(self, dist_sq: np.ndarray) -> np.ndarray:
        return super().dt_min_from_sq_batch(dist_sq + self.deviation_floor**2)


def dt_min_s(
    d0: np.ndarray,
    m: float,
    alpha_per_s: float,
    epsilon: float,
    floor: float,
    dead_s: np.ndarray | float = 0.0,
) -> np.ndarray:
    """The smooth Δt_min (s) of each initial deviation d0 (r,) after its dead time (s),
    as the planner computes it."""
    d_sq = np.asarray(d0, dtype=float) ** 2 + floor**2
    return np.asarray(dead_s, dtype=float) + np.log1p((m / epsilon) ** 2 * d_sq) / (
        2.0 * alpha_per_s
    )


class Trace(NamedTuple):
    """One run's error trace: τ = t - t0 (m,) s, e(t) (m,), d0 = e(t0) (the initial
    deviation) and the primitive's dead time (s) for this start: the envelope starts then."""

    tau_s: np.ndarray
    err: np.ndarray
    d0: float
    dead_s: float = 0.0


def settled_errors(traces: Sequence[Trace], settle_fraction: float) -> np.ndarray:
    """Per run, sup e(t) over the last ``settle_fraction`` of its duration (r,)."""
    if not 0.0 < settle_fraction <= 1.0:
        raise OutOfRangeError("settle_fraction", settle_fraction, "(0, 1]")
    out = np.empty(len(traces))
    for i, tr in enumerate(traces):
        t_from = (1.0 - settle_fraction) * tr.tau_s[-1]
        out[i] = float(np.max(tr.err[tr.tau_s >= t_from]))
    return out


def _order_statistic(values: np.ndarray, quantile: float) -> float:
    return float(np.quantile(values, quantile, method="higher"))


def choose_epsilon(settled: np.ndarray, quantile: float) -> float:
    """The ``quantile`` order statistic (no interpolation) of settled errors (r,).

    Raises:
        OutOfRangeError: quantile outside (0, 1].
        SolverError: no value, or a result that is not positive and finite.
    """
    if not 0.0 < quantile <= 1.0:
        raise OutOfRangeError("epsilon_quantile", quantile, "(0, 1]")
    if settled.size == 0:
        raise SolverError("identify", "no safe run to measure the settled error on")
    eps = _order_statistic(settled, quantile)
    if not (math.isfinite(eps) and eps > 0.0):
        raise SolverError("identify", f"settled tracking error {eps} cannot serve as ε")
    return eps


def _upper_hull(tau: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of the upper concave hull of points sorted by τ (Andrew's monotone chain)."""
    hull: list[int] = []
    for j in range(tau.size):
        while len(hull) >= 2:
            a, b = hull[-2], hull[-1]
            # Drop b if it lies on or below the segment a -> j.
            if (tau[b] - tau[a]) * (y[j] - y[a]) - (y[b] - y[a]) * (tau[j] - tau[a]) >= 0.0:
                hull.pop()
            else:
                break
        hull.append(j)
    idx = np.array(hull, dtype=int)
    return tau[idx], y[idx]


class Envelope(NamedTuple):
    """The fitted (M, α), the time it is tightest at, and how many runs it was fitted on."""

    m: float
    alpha_per_s: float
    tau_c_s: float
    n_runs: int
    n_missed: int  # runs whose trace leaves the envelope (at most (1 - quantile) of them)


def fit_envelope(
    traces: Sequence[Trace], epsilon: float, floor: float, quantile: float = 1.0
) -> Envelope:
    """The tightest e(t) <= M sqrt(d0² + floor²) e^{-α (τ - dead)} over the points with
    e > ε and τ >= dead (each trace's dead time: before it the loop cannot act).

    Raises:
        OutOfRangeError: quantile outside (0, 1], ε not positive.
        SolverError: no trace exceeds ε (nothing to fit), or the traces do not decay.
    """
    if not 0.0 < quantile <= 1.0:
        raise OutOfRangeError("envelope_quantile", quantile, "(0, 1]")
    if not epsilon > 0.0:
        raise OutOfRangeError("epsilon", epsilon, "(0, inf)")
    hulls = []
    last = []
    for tr in traces:
        above = (tr.err > epsilon) & (tr.tau_s >= tr.dead_s)
        if not np.any(above):
            continue
        d = math.sqrt(tr.d0**2 + floor**2)
        tau, y = tr.tau_s[above] - tr.dead_s, np.log(tr.err[above] / d)
        hulls.append(_upper_hull(tau, y))
        last.append(float(tau[-1]))
    if not hulls:
        raise SolverError("identify", f"no error trace exceeds ε={epsilon:g}: nothing to fit")
    n_runs = len(traces)
    tau_c = float(np.median(last))
    if tau_c <= 0.0:
        tau_c = float(max(last)) or 1.0

    # The envelope may miss floor((1 - quantile) · runs) of the runs: the worst ones.
    n_skip = min(math.floor((1.0 - quantile) * n_runs + 1e-9), len(hulls) - 1)

    def log_m(alpha: float) -> float:
        need = np.sort([np.max(y + alpha * t) for t, y in hulls])
        return max(0.0, float(need[-1 - n_skip]))

    def cost(alpha: float) -> float:
        return log_m(alpha) - alpha * tau_c

    grid = np.geomspace(1e-3 / tau_c, 1e3 / tau_c, 241)
    costs = np.array([cost(a) for a in grid])
    k = int(np.flatnonzero(costs <= costs.min() + 1e-12)[0])  # the shallow end of a tie
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0  # golden section inside the bracketing grid cells
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    for _ in range(60):
        if cost(a) <= cost(b):
            hi, b = b, a
            a = hi - g * (hi - lo)
        else:
            lo, a = a, b
            b = lo + g * (hi - lo)
    alpha = 0.5 * (lo + hi)
    # The cost is piecewise linear in α: on a flat optimum take its shallow end.
    best, left = cost(alpha), grid[max(k - 1, 0)]
    for _ in range(60):
        mid = 0.5 * (left + alpha)
        if cost(mid) <= best + 1e-12:
            alpha = mid
        else:
            left = mid
    if k in (0, grid.size - 1) or not math.isfinite(cost(alpha)):
        raise SolverError(
            "identify", "error traces do not decay exponentially (no finite rate fits)"
        )
    lm = log_m(alpha)
    missed = sum(1 for t, y in hulls if np.max(y + alpha * t) > lm + 1e-12)
    return Envelope(math.exp(lm), float(alpha), tau_c, n_runs, missed)


class Convergence(NamedTuple):
    """ε and the envelope fitted at that ε."""

    epsilon: float
    envelope: Envelope


def fit_convergence(
    safe_traces: Sequence[Trace],
    epsilon_quantile: float,
    envelope_quantile: float,
    settle_fraction: float,
    epsilon_margin: float = 2.0,
) -> Convergence:
    """ε and (M, α) from the traces of safe runs (d_floor = ε).

    ε = ``epsilon_margin`` × the ``epsilon_quantile`` order statistic of sup e(t) over the
    last ``settle_fraction`` of each run (what the closed loop settles to; slow runs that
    have not settled by the end of their run lie above it and are not converged).

    Why a margin κ: the envelope has to cover every sample with e > ε, and e is signal plus
    noise. With noise below ε/κ, any sample above ε has a signal part >= (1 - 1/κ) ε,
    so noise lifts the normalised trace log(e/d) by at most log(κ/(κ - 1)) (log 2 for
    κ = 2) and the fitted rate stays near the signal's. Without it (κ = 1), a sample at
    the end of a transient can be almost all noise, and covering it costs either the rate
    or an arbitrarily large M. The margin also covers the sup of noise over the whole
    settled part of a run, which is longer than the tail window it was measured on.

    The envelope is fitted to the runs settled within ε; with ``envelope_quantile`` < 1 it
    may miss that share of them (then labelled not converged).

    Raises:
        SolverError / OutOfRangeError: see :func:`choose_epsilon` and :func:`fit_envelope`.
    """
    if not (math.isfinite(epsilon_margin) and epsilon_margin >= 1.0):
        raise OutOfRangeError("epsilon_margin", epsilon_margin, "[1, inf)")
    tail = settled_errors(safe_traces, settle_fraction)
    eps = epsilon_margin * choose_epsilon(tail, epsilon_quantile)
    settled = [tr for tr, s in zip(safe_traces, tail, strict=True) if s <= eps]
    return Convergence(eps, fit_envelope(settled, eps, eps, envelope_quantile))
