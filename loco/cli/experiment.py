"""``mp-ompl experiment``: run one of the paper's five experiments closed loop."""

from __future__ import annotations

import argparse

from loco.cli import add_robot_argument, robot_of
from mp_ompl.errors import MpOmplError

ERRORS = (MpOmplError,)

#: Exit code of a run that did not meet its success criterion (0 = success, 2 = bad input).
EXIT_FAILED = 1


def register(subparsers: argparse._SubParsersAction) -> None:
    from loco.experiments import EXPERIMENTS  # the registry itself (the parser needs names)

    names = tuple(EXPERIMENTS)
    parser = subparsers.add_parser(
        "experiment",
        help="run one of the paper's experiments on a simulated robot with replanning",
        description="Run a named experiment (" + ", ".join(names) + ") closed loop: the "
        "executive at 1 kHz, the planner asynchronous (a worker process) or in lockstep "
        "(in-process, deterministic). Prints the primitive timeline and the uncertified "
        "switches (a primitive started outside its S, Roll, damping); exit code 0 when the "
        "experiment's success criterion holds, 1 otherwise, 2 for bad input.",
    )
    parser.add_argument("name", help="experiment: " + ", ".join(names))
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument(
        "--duration",
        type=float,
        default=None,
        metavar="S",
        help="sim time (s; default: the experiment's)",
    )
    parser.add_argument(
        "--mode", default="async", help="async (worker process, default) or lockstep"
    )
    parser.add_argument(
        "--latency",
        type=float,
        default=0.02,
        metavar="S",
        help="lockstep: planner latency in sim time (s, rounded up to ticks; default 0.02)",
    )
    parser.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="write log.npz, events.jsonl, summary.json and timeline.png here",
    )
    parser.add_argument(
        "--pace",
        "--realtime",
        dest="pace",
        action="store_true",
        help="hold the loop to real time, wall clock = sim time, as on a robot: an async "
        "planner's latency then meets the robot in sim time as it would on hardware "
        "(default: as fast as it runs; --realtime is the old name)",
    )
    parser.add_argument(
        "--refine",
        default=None,
        metavar="KIND",
        help="post-processing of every feasible path: nlp, gradient or none "
        "(default: the executive's, nlp)",
    )
    parser.add_argument(
        "--no-warm-up",
        dest="warm_up",
        action="store_false",
        help="start the planner cold (default: warm it up on the start state first)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_robot_argument(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from loco.executive import ExecutiveConfig
    from loco.log import summary_json
    from loco.run import run_experiment
    from mp_ompl.errors import UnknownNameError
    from mp_ompl.refine import REFINERS

    bundle = robot_of(args)
    config = None
    if args.refine is not None:
        if args.refine not in REFINERS:
            raise UnknownNameError("refine", args.refine, tuple(REFINERS))
        config = ExecutiveConfig(refine=args.refine)
    result = run_experiment(
        args.name,
        args.seed,
        args.duration,
        args.mode,
        args.out,
        config=config,
        latency_s=args.latency,
        pace=args.pace,
        warm_up=args.warm_up,
        robot=bundle,
    )
    if args.json:
        print(summary_json(result))
    else:
        print(f"{result.experiment} seed {result.seed} ({result.mode})")
        for entry in result.timeline:
            arg_text = ", ".join(f"{a:g}" for a in entry["args"])
            print(f"  {entry['t_s']:8.3f} s  {entry['primitive']}({arg_text})")
        plan = result.plan_ms
        plan_text = "n/a" if plan["median"] is None else f"{plan['median']:.1f}/{plan['p95']:.1f}"
        recover = "n/a" if result.recover_s is None else f"{result.recover_s:.2f} s"
        print(
            f"success={result.success} fell={result.fell} replans={result.replans} "
            f"recover={recover} distance={result.distance_m:.2f} m "
            f"plan_ms(median/p95)={plan_text} "
            f"tick_ms(median/p99/p999)={result.tick_ms['median']:.3f}/"
            f"{result.tick_ms['p99']:.3f}/{result.tick_ms['p999']:.3f} "
            f"over_1ms={result.tick_ms['over_1ms']} "
            f"rtf={result.real_time_factor:.2f}"
        )
        moves = [f"{m['t_s']:.3f} s {m['kind']} ({m['primitive']})" for m in result.uncertified]
        print("uncertified: " + ("; ".join(moves) if moves else "none (every switch in S)"))
    return 0 if result.success else EXIT_FAILED
