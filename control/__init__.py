"""Control laws of the Unitree A1's motion primitives (Lie, Stand, Walk, Land).

This package never imports OMPL: it builds on pinocchio, CasADi and the OMPL-free core
of :mod:`mp_ompl` (motion primitives and their sets).
"""

from control.errors import ControlError

__all__ = ["ControlError"]
