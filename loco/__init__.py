"""The top layer: planner, controllers and simulator run together.

Everything that combines :mod:`mp_ompl` (planning), :mod:`control` (the robot's control
laws and primitives) and :mod:`sim` (the simulated robot) lives here, so those packages
never import one another: :mod:`loco.runner` runs one primitive closed loop in the
simulation (``mp-ompl run-primitive``).
"""
