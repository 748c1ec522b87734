"""Exponential convergence of a primitive's closed loop and Proposition 1's Δt_min."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mp_ompl.errors import OutOfRangeError
from mp_ompl.ops import NUMPY, Ops, Scalar


@dataclass(frozen=True)
class ExponentialConvergence:
    """||φ_t(x0) - x*(t)|| <= M e^{-α t} ||x0 - x*(t0)|| on the region of attraction.

    Proposition 1 gives Δt_min = (1/α) log(M d / ε) with d = ||x0 - x*(x0, ξ, t0)||. We use
    the smooth upper bound Δt_min = (1/2α) log(1 + (M d / ε)²): it is >= max(0, log(M d/ε)/α)
    for every d, so every Δt it admits also satisfies Proposition 1, and it is
    differentiable everywhere (the NLP constrains Δt >= Δt_min).

    Attributes:
        m: overshoot constant M >= 1 (dimensionless).
        alpha_per_s: convergence rate α > 0 (1/s).
        epsilon: tolerated deviation ε > 0 (state units, "within sensing accuracy").
    """

    m: float = 1.0
    alpha_per_s: float = 1.0
    epsilon: float = 1e-2

    def __post_init__(self) -> None:
        if not (math.isfinite(self.m) and self.m >= 1.0):
            raise OutOfRangeError("convergence m", self.m, "[1, inf)")
        if not (math.isfinite(self.alpha_per_s) and self.alpha_per_s > 0.0):
            raise OutOfRangeError("convergence alpha_per_s", self.alpha_per_s, "(0, inf) 1/s")
        if not (math.isfinite(self.epsilon) and self.epsilon > 0.0):
            raise OutOfRangeError("convergence epsilon", self.epsilon, "(0, inf)")

    def dt_min_from_sq(self, dist_sq: Scalar, ops: Ops = NUMPY) -> Scalar:
        """Δt_min (s) from the squared initial deviation d² (either backend)."""
        ratio_sq = (self.m * self.m / (self.epsilon * self.epsilon)) * dist_sq
        if ops.symbolic:
            return ops.log(1.0 + ratio_sq) / (2.0 * self.alpha_per_s)
        return math.log1p(float(ratio_sq)) / (2.0 * self.alpha_per_s)

    def dt_min_from_sq_batch(self, dist_sq: np.ndarray) -> np.ndarray:
        """Δt_min (B,) (s) of B squared deviations d² (B,); equals :meth:`dt_min_from_sq`
        row by row (subclasses that change one change both)."""
        ratio_sq = (self.m * self.m / (self.epsilon * self.epsilon)) * dist_sq
        return np.log1p(ratio_sq) / (2.0 * self.alpha_per_s)
