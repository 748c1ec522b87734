"""The interface between a controller and the simulation runner."""

from __future__ import annotations

import abc
from typing import TYPE_CHECKING, ClassVar

if TYPE_CHECKING:
    from sim.quadruped_sim import QuadrupedSim


class SimController(abc.ABC):
    """Something that drives an :class:`~sim.QuadrupedSim`, one physics step (1 ms) per call.

    :meth:`step` reads the simulator (``sim.q``, ``sim.v``, ``sim.foot_contacts``,
    ``sim.time_s``) and advances it exactly one step, with ``sim.step(tau_nm)`` or
    ``sim.step_passive()``. Controllers that run slower than 1 kHz hold their torque.
    """

    #: Registry name (``"passive"``).
    name: ClassVar[str]

    def reset(self, sim: QuadrupedSim) -> None:
        """Prepare for an episode starting at ``sim``'s current (reset) state."""
        del sim

    @abc.abstractmethod
    def step(self, sim: QuadrupedSim) -> None:
        """Advance ``sim`` by one physics step."""

    def describe(self) -> dict[str, object]:
        """JSON-friendly summary."""
        return {"name": self.name}
