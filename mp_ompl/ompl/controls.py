"""The graph's OMPL control space: (primitive choice, ξ, t0, Δt) in one real vector.

OMPL 2.0.1's Python bindings have no DiscreteControlSpace, so the choice is encoded as a
real c[0] ∈ [0, K] (floor, K itself mapping to K-1). Primitives have different argument
boxes, so ξ is carried normalised: c[1 : 1+A] ∈ [0, 1]^A with A the largest argument
count, the first a_k entries used by primitive k. Then c[1+A] ∈ [0, 1] is t0 normalised
in the primitive's t0 range and c[2+A] is Δt in seconds.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from ompl import base as ob
from ompl import control as oc

from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.ompl.space import PrimitiveGraphStateSpace


class DecodedControl(NamedTuple):
    """A control as the transfer function reads it."""

    # The field name is the API; it shadows tuple.index(), which nothing here calls.
    index: int  # type: ignore[assignment]  # primitive index in the graph
    xi: np.ndarray  # (a,)
    t0_s: float
    dt_s: float


def max_duration_s(graph: MotionPrimitiveGraph) -> float:
    """An upper bound on useful Δt (s): Δt_min at the largest deviation and dead time the
    state bounds allow, plus the primitive's sampling extent, over all primitives."""
    low, high = np.asarray(graph.state_bounds.low), np.asarray(graph.state_bounds.high)
    span = high - low
    worst = 0.0
    for p in graph.primitives:
        d_sq = float(p.deviation_weights**2 @ span**2)
        dead = p.dead_time_bound_s(low, high)
        worst = max(worst, dead + p.convergence.dt_min_from_sq(d_sq) + p.dt_extra_max_s)
    return max(worst, 1e-3)


class PrimitiveControlSpace(oc.RealVectorControlSpace):
    """Real-vector control space of dimension 3 + A encoding (choice, ξ, t0, Δt)."""

    def __init__(self, space: PrimitiveGraphStateSpace) -> None:
        graph = space.graph
        self.graph = graph
        self.n_args = graph.max_args
        dim = 3 + self.n_args
        super().__init__(space, dim)
        self.dt_max_s = max_duration_s(graph)
        bounds = ob.RealVectorBounds(dim)
        bounds.setLow(0.0)
        bounds.setHigh(1.0)
        bounds.setHigh(0, float(len(graph.primitives)))
        bounds.setHigh(dim - 1, self.dt_max_s)
        self.setBounds(bounds)
        prims = graph.primitives
        self._lo = [p.args.low_array for p in prims]
        self._span = [p.args.high_array - p.args.low_array for p in prims]
        self._t0 = [p.t0_range_s for p in prims]

    def decode(self, control: oc.Control) -> DecodedControl:
        """(index, ξ, t0, Δt) of an OMPL control."""
        k_max = len(self._lo) - 1
        k = min(max(math.floor(control[0]), 0), k_max)
        a = self._lo[k].size
        u = np.array([control[1 + i] for i in range(a)])
        xi = self._lo[k] + np.clip(u, 0.0, 1.0) * self._span[k]
        t_lo, t_hi = self._t0[k]
        t0 = t_lo + min(max(control[1 + self.n_args], 0.0), 1.0) * (t_hi - t_lo)
        return DecodedControl(k, xi, t0, max(control[2 + self.n_args], 0.0))

    def encode(self, control: oc.Control, index: int, xi: np.ndarray, t0_s: float, dt_s: float):
        """Write (index, ξ, t0, Δt) into an OMPL control (the inverse of :meth:`decode`)."""
        control[0] = index + 0.5
        span = self._span[index]
        lo = self._lo[index]
        for i in range(self.n_args):
            if i < lo.size and span[i] > 0:
                control[1 + i] = float((xi[i] - lo[i]) / span[i])
            else:
                control[1 + i] = 0.0
        t_lo, t_hi = self._t0[index]
        control[1 + self.n_args] = (t0_s - t_lo) / (t_hi - t_lo) if t_hi > t_lo else 0.0
        control[2 + self.n_args] = float(dt_s)
