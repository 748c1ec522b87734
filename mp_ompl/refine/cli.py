"""The refinement side of ``mp-ompl plan``: --refine, --prune/--no-prune, --parallel K.

``mp_ompl.cli.plan`` calls these so that its own code stays a planner front end; they
return the (post-processed) :class:`PlanResult` it prints and the extra JSON keys
``cost_before``, ``cost_after``, ``nodes_before``, ``nodes_after`` (and, with --parallel,
the per-worker outcomes).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from mp_ompl.errors import OutOfRangeError
from mp_ompl.problems.base import Problem


def check_refine_args(args: argparse.Namespace) -> None:
    """Validate --refine and --parallel where they enter.

    Raises:
        UnknownNameError: unknown --refine.
        OutOfRangeError: --parallel < 1.
    """
    from mp_ompl.refine.postprocess import get_refiner

    get_refiner(args.refine)
    if args.parallel < 1:
        raise OutOfRangeError("--parallel", args.parallel, "integers >= 1")


def _keys(args: argparse.Namespace, before: float, after: float, n0: int, n1: int, t: float):
    return {
        "cost_before": before,
        "cost_after": after,
        "nodes_before": n0,
        "nodes_after": n1,
        "refine": args.refine,
        "prune": bool(args.prune),
        "refine_time_s": t,
        "parallel": args.parallel,
    }


def postprocess_result(problem: Problem, result: Any, args: argparse.Namespace):
    """(result with the post-processed path, extra JSON keys) for one search's result.

    Only an exact path is post-processed; any other comes back unchanged.
    """
    from mp_ompl.refine.postprocess import postprocess

    n = len(result.steps)
    if result.status != "exact" or (args.refine == "none" and not args.prune):
        return result, _keys(args, result.cost, result.cost, n, n, 0.0)
    out = postprocess(
        problem.graph, problem.start, result.steps, refine=args.refine, prune=args.prune
    )
    refined = result._replace(steps=out.steps, states=out.states, cost=out.cost_after)
    keys = _keys(
        args, out.cost_before, out.cost_after, out.nodes_before, out.nodes_after, out.time_s
    )
    return refined, keys


def plan_parallel_result(args: argparse.Namespace, p: float):
    """(PlanResult of the best of --parallel K searches, extra JSON keys).

    The status is "exact" when any search found a path; otherwise the most informative
    planner status among the workers, or "timeout" when none returned one (every worker
    crashed or overran: see the "workers" key).
    """
    from mp_ompl.ompl import PlanResult
    from mp_ompl.refine.parallel import WORKER_FAILURES, plan_parallel

    res = plan_parallel(
        args.problem,
        k=args.parallel,
        seed=args.seed,
        time_limit_s=args.time_limit,
        planner=args.planner,
        p=p,
        refine=args.refine,
        prune=args.prune,
    )
    status = res.status
    if status in WORKER_FAILURES:
        status = "timeout"
    shown = res.best or next((o for o in res.outcomes if o.status == status), None)
    if shown is None:
        import numpy as np

        result = PlanResult(status, (), np.zeros((0, 0)), 0.0, 0.0, args.planner)
        keys = _keys(args, 0.0, 0.0, 0, 0, 0.0)
    else:
        result = PlanResult(
            status, shown.steps, shown.states, shown.cost_after, shown.plan_time_s, shown.planner
        )
        keys = _keys(
            args,
            shown.cost_before,
            shown.cost_after,
            shown.nodes_before,
            shown.nodes_after,
            shown.refine_time_s,
        )
        keys["best_seed"] = shown.seed
    keys["wall_time_s"] = res.wall_time_s
    keys["workers"] = [
        {
            "seed": o.seed,
            "status": o.status,
            "cost": None if math.isnan(o.cost_after) else o.cost_after,
            "error": o.error,
        }
        for o in res.outcomes
    ]
    return result, keys
