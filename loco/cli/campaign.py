"""``mp-ompl campaign NAME --method mpg|fsm|single``: a seeded Monte Carlo campaign, and
``mp-ompl report DIR``: its figures and Markdown summary.

Trials run on Dask (a local cluster of ``--workers`` processes, or ``--scheduler``), each
seeded from its index; the table goes to ``DIR/<campaign>-<method>[-<planner>].parquet``
and an interrupted campaign resumes from it, skipping the trials already there. Another
robot than the A1 (``--robot``) writes under ``DIR/<robot>/``, so that tables of two
robots never resume each other.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from loco.campaigns.definitions import CAMPAIGNS, DEFAULT_ROBOT
from loco.cli import add_robot_argument, robot_of
from mp_ompl.errors import MpOmplError, OutOfRangeError, UnknownNameError

ERRORS: tuple[type[BaseException], ...] = (MpOmplError,)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``campaign`` and ``report`` to the CLI."""
    p = subparsers.add_parser(
        "campaign",
        help="run a robustness campaign (Monte Carlo, seeded, on Dask)",
        description=__doc__.splitlines()[0],
    )
    p.add_argument("name", help="campaign: " + ", ".join(CAMPAIGNS))
    p.add_argument("--method", required=True, help="mpg (the executive), fsm or single")
    p.add_argument("--planner", default="mpg", help="with --method mpg: mpg, rrt, kpiece or est")
    p.add_argument("--trials-per-cell", type=int, default=10, metavar="N")
    p.add_argument("--workers", type=int, default=None, metavar="K", help="1: in-process")
    p.add_argument("--scheduler", default=None, metavar="ADDR")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("campaigns"), metavar="DIR")
    p.add_argument("--json", action="store_true")
    add_robot_argument(p)
    p.set_defaults(run=run_campaign_cli)
    r = subparsers.add_parser(
        "report", help="figures and a Markdown summary of the campaign tables in DIR"
    )
    r.add_argument("dir", type=Path)
    r.set_defaults(run=run_report)


def _check(args: argparse.Namespace) -> None:
    from loco.run import METHODS
    from mp_ompl.ompl import PLANNERS

    if args.name not in CAMPAIGNS:
        raise UnknownNameError("campaign", args.name, CAMPAIGNS)
    if args.method not in METHODS:
        raise UnknownNameError("method", args.method, METHODS)
    if args.planner not in PLANNERS:
        raise UnknownNameError("planner", args.planner, PLANNERS)
    if args.method != "mpg" and args.planner != "mpg":
        raise OutOfRangeError("--planner", args.planner, "{mpg} unless --method mpg")
    if args.workers is not None and args.workers < 1:
        raise OutOfRangeError("--workers", args.workers, "integers >= 1")
    if not 0 <= args.seed < 2**63:
        raise OutOfRangeError("--seed", args.seed, "[0, 2**63)")


def table_path(out: Path, name: str, method: str, planner: str) -> Path:
    """Where a campaign's table goes."""
    suffix = f"-{planner}" if method == "mpg" and planner != "mpg" else ""
    return out / f"{name}-{method}{suffix}.parquet"


def run_campaign_cli(args: argparse.Namespace) -> int:
    """Run (or resume) the campaign; prints the summary. Exit 0."""
    _check(args)
    from loco.campaigns.definitions import campaign
    from loco.campaigns.report import by_level, wilson95
    from mp_ompl.campaign import run_campaign

    spec = campaign(args.name)
    robot_of(args)  # an unknown robot is bad input, before any trial runs
    params = spec.trial_params(args.trials_per_cell, args.method, args.planner, args.robot)
    out = args.out if args.robot == DEFAULT_ROBOT else args.out / args.robot
    out.mkdir(parents=True, exist_ok=True)
    path = table_path(out, spec.name, args.method, args.planner)
    backend = "serial" if args.workers == 1 and args.scheduler is None else "dask"
    table = run_campaign(
        _trial(), params, seed=args.seed,
        backend=backend, n_workers=args.workers, scheduler_address=args.scheduler,
        out_path=path, resume=True, timeout_s=600.0,
        description=f"{spec.name} {args.method}",
    )  # fmt: skip
    ok = table[table["error"].isna()]
    n, k = len(ok), int(ok["success"].sum()) if len(ok) else 0
    lo, hi = wilson95(k, n) if n else (math.nan, math.nan)
    summary = {
        "campaign": spec.name,
        "method": args.method,
        "planner": args.planner,
        "trials": n,
        "success_rate": k / n if n else math.nan,
        "wilson95": [lo, hi],
        "by_level": [
            {"level": r.level, "unit": spec.unit, "trials": r.trials, "success_rate": r.rate}
            for r in by_level(table, spec.level)
        ],
        "errors": int(table["error"].notna().sum()),
        "table": str(path),
    }
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"{spec.name} {args.method}"
            f"{'/' + args.planner if args.method == 'mpg' else ''}: {k}/{n} succeeded "
            f"({summary['success_rate']:.3f}, 95% Wilson [{lo:.3f}, {hi:.3f}]); table {path}"
        )
    return 0


def _trial():
    from loco.campaigns.trial import campaign_trial

    return campaign_trial


def run_report(args: argparse.Namespace) -> int:
    """Write the figures and report.md into DIR; prints their paths. Exit 0."""
    from loco.campaigns.report import write_report

    for path in write_report(args.dir):
        print(path)
    return 0
