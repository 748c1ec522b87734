"""Differentiable transition costs J(x_a, x_b) of a motion primitive graph."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np

from mp_ompl.errors import OutOfRangeError
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector


class Cost(ABC):
    """J(x_a, x_b) >= 0, smooth in both states; either backend."""

    @abstractmethod
    def __call__(self, xa: Vector, xb: Vector, ops: Ops = NUMPY) -> Scalar:
        """Cost of moving from state x_a (n,) to state x_b (n,)."""


class WeightedDistanceCost(Cost):
    """J = sqrt(Σ w_i (x_b,i - x_a,i)² + δ²): a weighted Euclidean distance, smoothed.

    A distance (not its square), and the smoothing keeps the triangle inequality (it is
    the length of the vector (d, δ)): splitting a transfer into two never makes it
    cheaper, so bypassing a node lowers the cost, which is what pruning relies on. δ > 0
    makes J differentiable at x_a = x_b and acts as a fee of δ per transfer; J exceeds
    the distance by at most δ.

    Args:
        weights: (n,) non-negative weights.
        smoothing: δ > 0, in state units.
    """

    def __init__(self, weights: Sequence[float], smoothing: float = 1e-3) -> None:
        w = np.asarray(weights, dtype=float)
        if w.ndim != 1 or not np.all(np.isfinite(w)) or np.any(w < 0):
            raise OutOfRangeError("cost weights", weights, "a 1-D vector of numbers >= 0")
        if not (math.isfinite(smoothing) and smoothing > 0):
            raise OutOfRangeError("cost smoothing", smoothing, "(0, inf)")
        self.weights = w
        self.smoothing = float(smoothing)
        self._delta_sq = self.smoothing**2

    def __call__(self, xa: Vector, xb: Vector, ops: Ops = NUMPY) -> Scalar:
        d = xb - xa
        if ops.symbolic:
            return ops.sqrt(ops.dot(self.weights, d * d) + self._delta_sq)
        return math.sqrt(float(d.dot(self.weights * d)) + self._delta_sq)
