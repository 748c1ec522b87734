"""Scenarios for ``mp-ompl sim`` (registry :data:`SCENARIOS`).

Entries are ``"module:callable"`` strings imported only when chosen; the callable takes
no arguments and returns a :class:`Scenario`. Later issues add the paper's experiments
(kick during stand, leg pull while walking, stones walk, ledge toss) one line each.
"""

from __future__ import annotations

from sim.registry import instantiate
from sim.scenarios.base import Scenario

SCENARIOS: dict[str, str] = {
    "drop": "sim.scenarios.drop:DropScenario",
}


def make_scenario(name: str) -> Scenario:
    """Instantiate the registered scenario ``name``.

    Raises:
        UnknownNameError: not a key of :data:`SCENARIOS` (lists the valid ones).
    """
    return instantiate("scenario", SCENARIOS, name)  # type: ignore[return-value]


__all__ = ["SCENARIOS", "Scenario", "make_scenario"]
