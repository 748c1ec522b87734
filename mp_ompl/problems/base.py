"""A planning problem: a motion primitive graph and a start state."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from mp_ompl.graph import MotionPrimitiveGraph


class Problem(NamedTuple):
    """A shipped planning problem.

    Attributes:
        name: registry name.
        graph: the motion primitive graph, with its goal.
        start: x0 (n,).
        description: one line for ``--help`` and summaries.
    """

    name: str
    graph: MotionPrimitiveGraph
    start: np.ndarray
    description: str
