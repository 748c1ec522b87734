"""Feasible-path post-processing (Section III-B of the paper).

A feasible path from the planner is improved in its continuous parameters (ξ_i, t0_i,
Δt_i) with its primitive sequence fixed — by one CasADi NLP over every node
(:class:`NlpRefiner`) or by the paper's per-node constrained gradient descent
(:class:`GradientRefiner`) — and unnecessary nodes are pruned (:func:`prune_path`); the
two alternate in :func:`postprocess`. Every path it returns has been re-propagated
through the transfer functions, and its cost is never above the input's.
:func:`plan_parallel` runs several seeded searches in worker processes and keeps the
cheapest refined path.
"""

from mp_ompl.refine.base import Refinement, Refiner
from mp_ompl.refine.errors import InfeasiblePathError, SymbolicModelError
from mp_ompl.refine.gradient import GradientRefiner
from mp_ompl.refine.nlp import NlpRefiner, NlpSolution
from mp_ompl.refine.postprocess import REFINERS, RefineResult, get_refiner, postprocess
from mp_ompl.refine.prune import prune_path
from mp_ompl.refine.symbolic import SymbolicPath
from mp_ompl.refine.verify import VerifiedPath, require_feasible, verify_path

__all__ = [
    "REFINERS",
    "GradientRefiner",
    "InfeasiblePathError",
    "NlpRefiner",
    "NlpSolution",
    "RefineResult",
    "Refinement",
    "Refiner",
    "SymbolicModelError",
    "SymbolicPath",
    "VerifiedPath",
    "get_refiner",
    "postprocess",
    "prune_path",
    "require_feasible",
    "verify_path",
]
