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
        time_limit_s: planning time (s) our planner is given by default (the CLI's
            ``--time-limit`` when omitted); every seeded test run solves within it.
    """

    name: str
    graph: MotionPrimitiveGraph
    start: np.ndarray
    description: str
    time_limit_s: float = 0.5
