"""The A1 as a shipped planning problem: ``mp-ompl plan --problem a1 [--start S]``.

The graph is :func:`control.graph.a1_graph` with the paper's command Walk(h = 0.25 m,
vx = 0.2 m/s); the start is a real simulator state: ``lying`` (unactuated on the ground),
``standing``, ``airborne`` (0.5 m up) or ``kicked`` (Stand(h = 0.25) 0.1 s after a 14 N·s
lateral kick, simulated).
"""

from __future__ import annotations

import numpy as np

from control.graph import a1_graph
from control.primitives import PRIMITIVES
from mp_ompl.errors import UnknownNameError
from mp_ompl.problems.base import Problem

STARTS = ("lying", "standing", "airborne", "kicked")
#: The kicked start: Stand(h = 0.25) kicked sideways with this impulse (N·s) at 0.5 s, the
#: state 0.1 s later.
KICK_NS = 14.0


def a1_start(start: str) -> np.ndarray:
    """x0 (37,) of a named start.

    Raises:
        UnknownNameError: not one of :data:`STARTS`.
    """
    from sim import A1Sim, TrunkKick

    if start not in STARTS:
        raise UnknownNameError("a1 start", start, STARTS)
    if start != "kicked":
        sim = A1Sim("flat", 0, initial_state=start)
        return np.concatenate([sim.q, sim.v])
    kick = TrunkKick(impulse_ns=np.array([0.0, KICK_NS, 0.0]), start_s=0.5)
    sim = A1Sim("flat", 0, initial_state="standing", disturbances=[kick])
    ctrl = PRIMITIVES["stand"](identified=False).make_controller()
    ctrl.reset(np.concatenate([sim.q, sim.v]), (0.25, 0.0, 0.0, 0.0), 0.0)
    while sim.time_s < 0.6 - 1e-9:
        sim.step(ctrl.compute(sim.q, sim.v, sim.foot_contacts, sim.time_s))
    return np.concatenate([sim.q, sim.v])


def a1_problem(start: str = "lying") -> Problem:
    """The A1 graph commanded to Walk(0.25, 0.2) from ``start`` (see the module text)."""
    return Problem(
        "a1",
        a1_graph("walk", {"h": 0.25, "vx": 0.2}),
        a1_start(start),
        f"the A1 from {start} to Walk(h=0.25, vx=0.2)",
        2.0,
    )
