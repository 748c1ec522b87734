"""Robot bundles: what a robot is and everything chosen for it, chosen with ``--robot``.

:class:`RobotBundle` (:mod:`loco.robots.bundle`) holds a robot's description, control and
simulator parameters, nominal commands, fit policy and sampler ranges;
:func:`robot_bundle` (:mod:`loco.robots.registry`) finds one by name among the
``mp_ompl.robots`` entry points; :mod:`loco.robots.a1` is the A1's.
"""

from loco.robots.bundle import NominalCommands, RobotBundle
from loco.robots.registry import (
    DEFAULT_ROBOT,
    ENTRY_POINT_GROUP,
    default_bundle,
    resolve_bundle,
    robot_bundle,
    robot_names,
)

__all__ = [
    "DEFAULT_ROBOT",
    "ENTRY_POINT_GROUP",
    "NominalCommands",
    "RobotBundle",
    "default_bundle",
    "resolve_bundle",
    "robot_bundle",
    "robot_names",
]
