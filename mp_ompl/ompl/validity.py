"""State validity: finite and inside the graph's state bounds."""

from __future__ import annotations

import math

from ompl import base as ob

from mp_ompl.ompl.space import PrimitiveGraphStateSpace


class StateValidity:
    """``is_valid(state)``: every coordinate of x finite and within bounds.

    OMPL's own bounds check lets NaN through (every comparison with NaN is false), so the
    finiteness test is done here explicitly.
    """

    def __init__(self, space: PrimitiveGraphStateSpace) -> None:
        self.space = space
        self.low = space.graph.state_bounds.low
        self.high = space.graph.state_bounds.high
        self.n = space.graph.state_dim

    def __call__(self, state: ob.State) -> bool:
        sub = state[1]
        for i in range(self.n):
            v = sub[i]
            if not (math.isfinite(v) and self.low[i] <= v <= self.high[i]):
                return False
        return True
