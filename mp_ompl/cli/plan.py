"""``mp-ompl plan``: search a shipped motion primitive graph problem."""

from __future__ import annotations

import argparse
import json
import math

from mp_ompl.errors import MpOmplError, OutOfRangeError

ERRORS = (MpOmplError,)

#: Exit code when planning ran but found no exact path (0 = exact, 2 = bad input).
EXIT_NOT_EXACT = 1


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "plan",
        help="plan a path through a shipped motion primitive graph problem",
        description="Plan a chain of motion primitives from the problem's start to its goal "
        "primitive. Exit code 0 for an exact path, 1 for any other status, 2 for bad input.",
    )
    parser.add_argument(
        "--problem",
        required=True,
        help="problem name: chain, unreachable, deep-4, deep-8, deep-16, deep-32, and the "
        "installed robots' (a1)",
    )
    parser.add_argument(
        "--planner", default="mpg", help="mpg (ours, Algorithm 1), rrt, kpiece or est"
    )
    parser.add_argument(
        "--start",
        default=None,
        help="the problem's start, where it has several (a1: lying, standing, airborne, kicked)",
    )
    parser.add_argument(
        "--robot",
        default=None,
        metavar="NAME",
        help="the robot of a robot's problem (a1: an installed robot bundle; default a1)",
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument(
        "--time-limit",
        type=float,
        default=None,
        metavar="S",
        help="planning time (s); default: the problem's (0.5 s for chain, up to 5 s for deep-32)",
    )
    parser.add_argument(
        "--p",
        type=float,
        default=None,
        help="mpg: probability of expanding the cheapest node (default: the planner's)",
    )
    parser.add_argument(
        "--refine",
        default="nlp",
        help="refine the path's arguments and times: nlp (one CasADi NLP, default), "
        "gradient (the paper's per-node descent) or none",
    )
    parser.add_argument(
        "--prune",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="remove nodes the path can do without (default: on)",
    )
    parser.add_argument(
        "--parallel",
        type=int,
        default=1,
        metavar="K",
        help="K searches with seeds seed..seed+K-1 in worker processes, the cheapest "
        "refined path kept (default 1: one search in this process)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from mp_ompl.ompl import PLANNERS, plan
    from mp_ompl.ompl.planner import DEFAULT_P
    from mp_ompl.problems import load_problem

    options = {} if args.start is None else {"start": args.start}
    if args.robot is not None:
        options["robot"] = args.robot
    problem = load_problem(args.problem, **options)
    if args.planner not in PLANNERS:
        from mp_ompl.errors import UnknownNameError

        raise UnknownNameError("planner", args.planner, PLANNERS)
    if args.time_limit is None:
        args.time_limit = problem.time_limit_s
    if not (math.isfinite(args.time_limit) and 0.0 < args.time_limit <= 3600.0):
        raise OutOfRangeError("--time-limit", args.time_limit, "(0, 3600] s")
    p = DEFAULT_P if args.p is None else args.p
    from mp_ompl.refine.cli import check_refine_args, postprocess_result

    check_refine_args(args)
    if args.parallel > 1:
        from mp_ompl.refine.cli import plan_parallel_result

        result, post = plan_parallel_result(args, p)
    else:
        result = plan(
            problem.graph,
            problem.start,
            planner=args.planner,
            seed=args.seed,
            time_limit_s=args.time_limit,
            p=p,
        )
        result, post = postprocess_result(problem, result, args)
    graph = problem.graph
    if args.json:
        print(
            json.dumps(
                {
                    "problem": problem.name,
                    "status": result.status,
                    "primitives": list(result.primitives),
                    "steps": [
                        {
                            "primitive": s.primitive,
                            "args": dict(
                                zip(graph.primitive(s.primitive).args.names, s.args, strict=True)
                            ),
                            "t0_s": s.t0_s,
                            "dt_s": s.dt_s,
                        }
                        for s in result.steps
                    ],
                    "cost": result.cost,
                    "time_s": result.time_s,
                    "planner": result.planner,
                    "seed": args.seed,
                    **post,
                }
            )
        )
    else:
        print(
            f"{problem.name}: {result.status} in {result.time_s * 1e3:.2f} ms "
            f"({result.planner}), {len(result.steps)} transfers, cost {result.cost:.4f}"
        )
        if post["nodes_before"]:
            print(
                f"  post-processing (refine={post['refine']}, prune={post['prune']}): cost "
                f"{post['cost_before']:.4f} -> {post['cost_after']:.4f}, transfers "
                f"{post['nodes_before']} -> {post['nodes_after']} "
                f"in {post['refine_time_s'] * 1e3:.1f} ms"
            )
        for i, s in enumerate(result.steps, 1):
            box = graph.primitive(s.primitive).args
            print(
                f"  {i}. {s.primitive}({box.format(s.args)})  t0={s.t0_s:.3f} s  dt={s.dt_s:.3f} s"
            )
    return 0 if result.status == "exact" else EXIT_NOT_EXACT
