"""The scenario interface: an arena, a start and disturbances, built from one seed."""

from __future__ import annotations

import abc
from typing import TYPE_CHECKING, ClassVar

from robots import A1, QuadrupedDescription

if TYPE_CHECKING:
    from sim.model import SimParams
    from sim.quadruped_sim import QuadrupedSim


class Scenario(abc.ABC):
    """A reproducible simulation setup, independent of the controller that runs in it."""

    #: Registry name (``"drop"``).
    name: ClassVar[str]
    #: One line for ``--help`` and listings.
    description: ClassVar[str]
    #: Run length when the CLI's ``--duration`` is not given, s.
    default_duration_s: ClassVar[float]

    @abc.abstractmethod
    def make_sim(
        self, seed: int, robot: QuadrupedDescription = A1, params: SimParams | None = None
    ) -> QuadrupedSim:
        """A reset simulator of ``robot`` (with the simulator parameters ``params``) for
        this scenario; every random draw comes from ``seed``."""

    def describe(self) -> dict[str, object]:
        """JSON-friendly summary."""
        return {"name": self.name}
