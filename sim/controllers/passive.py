"""Zero motor torque: the unactuated robot, optionally with joint damping."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from sim.controllers.base import SimController

if TYPE_CHECKING:
    from sim.quadruped_sim import QuadrupedSim


@dataclass(frozen=True)
class PassiveController(SimController):
    """Every step is ``sim.step_passive()`` with ``damping_nms_per_rad`` joint damping.

    Attributes:
        damping_nms_per_rad: extra viscous joint damping, N·m·s/rad (0: motors off).
    """

    damping_nms_per_rad: float = 0.0
    name: ClassVar[str] = "passive"

    def reset(self, sim: QuadrupedSim) -> None:
        sim.passive_damping_nms_per_rad = self.damping_nms_per_rad

    def step(self, sim: QuadrupedSim) -> None:
        sim.step_passive()

    def describe(self) -> dict[str, object]:
        return {"name": self.name, "damping_nms_per_rad": self.damping_nms_per_rad}
