"""The A1's motion primitives (Definition 1) over x = (q, v) (37,), OMPL-free."""

from collections.abc import Mapping

from control.model import Robot
from control.primitives.base import QuadrupedPrimitive
from control.primitives.land import LandPrimitive
from control.primitives.lie import LiePrimitive
from control.primitives.stand import StandPrimitive
from control.primitives.walk import WalkPrimitive
from mp_ompl.errors import UnknownNameError
from mp_ompl.identify import IdentifiedRoa

#: Primitive classes by name, in the order the CLI lists them.
PRIMITIVES: dict[str, type[QuadrupedPrimitive]] = {
    "lie": LiePrimitive,
    "stand": StandPrimitive,
    "walk": WalkPrimitive,
    "land": LandPrimitive,
}


def quadruped_primitives(
    ground_z_m: float = 0.0,
    robot: Robot | None = None,
    identified: Mapping[str, IdentifiedRoa] | None = None,
) -> list[QuadrupedPrimitive]:
    """One instance of each primitive for ``robot`` (the A1 by default) over flat ground at
    ``ground_z_m`` (m), with its identified S and convergence: the installed data file's,
    or ``identified[name]`` for the primitives it names (a candidate estimate, a tube
    stripped or swapped) without installing anything.

    Raises:
        UnknownNameError: ``identified`` names a primitive not in :data:`PRIMITIVES`, or
            holds the data of another primitive than the name it is given under.
    """
    identified = dict(identified or {})
    for name, data in identified.items():
        if name not in PRIMITIVES:
            raise UnknownNameError("identified", name, PRIMITIVES)
        if data.primitive != name:
            raise UnknownNameError(f"identified[{name!r}].primitive", data.primitive, (name,))
    return [
        cls(ground_z_m, robot, identified=identified.get(name, True))
        for name, cls in PRIMITIVES.items()
    ]


__all__ = [
    "PRIMITIVES",
    "LandPrimitive",
    "LiePrimitive",
    "QuadrupedPrimitive",
    "StandPrimitive",
    "WalkPrimitive",
    "quadruped_primitives",
]
