"""mp_ompl: motion primitive graphs (Ubellacker & Ames) planned with OMPL.

The core — primitives, sets, transfer functions, graphs, paths — is plain Python over
NumPy/CasADi and never imports OMPL, so robot packages can build on it. The OMPL encoding
and the planner live in :mod:`mp_ompl.ompl` (imported on demand).
"""

from mp_ompl.arguments import EMPTY, ArgumentBox
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.cost import Cost, WeightedDistanceCost
from mp_ompl.errors import MpOmplError
from mp_ompl.graph import GoalSpec, MotionPrimitiveGraph, StateBounds
from mp_ompl.ops import CASADI, NUMPY, Ops
from mp_ompl.path import Rollout, Step, goal_step_mismatch, path_cost, reaches_goal, rollout
from mp_ompl.primitive import MotionPrimitive
from mp_ompl.tube import ExitTube

__all__ = [
    "CASADI",
    "EMPTY",
    "NUMPY",
    "ArgumentBox",
    "Cost",
    "ExitTube",
    "ExponentialConvergence",
    "GoalSpec",
    "MotionPrimitive",
    "MotionPrimitiveGraph",
    "MpOmplError",
    "Ops",
    "Rollout",
    "StateBounds",
    "Step",
    "WeightedDistanceCost",
    "goal_step_mismatch",
    "path_cost",
    "reaches_goal",
    "rollout",
]
