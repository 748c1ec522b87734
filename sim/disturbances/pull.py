"""A force held on one leg (the paper's "leg pull": an operator grabs a rear leg)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mp_ompl.errors import OutOfRangeError
from robots import QuadrupedDescription
from sim.disturbances.base import Disturbance, ForceSchedule, check_vector, check_window

#: Largest force accepted, N (about 2.5 times the A1's weight).
MAX_FORCE_N = 350.0
#: A quadruped's leg names (front/rear, left/right); the simulator also checks the leg
#: against its robot's ``leg_names`` (:meth:`LegPull.check_robot`).
LEG_NAMES: tuple[str, ...] = ("FL", "FR", "RL", "RR")
#: Where on the leg the force may act.
SEGMENTS: tuple[str, ...] = ("foot", "calf")


@dataclass(frozen=True, eq=False)
class LegPull(Disturbance):
    """A constant force on one leg's foot (at the foot frame) or calf (at its centre of mass).

    Attributes:
        leg: one of :data:`LEG_NAMES` and of the simulated robot's ``leg_names``
            (``"RL"``: a rear leg, as in the paper).
        segment: ``"foot"`` or ``"calf"``.
        force_n: force (3,), world frame, N (norm at most 350).
        start_s: when the pull starts, s of sim time after reset.
        duration_s: how long it is held, s.

    Raises:
        OutOfRangeError: unknown leg or segment, bad force or timing.
    """

    leg: str = "RL"
    segment: str = "foot"
    force_n: np.ndarray = field(default_factory=lambda: np.array([-30.0, 0.0, 0.0]))
    start_s: float = 0.5
    duration_s: float = 1.0

    def __post_init__(self) -> None:
        if self.leg not in LEG_NAMES:
            raise OutOfRangeError("leg", self.leg, "{" + ", ".join(LEG_NAMES) + "}")
        if self.segment not in SEGMENTS:
            raise OutOfRangeError("segment", self.segment, "{" + ", ".join(SEGMENTS) + "}")
        check_window(self.start_s, self.duration_s)
        vector = check_vector("force_n", self.force_n, MAX_FORCE_N, "N")
        object.__setattr__(self, "force_n", vector)

    def schedule(self, timestep_s: float) -> ForceSchedule:
        first, end = self._step_window(timestep_s)
        body = f"{self.leg}_calf"  # the foot link is merged into the calf body
        site = f"{self.leg}_foot" if self.segment == "foot" else None  # the foot frame
        return ForceSchedule(first, end, body, site, self.force_n.copy())

    def check_robot(self, robot: QuadrupedDescription) -> None:
        if self.leg not in robot.leg_names:
            raise OutOfRangeError("leg", self.leg, "{" + ", ".join(robot.leg_names) + "}")

    def impulse_world_ns(self, timestep_s: float) -> np.ndarray:
        first, end = self._step_window(timestep_s)
        return self.force_n * ((end - first) * timestep_s)

    def describe(self) -> dict[str, object]:
        return {
            "type": "leg_pull",
            "leg": self.leg,
            "segment": self.segment,
            "force_n": self.force_n.tolist(),
            "start_s": self.start_s,
            "duration_s": self.duration_s,
        }
