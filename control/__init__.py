"""Control laws of a quadruped's motion primitives (Lie, Stand, Walk, Land), for the A1.

This package never imports OMPL nor the simulator: it builds on pinocchio, CasADi, the
robot descriptions of :mod:`robots` and the OMPL-free core of :mod:`mp_ompl`. Everything
robot-specific is reached from one :class:`control.model.Robot`, passed down to the
primitives and controllers (the A1's by default). Subpackages:

* :mod:`control.primitives` — the MotionPrimitive subclasses (Ξ, setpoint, C, S);
* :mod:`control.controllers` — the 1 kHz control laws.
"""
