"""Feasible-path post-processing (Section III-B): pruning and refinement, iterated."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.path import Step
from mp_ompl.refine.base import Refiner
from mp_ompl.refine.gradient import GradientRefiner
from mp_ompl.refine.nlp import NlpRefiner
from mp_ompl.refine.prune import prune_path
from mp_ompl.refine.verify import require_feasible
from mp_ompl.validation import check_state

#: ``refine=`` choices. The instances are shared so that their solver caches persist
#: across calls in a process.
REFINERS: dict[str, Refiner | None] = {
    "nlp": NlpRefiner(),
    "gradient": GradientRefiner(),
    "none": None,
}


class RefineResult(NamedTuple):
    """What :func:`postprocess` did to a feasible path.

    Attributes:
        steps: the final path; it ends with the goal step.
        states: (len(steps) + 1, n) its numeric rollout from x0.
        cost_before, cost_after: Σ J of the input and the final path (cost_after <=
            cost_before, always).
        nodes_before, nodes_after: number of steps.
        verified: the final path re-propagated to the goal through the transfer
            functions (every returned path is; kept for reports).
        refine: the refiner used ("nlp", "gradient", "none"); prune: whether pruning ran.
        rounds: refiner calls (each followed by a pruning pass when ``prune``).
        pruned: nodes removed by pruning.
        refinements: refiner calls that lowered the cost.
        rejected: refiner proposals the numeric re-check (or the cost test) rejected.
        time_s: wall time of the whole post-processing (s); prune_time_s and
            refine_time_s its two parts.
    """

    steps: tuple[Step, ...]
    states: np.ndarray
    cost_before: float
    cost_after: float
    nodes_before: int
    nodes_after: int
    verified: bool
    refine: str
    prune: bool
    rounds: int
    pruned: int
    refinements: int
    rejected: int
    time_s: float
    prune_time_s: float
    refine_time_s: float

    @property
    def primitives(self) -> tuple[str, ...]:
        return tuple(s.primitive for s in self.steps)


def get_refiner(refine: str | Refiner) -> Refiner | None:
    """The refiner called ``refine`` (a :class:`Refiner` passes through; "none" is None).

    Raises:
        UnknownNameError: not one of REFINERS.
    """
    if isinstance(refine, Refiner):
        return refine
    try:
        return REFINERS[refine]
    except (KeyError, TypeError):
        raise UnknownNameError("refinement", str(refine), REFINERS) from None


def postprocess(
    graph: MotionPrimitiveGraph,
    x0: object,
    steps: Sequence[Step],
    *,
    refine: str | Refiner = "nlp",
    prune: bool = True,
    max_rounds: int = 10,
    tol: float = 1e-9,
) -> RefineResult:
    """Prune and refine a feasible path, alternating until neither changes it.

    Pruning (if ``prune``) runs first, then refinement and pruning alternate until
    neither changes the path: the loop ends at a refinement that lowers the cost by at
    most ``tol``, at a converged refinement followed by a pruning pass that removes
    nothing, or after ``max_rounds`` refinements. Every intermediate path is re-verified
    by propagating the transfer functions, and a step is kept only if it verifies and
    does not raise the cost, so the result is feasible and ``cost_after <= cost_before``.

    Args:
        graph: the motion primitive graph.
        x0: the start state (n,).
        steps: a feasible path from x0 ending with the goal step.
        refine: "nlp" (default), "gradient", "none", or a :class:`Refiner`.
        prune: remove unnecessary nodes (default True).
        max_rounds: refinements at most (>= 1).
        tol: cost decrease (cost units) below which a refinement counts as no change.

    Raises:
        MalformedArrayError: x0 malformed or not finite.
        InfeasiblePathError: ``steps`` is not a feasible path to the goal.
        UnknownNameError: unknown ``refine``.
        OutOfRangeError: max_rounds < 1 or tol < 0.
    """
    t_start = time.perf_counter()
    refiner = get_refiner(refine)
    if not (isinstance(max_rounds, int) and max_rounds >= 1):
        raise OutOfRangeError("max_rounds", max_rounds, "integers >= 1")
    if not (tol >= 0.0):
        raise OutOfRangeError("tol", tol, "[0, inf)")
    x = check_state(x0, graph.state_dim, "x0")
    path = require_feasible(graph, x, tuple(steps))
    first = path
    rounds = pruned = refinements = rejected = 0
    t_prune = t_refine = 0.0

    def do_prune() -> bool:
        nonlocal path, pruned, t_prune
        t = time.perf_counter()
        path, removed = prune_path(graph, x, path)
        t_prune += time.perf_counter() - t
        pruned += removed
        return removed > 0

    def do_refine(refiner: Refiner) -> tuple[bool, bool]:
        """(changed, converged)"""
        nonlocal path, refinements, rejected, t_refine
        t = time.perf_counter()
        out = refiner.refine(graph, x, path)
        t_refine += time.perf_counter() - t
        rejected += out.rejected
        if not out.improved:
            return False, True
        refinements += 1
        change = out.path.cost < path.cost - tol
        path = out.path
        return change, out.converged

    # Prune first (cheap, and the NLP of a shorter sequence is smaller), then alternate.
    # Refining again is pointless after a refinement that converged and a pruning pass
    # that removed nothing: the loop ends there, or when a refinement changes nothing.
    if prune:
        do_prune()
    while refiner is not None and rounds < max_rounds:
        rounds += 1
        changed, converged = do_refine(refiner)
        if not changed:
            break
        removed = prune and do_prune()
        if converged and not removed:
            break
    return RefineResult(
        steps=path.steps,
        states=path.states,
        cost_before=first.cost,
        cost_after=path.cost,
        nodes_before=len(first.steps),
        nodes_after=len(path.steps),
        verified=True,
        refine="none" if refiner is None else refiner.name,
        prune=bool(prune),
        rounds=rounds,
        pruned=pruned,
        refinements=refinements,
        rejected=rejected,
        time_s=time.perf_counter() - t_start,
        prune_time_s=t_prune,
        refine_time_s=t_refine,
    )
