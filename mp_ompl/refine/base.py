"""The base class of path refiners: propose candidates, keep a verified improvement."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterable
from typing import NamedTuple

import numpy as np

from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.path import Step
from mp_ompl.refine.verify import VerifiedPath, verify_path


class Refinement(NamedTuple):
    """What one call of :meth:`Refiner.refine` did.

    Attributes:
        path: the verified path returned (the input path when nothing better verified).
        improved: whether ``path`` is a proposal (its cost strictly below the input's).
        rejected: proposals that failed the numeric re-check or did not lower the cost.
        converged: the refiner reached a local optimum of its problem (so calling it
            again on ``path`` would not help).
    """

    path: VerifiedPath
    improved: bool
    rejected: int
    converged: bool


class Refiner(ABC):
    """Improves the continuous parameters (ξ_i, t0_i, Δt_i) of a feasible path with its
    primitive sequence fixed.

    Subclasses only *propose* candidate step sequences; :meth:`refine` re-propagates each
    through the transfer functions and returns the first that is feasible and strictly
    cheaper, so a refiner can never return an infeasible path nor raise the cost.
    """

    #: Name used by ``postprocess(refine=...)`` and the CLI.
    name: str

    def refine(self, graph: MotionPrimitiveGraph, x0: np.ndarray, path: VerifiedPath) -> Refinement:
        """A feasible path no costlier than ``path`` (which must be verified)."""
        rejected = 0
        for steps, converged in self.propose(graph, x0, path):
            candidate = verify_path(graph, x0, steps)
            if candidate is not None and candidate.cost < path.cost:
                return Refinement(candidate, True, rejected, converged)
            rejected += 1
        return Refinement(path, False, rejected, True)

    @abstractmethod
    def propose(
        self, graph: MotionPrimitiveGraph, x0: np.ndarray, path: VerifiedPath
    ) -> Iterable[tuple[tuple[Step, ...], bool]]:
        """Candidate paths of the same sequence, best first, each with whether it is a
        converged local optimum (consumed lazily)."""
