"""Default projection (KPIECE1 and EST need one): chosen coordinates of x."""

from __future__ import annotations

from ompl import base as ob

from mp_ompl.ompl.space import PrimitiveGraphStateSpace


class StateProjection(ob.ProjectionEvaluator):
    """Projects a state on ``graph.projection_dims`` of x; cells are 1/20 of the bounds."""

    def __init__(self, space: PrimitiveGraphStateSpace) -> None:
        super().__init__(space)
        graph = space.graph
        self.dims = graph.projection_dims
        # setCellSizes(dim, size) can't grow the (empty) cell-size vector from Python;
        # bounds + inferCellSizes gives OMPL's 20 cells per axis instead.
        bounds = ob.RealVectorBounds(len(self.dims))
        for j, d in enumerate(self.dims):
            bounds.setLow(j, graph.state_bounds.low[d])
            bounds.setHigh(j, graph.state_bounds.high[d])
        self.setBounds(bounds)
        self.inferCellSizes()

    def getDimension(self) -> int:  # noqa: N802 (OMPL's name)
        return len(self.dims)

    def project(self, state: ob.State, projection) -> None:
        sub = state[1]
        for j, d in enumerate(self.dims):
            projection[j] = sub[d]
