"""Controllers the ``mp-ompl sim`` runner can drive the A1 with (registry :data:`CONTROLLERS`).

Entries are ``"module:callable"`` strings, imported only when chosen, so ``sim`` itself
never imports ``control`` or ``mp_ompl`` (nor, through them, OMPL). Later issues register
the motion primitives and the planner by adding one line each, e.g.
``"stand": "control.sim_adapters:StandController"``. The callable takes no arguments and
returns a :class:`SimController`.
"""

from __future__ import annotations

from sim.controllers.base import SimController
from sim.registry import instantiate

CONTROLLERS: dict[str, str] = {
    "passive": "sim.controllers.passive:PassiveController",
}


def make_controller(name: str) -> SimController:
    """Instantiate the registered controller ``name``.

    Raises:
        UnknownNameError: not a key of :data:`CONTROLLERS` (lists the valid ones).
    """
    return instantiate("controller", CONTROLLERS, name)  # type: ignore[return-value]


__all__ = ["CONTROLLERS", "SimController", "make_controller"]
