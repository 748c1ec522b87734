"""A reference system with a known basin and a known rate, for tests and examples.

Per axis i of x ∈ R²: ẋ_i = -a (x_i - c x_i³) with c ∈ {0, 1}, setpoint x* = 0.

* ``cubic=True`` (c = 1): the basin is the open box |x_i| < 1; from inside, the flow solves
  x_i(t) = x_i0 e^{-at} / sqrt(1 - x_i0² (1 - e^{-2at})), so ||x(t)|| <= ||x0|| e^{-at} /
  sqrt(1 - ρ²) on {|x_i| <= ρ}: rate α = a, overshoot M = 1/sqrt(1 - ρ²). From outside
  the box the state escapes to infinity in finite time; C = {|x_i| <= 1.5} makes that a
  safety failure, so the safe RoA is exactly the open unit box.
* ``cubic=False`` (c = 0): ||x(t)|| = ||x0|| e^{-at} exactly (M = 1, α = a); C is the box
  |x_i| <= 1, so the safe RoA is C itself.

With ``delay_s`` > 0 the state holds still for delay_s after t0 before the flow starts (a
loop that cannot act yet, as a flight before touchdown): the primitive declares it as its
dead time, and ||x(t)|| = ||x0|| e^{-a (t - t0 - delay_s)} after it (linear toy).

The rollout evaluates the exact flow on a time grid and adds Gaussian sensor noise of
standard deviation ``noise`` to each returned state (the identification sees a noisy
tracking error, as on a robot). Starts are uniform on [-span, span]².

With ``radius_feature`` the features are (x1, x2, |x|): a third one after the two that S
is fitted over, as a run may record for the next primitives' sets (the exit tube).
"""

from __future__ import annotations

import numpy as np

from mp_ompl.arguments import EMPTY
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.identify.features import CoordinateFeatures, FeatureMap, FunctionFeatures
from mp_ompl.identify.system import ClosedLoopRun, IdentificationSystem, StartSample
from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.primitive import MotionPrimitive
from mp_ompl.sets import Box, Everywhere

FACTORY = "mp_ompl.identify.toy:toy_system"


class ToyPrimitive(MotionPrimitive):
    """The toy's primitive: x* = 0, C = the box |x_i| <= c_half (S to be identified)."""

    def __init__(self, c_half: float, dead_s: float = 0.0) -> None:
        super().__init__(
            "toy",
            2,
            EMPTY,
            safe_set=Box((-c_half, -c_half), (c_half, c_half)),
            safe_roa=Everywhere(),
            convergence=ExponentialConvergence(),
        )
        self.dead_s = float(dead_s)

    def setpoint(self, x0: Vector, xi: Vector, t: float, ops: Ops = NUMPY) -> Vector:
        return ops.vector([0.0, 0.0]) if ops.symbolic else np.zeros(2)

    def dead_time_s(self, x0: Vector, xi: Vector, t0: float = 0.0, ops: Ops = NUMPY) -> float:
        return self.dead_s

    def dead_time_bound_s(self, low: np.ndarray, high: np.ndarray) -> float:
        return self.dead_s


def flow(x0: np.ndarray, tau_s: np.ndarray, rate_per_s: float, cubic: bool) -> np.ndarray:
    """The exact flow x(t0 + τ) (m, 2) from x0 (2,) at times τ (m,) s (inf after escape)."""
    decay = np.exp(-rate_per_s * tau_s)[:, None]  # (m, 1)
    if not cubic:
        return x0[None, :] * decay
    den = 1.0 - x0[None, :] ** 2 * (1.0 - decay**2)  # (m, 2); reaches 0 at escape
    with np.errstate(divide="ignore", invalid="ignore"):
        x = x0[None, :] * decay / np.sqrt(den)
    return np.where(den > 0.0, x, np.sign(x0)[None, :] * np.inf)


def toy_system(
    rate_per_s: float = 1.0,
    noise: float = 0.003,
    cubic: bool = True,
    span: float = 1.3,
    horizon_s: float = 8.0,
    dt_s: float = 0.04,
    delay_s: float = 0.0,
    radius_feature: bool = False,
) -> IdentificationSystem:
    """The toy as an :class:`IdentificationSystem` (the campaign's system factory)."""
    c_half = 1.5 if cubic else 1.0
    prim = ToyPrimitive(c_half, delay_s)
    tau = np.arange(0.0, horizon_s + 0.5 * dt_s, dt_s)  # (m,)
    flowing = np.maximum(tau - delay_s, 0.0)  # (m,) the time the flow has run

    def sample_start(rng: np.random.Generator) -> StartSample:
        return StartSample(rng.uniform(-span, span, size=2), np.empty(0), 0.0)

    def rollout(x0: np.ndarray, xi: np.ndarray, t0_s: float, rng: np.random.Generator):
        x = flow(x0, flowing, rate_per_s, cubic)
        x = x + noise * rng.standard_normal(x.shape)
        outside = np.flatnonzero(np.any(np.abs(x) > c_half, axis=1))
        if outside.size:  # the run stops where it leaves C (a robot would have fallen)
            end = int(outside[0]) + 1
            x = np.where(np.isfinite(x[:end]), x[:end], np.sign(x[:end]) * 10 * c_half)
            return ClosedLoopRun(t0_s + tau[:end], x, False, f"left C at {tau[end - 1]:.2f} s")
        return ClosedLoopRun(t0_s + tau, x, True, "")

    features: FeatureMap = CoordinateFeatures((0, 1), ("x1", "x2"))
    if radius_feature:
        features = FunctionFeatures(
            lambda x, xi, ops: ops.vector([x[0], x[1], ops.sumsqr(x[:2]) ** 0.5]),
            ("x1", "x2", "radius"),
            "toy.coords+radius",
            depends_on_args=False,
        )
    return IdentificationSystem(prim, sample_start, rollout, features)
