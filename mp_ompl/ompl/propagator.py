"""Transfer functions as OMPL's state propagator."""

from __future__ import annotations

import numpy as np
from ompl import base as ob
from ompl import control as oc

from mp_ompl.ompl.controls import PrimitiveControlSpace
from mp_ompl.ompl.space import PrimitiveGraphStateSpace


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
        self.primitives = space.graph.primitives
        self.calls = 0

    def __call__(
        self, start: ob.State, control: oc.Control, duration: float, result: ob.State
    ) -> None:
        self.calls += 1
        mode, x, elapsed = self.space.read(start)
        k, xi, t0, dt = self.controls.decode(control)
        # The mode is the primitive whose prediction x is (start_mode: a measured start).
        producer = None if mode == self.space.start_mode else mode
        entry = self.graph.entry_set(k, producer)
        nxt = self.primitives[k].try_transfer(x, xi, t0, dt, entry)
        if nxt is None or not np.all(np.isfinite(nxt)):
            self.space.write(result, mode, x, elapsed)
        else:
            self.space.write(result, k, nxt, elapsed + dt)
