"""Where the Unitree A1's URDF lives, and the names every package agrees on.

The URDF comes from the installed ``example-robot-data`` distribution. Version 6 ships
no Python module: its files lie under ``cmeel.prefix/share/example-robot-data/robots``
inside site-packages, so we look there (and in every ``sys.path`` entry, for editable
and user installs) instead of hard-coding a path.
"""

from __future__ import annotations

import sys
import sysconfig
from functools import cache
from pathlib import Path

from control.errors import RobotDescriptionNotFoundError

#: Leg order of pinocchio's model built from the A1 URDF (alphabetical in the URDF).
LEG_NAMES: tuple[str, ...] = ("FL", "FR", "RL", "RR")
#: Actuated joints in pinocchio order: per leg hip (abduction), thigh, calf.
JOINT_NAMES: tuple[str, ...] = tuple(
    f"{leg}_{part}_joint" for leg in LEG_NAMES for part in ("hip", "thigh", "calf")
)
#: Foot frames (the URDF's fixed ``*_foot`` links), pinocchio leg order.
FOOT_FRAMES: tuple[str, ...] = tuple(f"{leg}_foot" for leg in LEG_NAMES)

_RELATIVE = Path("cmeel.prefix/share/example-robot-data/robots/a1_description/urdf/a1.urdf")


@cache
def a1_urdf_path() -> Path:
    """Absolute path of ``a1.urdf`` from example-robot-data.

    Raises:
        RobotDescriptionNotFoundError: example-robot-data is not installed where Python looks.
    """
    roots = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"], *sys.path]
    searched = []
    for root in dict.fromkeys(roots):
        if not root:
            continue
        candidate = Path(root) / _RELATIVE
        searched.append(str(candidate.parent.parent.parent))
        if candidate.is_file():
            return candidate.resolve()
    raise RobotDescriptionNotFoundError(searched)
