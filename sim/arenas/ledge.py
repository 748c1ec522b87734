"""A raised platform with a drop-off: the paper's ~0.5 m ledge toss."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from mp_ompl.errors import OutOfRangeError
from sim.arenas.base import GROUND_FRICTION, Arena, add_ground
from sim.model import WORLD_CONAFFINITY, WORLD_CONTYPE


@dataclass(frozen=True)
class LedgeArena(Arena):
    """Floor at z = 0 and a box platform whose top is ``height_m`` high.

    The robot spawns on the platform (``spawn_height_m = height_m``); the platform spans
    x from ``-back_m`` to ``edge_x_m`` and y within ``±half_width_m``, so walking or being
    tossed towards +x goes over the edge.

    Attributes:
        height_m: top of the platform above the floor, m (0.5: the paper's "~0.5 m").
        edge_x_m: x of the drop-off edge, m (the spawn point is x = 0).
        back_m: platform extent behind the spawn point, m.
        half_width_m: platform half width along y, m.

    Raises:
        OutOfRangeError: a dimension outside its range.
    """

    height_m: float = 0.5
    edge_x_m: float = 0.5
    back_m: float = 1.5
    half_width_m: float = 1.0
    name: ClassVar[str] = "ledge"

    def __post_init__(self) -> None:
        if not 0.05 <= self.height_m <= 2.0:
            raise OutOfRangeError("height_m", self.height_m, "[0.05, 2] m")
        if not 0.3 <= self.edge_x_m <= 5.0:
            raise OutOfRangeError("edge_x_m", self.edge_x_m, "[0.3, 5] m")
        if not 0.3 <= self.back_m <= 5.0:
            raise OutOfRangeError("back_m", self.back_m, "[0.3, 5] m")
        if not 0.3 <= self.half_width_m <= 5.0:
            raise OutOfRangeError("half_width_m", self.half_width_m, "[0.3, 5] m")

    @property
    def spawn_height_m(self) -> float:
        return self.height_m

    def build(self, spec: mujoco.MjSpec, random_state: np.random.RandomState) -> None:
        del random_state
        add_ground(spec)
        half_x = 0.5 * (self.edge_x_m + self.back_m)
        spec.worldbody.add_geom(
            name="ledge",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[half_x, self.half_width_m, 0.5 * self.height_m],
            pos=[self.edge_x_m - half_x, 0.0, 0.5 * self.height_m],
            rgba=[0.55, 0.45, 0.35, 1.0],
            contype=WORLD_CONTYPE,
            conaffinity=WORLD_CONAFFINITY,
            friction=list(GROUND_FRICTION),
        )

    def describe(self) -> dict[str, object]:
        return {
            "name": self.name,
            "height_m": self.height_m,
            "edge_x_m": self.edge_x_m,
            "back_m": self.back_m,
            "half_width_m": self.half_width_m,
        }
