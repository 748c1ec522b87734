"""The passive drop: the A1 released in the air above flat ground."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from sim.a1_sim import A1Sim
from sim.initial_states import airborne_state
from sim.scenarios.base import Scenario


@dataclass(frozen=True)
class DropScenario(Scenario):
    """Flat ground, nominal stance, base ``height_m`` up, at rest; nothing else.

    Attributes:
        height_m: initial height of the base above the ground, m (0.5, as in issue 3).
    """

    height_m: float = 0.5
    name: ClassVar[str] = "drop"
    description: ClassVar[str] = "A1 released at rest with its base 0.5 m above flat ground"
    default_duration_s: ClassVar[float] = 2.0

    def make_sim(self, seed: int) -> A1Sim:
        return A1Sim("flat", seed, initial_state=airborne_state(height_m=self.height_m))

    def describe(self) -> dict[str, object]:
        return {"name": self.name, "height_m": self.height_m}
