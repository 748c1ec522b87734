"""The graph's OMPL state space: (active primitive, system state x, elapsed time τ)."""

from __future__ import annotations

import numpy as np
from ompl import base as ob

from mp_ompl.graph import MotionPrimitiveGraph

#: τ's upper bound (s); OMPL needs finite bounds and τ only grows along a path.
ELAPSED_MAX_S = 1.0e4


class PrimitiveGraphStateSpace(ob.CompoundStateSpace):
    """Compound space: [0] discrete mode in 0..K (K = "no primitive yet", the start),
    [1] the system state x (n,) with the graph's bounds, [2] the elapsed time τ (s).

    The distance weights favour x: the mode counts a little, τ almost nothing (OMPL needs
    positive weights), so tree planners grow by state proximity.

    Attributes:
        graph: the motion primitive graph this space encodes.
        start_mode: K, the mode of a start state.
    """

    def __init__(self, graph: MotionPrimitiveGraph) -> None:
        super().__init__()
        self.graph = graph
        n = graph.state_dim
        self.start_mode = len(graph.primitives)
        self.setName("MotionPrimitiveGraph")
        modes = ob.DiscreteStateSpace(0, self.start_mode)
        modes.setName("primitive")
        system = ob.RealVectorStateSpace(n)
        system.setName("x")
        bounds = ob.RealVectorBounds(n)
        for i in range(n):
            bounds.setLow(i, graph.state_bounds.low[i])
            bounds.setHigh(i, graph.state_bounds.high[i])
        system.setBounds(bounds)
        elapsed = ob.RealVectorStateSpace(1)
        elapsed.setName("elapsed_s")
        tb = ob.RealVectorBounds(1)
        tb.setLow(0.0)
        tb.setHigh(ELAPSED_MAX_S)
        elapsed.setBounds(tb)
        self.addSubspace(modes, 0.1)
        self.addSubspace(system, 1.0)
        self.addSubspace(elapsed, 1e-6)
        self._subspaces = (modes, system, elapsed)  # keep the Python wrappers alive
        self.lock()

    # Reading and writing go through the bound element accessors: copyToReals/copyFromReals
    # take a Python list by value, so they can't write back.
    def read(self, state: ob.State) -> tuple[int, np.ndarray, float]:
        """(mode, x (n,), τ) of an OMPL state."""
        sub = state[1]
        x = np.array([sub[i] for i in range(self.graph.state_dim)])
        return state[0].value, x, state[2][0]

    def write(self, state: ob.State, mode: int, x: np.ndarray, elapsed_s: float) -> None:
        """Set an OMPL state from (mode, x (n,), τ)."""
        state[0].value = int(mode)
        sub = state[1]
        for i in range(self.graph.state_dim):
            sub[i] = float(x[i])
        state[2][0] = float(elapsed_s)
