"""Control laws of the Unitree A1's motion primitives (Lie, Stand, Walk, Land).

This package never imports OMPL: it builds on pinocchio, CasADi and the OMPL-free core
of :mod:`mp_ompl` (motion primitives and their sets). Importing it is cheap (the CLI
relies on that); the heavy parts live in its subpackages:

* :mod:`control.primitives` — the MotionPrimitive subclasses (Ξ, setpoint, C, S);
* :mod:`control.controllers` — the 1 kHz control laws;
* :mod:`control.runner` — one primitive closed loop in the simulation.
"""

from control.errors import ControlError

__all__ = ["ControlError"]
