"""A robot as a shipped planning problem: ``mp-ompl plan --problem a1 [--start S]
[--robot NAME]`` (the problem is named after the A1, its default robot).

The graph is :func:`control.graph.quadruped_graph` of the robot's bundle with its nominal Walk
command (the A1's: the paper's Walk(h = 0.25 m, vx = 0.2 m/s)); the start is a real
simulator state: ``lying`` (unactuated on the ground), ``standing``, ``airborne`` (0.5 m
up) or ``kicked`` (nominal Stand, 0.1 s after a 14 N·s lateral kick, simulated).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from control.graph import quadruped_graph
from control.primitives import PRIMITIVES
from mp_ompl.errors import UnknownNameError
from mp_ompl.problems.base import Problem

if TYPE_CHECKING:
    from loco.robots.bundle import RobotBundle

STARTS = ("lying", "standing", "airborne", "kicked")
#: The kicked start: Stand(h = 0.25) kicked sideways with this impulse (N·s) at 0.5 s, the
#: state 0.1 s later.
KICK_NS = 14.0


def a1_start(start: str, robot: RobotBundle | str | None = None) -> np.ndarray:
    """x0 (nx,) of a named start of ``robot`` (a bundle or its name; None: the A1).

    Raises:
        UnknownNameError: not one of :data:`STARTS`, or an unknown robot.
    """
    from loco.robots import resolve_bundle
    from sim import TrunkKick

    bundle = resolve_bundle(robot)
    if start not in STARTS:
        raise UnknownNameError("a1 start", start, STARTS)
    if start != "kicked":
        sim = bundle.make_sim("flat", 0, initial_state=start)
        return np.concatenate([sim.q, sim.v])
    kick = TrunkKick(impulse_ns=np.array([0.0, KICK_NS, 0.0]), start_s=0.5)
    sim = bundle.make_sim("flat", 0, initial_state="standing", disturbances=[kick])
    stand = PRIMITIVES["stand"](robot=bundle.robot(), identified=False)
    ctrl = stand.make_controller()
    ctrl.reset(np.concatenate([sim.q, sim.v]), bundle.commands.stand_xi, 0.0)
    while sim.time_s < 0.6 - 1e-9:
        sim.step(ctrl.compute(sim.q, sim.v, sim.foot_contacts, sim.time_s))
    return np.concatenate([sim.q, sim.v])


def a1_problem(start: str = "lying", robot: str | None = None) -> Problem:
    """The graph of ``robot`` (a robot bundle's name, found through its entry point; None:
    the A1) commanded to its nominal Walk from ``start`` (see the module text).

    Raises:
        UnknownNameError: an unknown start or robot.
    """
    from loco.robots import resolve_bundle

    bundle = resolve_bundle(robot)
    xi = bundle.commands.walk_xi
    who = "the A1" if bundle.name == "a1" else f"the {bundle.name}"
    return Problem(
        "a1",
        quadruped_graph("walk", xi, robot=bundle.robot()),
        a1_start(start, bundle),
        f"{who} from {start} to Walk(h={xi[0]:g}, vx={xi[1]:g})",
        2.0,
    )
