"""The OMPL side of mp_ompl: a motion primitive graph as an OMPL control problem.

Importing this module sets OMPL's log level to warnings (override with the environment
variable ``MP_OMPL_OMPL_LOG`` = debug|info|warn|error|none, or :func:`set_log_level`) and
keeps nanobind's "leaked" reports at interpreter exit off the console.

Pitfalls of OMPL 2.0.1's Python bindings that this layer hides:
``ProblemDefinition.getStartState``/``getInputStates`` hand ownership of OMPL's states to
Python (use ``PlannerInputStates``); a Python Planner's ``clear()`` must call
``super().clear()``; ``getPlannerData`` must not be overridden from Python; bindings
never release the GIL (parallel planning needs processes); ``PlannerStatus`` is truthy
for approximate solutions; the bounds check lets NaN through.
"""

from mp_ompl.ompl._runtime import seed_ompl, set_log_level
from mp_ompl.ompl.controls import PrimitiveControlSpace
from mp_ompl.ompl.goal import PrimitiveGoal
from mp_ompl.ompl.planner import FeasiblePathSearch
from mp_ompl.ompl.projection import StateProjection
from mp_ompl.ompl.propagator import TransferPropagator
from mp_ompl.ompl.setup import PLANNERS, PlanningSetup, PlanResult, plan
from mp_ompl.ompl.space import PrimitiveGraphStateSpace

__all__ = [
    "PLANNERS",
    "FeasiblePathSearch",
    "PlanResult",
    "PlanningSetup",
    "PrimitiveControlSpace",
    "PrimitiveGoal",
    "PrimitiveGraphStateSpace",
    "StateProjection",
    "TransferPropagator",
    "plan",
    "seed_ompl",
    "set_log_level",
]
