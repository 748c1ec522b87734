"""The passive drop: the robot released in the air above flat ground."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from robots import A1, QuadrupedDescription
from sim.initial_states import airborne_state
from sim.model import SimParams
from sim.quadruped_sim import QuadrupedSim
from sim.scenarios.base import Scenario


@dataclass(frozen=True)
class DropScenario(Scenario):
    """Flat ground, nominal stance, base ``height_m`` up, at rest; nothing else.

    Attributes:
        height_m: initial height of the base above the ground, m.
    """

    height_m: float = 0.5
    name: ClassVar[str] = "drop"
    description: ClassVar[str] = "robot released at rest with its base 0.5 m above flat ground"
    default_duration_s: ClassVar[float] = 2.0

    def make_sim(
        self, seed: int, robot: QuadrupedDescription = A1, params: SimParams | None = None
    ) -> QuadrupedSim:
        start = airborne_state(height_m=self.height_m, robot=robot)
        return QuadrupedSim("flat", seed, initial_state=start, robot=robot, params=params)

    def describe(self) -> dict[str, object]:
        return {"name": self.name, "height_m": self.height_m}
