"""The scenario interface: an arena, a start and disturbances, built from one seed."""

from __future__ import annotations

import abc
from typing import TYPE_CHECKING, ClassVar

if TYPE_CHECKING:
    from sim.a1_sim import A1Sim


class Scenario(abc.ABC):
    """A reproducible simulation setup, independent of the controller that runs in it."""

    #: Registry name (``"drop"``).
    name: ClassVar[str]
    #: One line for ``--help`` and listings.
    description: ClassVar[str]
    #: Run length when the CLI's ``--duration`` is not given, s.
    default_duration_s: ClassVar[float]

    @abc.abstractmethod
    def make_sim(self, seed: int) -> A1Sim:
        """A reset simulator for this scenario; every random draw comes from ``seed``."""

    def describe(self) -> dict[str, object]:
        """JSON-friendly summary."""
        return {"name": self.name}
