"""The goal region: states from which the commanded primitive's transfer applies."""

from __future__ import annotations

import math

from ompl import base as ob

from mp_ompl.ompl.space import PrimitiveGraphStateSpace


class PrimitiveGoal(ob.GoalRegion):
    """{s : x(s) ∈ S_d(ξ_d)}: F_d(x, ξ_d, t0_d, Δt_min) reaches x*_d from there.

    The distance is max(0, -margin of S_d), exactly 0 inside. OMPL tests
    ``distance < threshold`` (strictly), so the threshold is the smallest positive double:
    satisfied exactly when the margin is >= 0, as for our own planner. A path that ends in
    this region is completed with the goal transfer itself (see :func:`mp_ompl.ompl.plan`).
    """

    def __init__(self, si: ob.SpaceInformation, space: PrimitiveGraphStateSpace) -> None:
        super().__init__(si)
        self.space = space
        self.graph = space.graph
        self.setThreshold(math.ulp(0.0))

    def distanceGoal(self, state: ob.State) -> float:  # noqa: N802 (OMPL's name)
        mode, x, _ = self.space.read(state)
        producer = None if mode == self.space.start_mode else mode
        return self.graph.goal_distance(x, producer)
