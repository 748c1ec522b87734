"""Node pruning (Section III-B): drop a node when the path without it is still feasible."""

from __future__ import annotations

import numpy as np

from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.refine.verify import VerifiedPath, verify_path


def prune_path(
    graph: MotionPrimitiveGraph, x0: np.ndarray, path: VerifiedPath
) -> tuple[VerifiedPath, int]:
    """Remove every node the path can do without; returns (path, nodes removed).

    Each node but the goal step is checked in turn, first to last: without it, the other
    steps keep their (ξ, t0, Δt) and are re-propagated through the transfer functions from
    the previous state. The node goes when that path is feasible and its cost is not
    higher (the paper removes on feasibility alone; with a setpoint that depends on its
    input state, bypassing a node can move every later state, so we also require the
    cost not to rise). After a removal the same position is checked again.
    """
    removed = 0
    i = 0
    while i < len(path.steps) - 1:
        candidate = verify_path(graph, x0, path.steps[:i] + path.steps[i + 1 :])
        if candidate is not None and candidate.cost <= path.cost:
            path = candidate
            removed += 1
        else:
            i += 1
    return path, removed
