"""``mp-ompl run-primitive``: one primitive of a robot (``--robot``) closed loop in the
simulation.

Imports cheaply (the run imports MuJoCo, pinocchio and CasADi); ``ERRORS`` are the
user's mistakes, printed by :mod:`mp_ompl.cli` as one line with exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from loco.cli import add_robot_argument, robot_of
from mp_ompl.errors import MpOmplError, OutOfRangeError

ERRORS: tuple[type[BaseException], ...] = (MpOmplError,)


def _parse_arg(text: str) -> tuple[str, float]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise OutOfRangeError("--arg", text, "KEY=VALUE")
    try:
        return key, float(value)
    except ValueError:
        raise OutOfRangeError(f"--arg {key}", value, "numbers") from None


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``run-primitive`` to the CLI."""
    p = subparsers.add_parser(
        "run-primitive",
        help="run one motion primitive of a robot closed loop in the simulation",
        description=__doc__.splitlines()[0],
    )
    # The names come from the registries themselves (cheap imports: no MuJoCo, no QP).
    from control.primitives import PRIMITIVES
    from loco.runner import STARTS

    p.add_argument("name", choices=tuple(PRIMITIVES), help="the primitive")
    p.add_argument(
        "--arg",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an argument of the primitive (stand: h theta_x theta_y theta_z; walk: h vx vy "
        "wz; SI units); missing ones take the centre of their range",
    )
    p.add_argument("--start", choices=STARTS, default="standing", help="initial state")
    p.add_argument("--duration", type=float, default=5.0, help="sim time, s (default 5)")
    p.add_argument("--seed", type=int, default=0, help="simulation seed (default 0)")
    p.add_argument("--out", type=Path, help="directory for summary.json and log.npz")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_robot_argument(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the primitive; prints the summary. Exit code 0."""
    from loco.runner import run_primitive, write_run

    bundle = robot_of(args)
    values: dict[str, float] = {}
    for text in args.arg:
        key, value = _parse_arg(text)
        values[key] = value
    result = run_primitive(
        args.name,
        values,
        start=args.start,
        duration_s=args.duration,
        seed=args.seed,
        robot=bundle,
    )
    if args.out is not None:
        write_run(result, args.out)
    summary = result.summary()
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"{result.primitive}({', '.join(f'{k}={v:g}' for k, v in result.args.items())}) "
            f"from {result.start} for {result.duration_s:g} s: fell={result.fell}, "
            f"tracking={ {k: round(v, 4) for k, v in result.tracking.items()} }, "
            f"controller {result.controller_ms['median']:.3f} ms median / "
            f"{result.controller_ms['p99']:.3f} ms p99, real-time factor "
            f"{result.real_time_factor:.2f}, QP failures {result.qp_failures}"
        )
    sys.stdout.flush()
    return 0
