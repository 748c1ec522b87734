"""The A1's motion primitives (Definition 1) over x = (q, v) (37,), OMPL-free."""

from control.model import Robot
from control.primitives.base import A1Primitive
from control.primitives.land import LandPrimitive
from control.primitives.lie import LiePrimitive
from control.primitives.stand import StandPrimitive
from control.primitives.walk import WalkPrimitive

#: Primitive classes by name, in the order the CLI lists them.
PRIMITIVES: dict[str, type[A1Primitive]] = {
    "lie": LiePrimitive,
    "stand": StandPrimitive,
    "walk": WalkPrimitive,
    "land": LandPrimitive,
}


def a1_primitives(ground_z_m: float = 0.0, robot: Robot | None = None) -> list[A1Primitive]:
    """One instance of each primitive for ``robot`` (the A1 by default) over flat ground at
    ``ground_z_m`` (m), with its identified S and convergence."""
    return [cls(ground_z_m, robot) for cls in PRIMITIVES.values()]


__all__ = [
    "PRIMITIVES",
    "A1Primitive",
    "LandPrimitive",
    "LiePrimitive",
    "StandPrimitive",
    "WalkPrimitive",
    "a1_primitives",
]
