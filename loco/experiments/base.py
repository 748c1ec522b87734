"""What an experiment is: an arena, a start, a command, seeded disturbances, a duration."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from loco.executive import Command

if TYPE_CHECKING:
    from loco.robots.bundle import RobotBundle
    from sim.arenas import Arena

#: Final window over which "converged" is judged (s).
CONVERGED_WINDOW_S = 1.0
#: Least time the commanded primitive must have been active at the end (s).
MIN_ACTIVE_S = 1.0
#: Walk: |mean forward speed - vx| (m/s), |mean height - h| (m) and mean tilt (rad) over
#: the window. (Membership of the state in Walk's S is reported, not required: S is a set
#: of starting states, and walking states leave the current estimate.)
WALK_SPEED_TOL_MPS = 0.1
HEIGHT_TOL_M = 0.05
WALK_TILT_TOL_RAD = 0.15
#: Stand: mean |height - h| (m) and mean tilt (rad) over the window.
STAND_HEIGHT_TOL_M = 0.03
STAND_TILT_TOL_RAD = 0.1


@dataclass(frozen=True)
class Experiment:
    """A named closed-loop scenario.

    Attributes:
        name: registry name.
        arena: sim arena name, or an arena built for the experiment (an explicit layout).
        command: the commanded primitive for the whole run: a :class:`Command`, or a
            primitive's name, commanded at the robot's nominal ξ (:meth:`command_for`).
        duration_s: default length (s of sim time).
        start: ``(sim, np.random.Generator) -> InitialState`` on the sim's arena.
        disturbances: ``(np.random.Generator) -> tuple of sim disturbances``.
        description: the success criterion and what is reported (the module docstring).
    """

    name: str
    arena: str | Arena
    command: Command | str
    duration_s: float
    start: Callable[[object, np.random.Generator], object]
    disturbances: Callable[[np.random.Generator], tuple]
    description: str

    def command_for(self, bundle: RobotBundle) -> Command:
        """The command of a run of ``bundle``'s robot: :attr:`command`, or the robot's
        nominal command of the primitive it names.

        Raises:
            UnknownNameError: it names no primitive with a nominal command.
        """
        if isinstance(self.command, str):
            return Command(self.command, bundle.commands.xi(self.command))
        return Command(*self.command)


def no_disturbances(rng: np.random.Generator) -> tuple:
    del rng
    return ()
