"""What a robot is and everything chosen for it, in one frozen object: a robot bundle.

A bundle combines the layers below ``loco`` that never import each other: the
description (:mod:`robots`), the control parameters (:class:`control.model.ControlParams`)
and the simulator parameters (:class:`sim.model.SimParams`), plus what ``loco`` itself
chooses per robot: the nominal commands, the identification fit policy and the samplers'
ranges. Commands build one bundle at the top (``--robot NAME``, :mod:`loco.robots.registry`)
and pass its parts down.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from mp_ompl.errors import UnknownNameError
from robots import QuadrupedDescription

if TYPE_CHECKING:
    from control.model import ControlParams, Robot
    from loco.roa.scenarios import SamplerRanges
    from mp_ompl.identify.estimate import FitConfig
    from sim.model import SimParams

#: ``fit(primitive, description, *, search, leg_fold, data_dir) -> FitConfig``: how a
#: primitive's safe RoA is fitted (:func:`loco.roa.a1_fit` is the A1's).
FitPolicy = Callable[..., "FitConfig"]


@dataclass(frozen=True)
class NominalCommands:
    """The commands a robot is given by default (experiments, campaigns, samplers).

    Attributes:
        stand_xi: Stand's ξ = (h m, θx, θy, θz rad).
        walk_xi: Walk's ξ = (h m, vx m/s, vy m/s, wz rad/s).
    """

    stand_xi: tuple[float, float, float, float]
    walk_xi: tuple[float, float, float, float]

    def xi(self, primitive: str) -> tuple[float, ...]:
        """The nominal ξ of ``primitive`` (``()`` for the primitives without arguments).

        Raises:
            UnknownNameError: not one of stand, walk, lie, land.
        """
        table = {"stand": self.stand_xi, "walk": self.walk_xi, "lie": (), "land": ()}
        if primitive not in table:
            raise UnknownNameError("primitive", primitive, table)
        return tuple(table[primitive])


@dataclass(frozen=True)
class RobotBundle:
    """One robot: its description and every parameter chosen for it.

    Attributes:
        name: registry name (``"a1"``; the entry-point name of ``mp_ompl.robots``).
        description: what the robot is (URDF, names, poses).
        control: control-side parameters: controller gains, depths and gait timing, the
            argument design bounds (Ξ), where the identified data files live.
        sim: simulator parameters (time step, joint damping, armature, friction).
        commands: the nominal commands.
        fit: the identification fit policy (:data:`FitPolicy`).
        samplers: the identification samplers' robot-specific ranges.
        identification_system: ``module:factory`` of the identification systems
            (``mp-ompl roa``); the factory takes ``robot=name``.
    """

    name: str
    description: QuadrupedDescription
    control: ControlParams
    sim: SimParams
    commands: NominalCommands
    fit: FitPolicy
    samplers: SamplerRanges
    identification_system: str = "loco.roa.system:a1_system"

    def robot(self) -> Robot:
        """The control-side robot (pinocchio model, limits, Ξ), built once per process."""
        from control.model import robot_for

        return robot_for(self.description, self.control)

    @property
    def roa_data_dir(self) -> Path:
        """Folder of the identified safe RoAs (``<primitive>.json``)."""
        from control.primitives.base import roa_data_dir

        return roa_data_dir(self.robot())

    def fit_config(self, primitive: str, search: str = "grow", leg_fold: bool = False):
        """The :class:`mp_ompl.identify.estimate.FitConfig` of ``primitive`` under
        :attr:`fit`.

        Raises:
            UnknownNameError: see the policy (unknown primitive or search).
        """
        return self.fit(
            primitive,
            self.description,
            search=search,
            leg_fold=leg_fold,
            data_dir=self.roa_data_dir,
        )

    def make_sim(self, arena: object = "flat", random_state: object = 0, **kwargs: object):
        """A :class:`sim.QuadrupedSim` of this robot with its simulator parameters; keyword
        arguments go to the simulator (``initial_state``, ``disturbances``...)."""
        from sim import QuadrupedSim

        return QuadrupedSim(arena, random_state, robot=self.description, params=self.sim, **kwargs)
