"""Robot descriptions: what a robot *is* (URDF, names, limits, geometry), as data.

The bottom layer beside :mod:`mp_ompl`'s core: :mod:`control` builds its pinocchio model
and :mod:`sim` its MuJoCo model from the same :class:`QuadrupedDescription`, so neither
needs the other. A second quadruped is a new description (plus the control parameters of
its bundle, :mod:`loco.robots`), not a copy of either package.
"""

from robots.a1 import A1
from robots.description import (
    JointLimits,
    QuadrupedDescription,
    describe_urdf,
    robot_description,
)
from robots.paths import robots_dir

__all__ = [
    "A1",
    "JointLimits",
    "QuadrupedDescription",
    "describe_urdf",
    "robot_description",
    "robots_dir",
]
