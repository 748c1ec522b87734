"""Transfer functions as OMPL's state propagator."""

from __future__ import annotations

import numpy as np
from ompl import base as ob
from ompl import control as oc

from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.ompl.controls import PrimitiveControlSpace
from mp_ompl.ompl.space import PrimitiveGraphStateSpace


def apply_control(
    graph: MotionPrimitiveGraph,
    x: np.ndarray,
    producer: int | None,
    k: int,
    xi: np.ndarray,
    t0_s: float,
    dt_s: float,
) -> np.ndarray | None:
    """The state (n,) after primitive k's transfer from x, or None where it does not apply.

    ``producer``: the primitive whose prediction x is (None: a measured start), which
    picks the set x must lie in (:meth:`MotionPrimitiveGraph.entry_set`: barred first
    primitives, exit tubes). A transfer to a non-finite state does not apply. The
    propagator and the decoding of a solution path both use this, so a decoded path is
    the one the planner built.
    """
    entry = graph.entry_set(k, producer)
    nxt = graph.primitives[k].try_transfer(x, xi, t0_s, dt_s, entry)
    if nxt is None or not np.all(np.isfinite(nxt)):
        return None
    return nxt


class TransferPropagator:
    """``propagate(start, control, duration, result)`` applying F_k(x, ξ, t0, Δt).

    One control application is one transfer: the duration OMPL passes (steps × step
    size) is ignored. A transfer that does not apply leaves the state unchanged, mode
    included. OMPL may pass ``result`` as the same object as ``start``: everything is read
    before anything is written. A state the start's transfer predicted enters the next S
    robust to its primitive's exit tube (``MotionPrimitiveGraph.entry_set``).
    """

    def __init__(self, space: PrimitiveGraphStateSpace, controls: PrimitiveControlSpace):
        self.space = space
        self.controls = controls
        self.graph = space.graph
        self.calls = 0

    def __call__(
        self, start: ob.State, control: oc.Control, duration: float, result: ob.State
    ) -> None:
        self.calls += 1
        mode, x, elapsed = self.space.read(start)
        k, xi, t0, dt = self.controls.decode(control)
        # The mode is the primitive whose prediction x is (start_mode: a measured start).
        producer = None if mode == self.space.start_mode else mode
        nxt = apply_control(self.graph, x, producer, k, xi, t0, dt)
        if nxt is None:
            self.space.write(result, mode, x, elapsed)
        else:
            self.space.write(result, k, nxt, elapsed + dt)
