"""The 1 kHz control laws of the A1 primitives: ``reset(x0, xi, t0_s)``, then
``compute(q, v, contacts, t_s) -> tau (12,)``."""

from control.controllers.base import Controller, ControllerDiagnostics
from control.controllers.land import LandController
from control.controllers.lie import LieController
from control.controllers.roll import RollController
from control.controllers.stand import StandController
from control.controllers.walk import WalkController

__all__ = [
    "Controller",
    "ControllerDiagnostics",
    "LandController",
    "LieController",
    "RollController",
    "StandController",
    "WalkController",
]
