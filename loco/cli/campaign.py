"""``mp-ompl campaign NAME --method mpg|fsm|single``: a seeded Monte Carlo campaign, and
``mp-ompl report DIR``: its figures and Markdown summary.

Trials run on Dask (a local cluster of ``--workers`` processes, or ``--scheduler``), each
seeded from its index; the table goes to ``DIR/<campaign>-<method>[-<planner>].parquet``
and an interrupted campaign resumes from it, skipping the trials already there.
``--cells`` and ``--max-trials`` try a campaign small first; the same command without
them later runs the rest into the same table. Another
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
        description=(
            "Run a seeded Monte Carlo robustness campaign: every cell of the campaign's grid "
            "(--list-cells shows them), --trials-per-cell times, with one method, on a local "
            "Dask cluster or --scheduler. The table goes to DIR/<campaign>-<method>"
            "[-<planner>].parquet; a rerun resumes it. Try it small first with --cells "
            "and --max-trials, then run the same command without them to add the rest. "
            "'mp-ompl report DIR' makes the figures and summary."
        ),
    )
    p.add_argument("name", help="campaign: " + ", ".join(CAMPAIGNS))
    p.add_argument("--method", required=True, help="mpg (the executive), fsm or single")
    p.add_argument("--planner", default="mpg", help="with --method mpg: mpg, rrt, kpiece or est")
    p.add_argument("--trials-per-cell", type=int, default=10, metavar="N", help="default 10")
    p.add_argument("--workers", type=int, default=None, metavar="K", help="1: in-process")
    p.add_argument("--scheduler", default=None, metavar="ADDR")
    p.add_argument(
        "--cells",
        default=None,
        metavar="I,J,...",
        help="only these cells (indices as --list-cells numbers them)",
    )
    p.add_argument(
        "--max-trials",
        type=int,
        default=None,
        metavar="N",
        help="at most N trials: one per (selected) cell before any cell's second",
    )
    p.add_argument("--list-cells", action="store_true", help="print the cells and exit")
    p.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    p.add_argument(
        "--out",
        type=Path,
        default=Path("campaigns"),
        metavar="DIR",
        help="where the table goes (default campaigns)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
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
    if args.max_trials is not None and args.max_trials < 1:
        raise OutOfRangeError("--max-trials", args.max_trials, "integers >= 1")


def selected_trials(
    n_cells: int, trials_per_cell: int, cells: str | None, max_trials: int | None
) -> list[int] | None:
    """The trial indices ``--cells`` and ``--max-trials`` select (None: every trial).

    Trial ``c * trials_per_cell + r`` is repetition r of cell c (the grid's order). The
    selection runs one trial of every selected cell before any cell's second, so a small
    try covers the grid.

    Raises:
        OutOfRangeError: a cell index that is not an integer in [0, n_cells), or repeated.
    """
    if cells is None and max_trials is None:
        return None
    chosen = list(range(n_cells))
    if cells is not None:
        chosen = []
        for text in cells.split(","):
            try:
                c = int(text)
            except ValueError:
                c = -1
            if not 0 <= c < n_cells or c in chosen:
                raise OutOfRangeError(
                    "--cells", text.strip(), f"distinct integers in [0, {n_cells})"
                ) from None
            chosen.append(c)
    order = [c * trials_per_cell + r for r in range(trials_per_cell) for c in chosen]
    return order if max_trials is None else order[:max_trials]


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
    cells = spec.cells()
    if args.list_cells:
        for i, cell in enumerate(cells):
            print(i, " ".join(f"{k}={v}" for k, v in cell.items()))
        return 0
    params = spec.trial_params(args.trials_per_cell, args.method, args.planner, args.robot)
    trials = selected_trials(len(cells), args.trials_per_cell, args.cells, args.max_trials)
    out = args.out if args.robot == DEFAULT_ROBOT else args.out / args.robot
    out.mkdir(parents=True, exist_ok=True)
    path = table_path(out, spec.name, args.method, args.planner)
    backend = "serial" if args.workers == 1 and args.scheduler is None else "dask"
    table = run_campaign(
        _trial(),
        params,
        seed=args.seed,
        backend=backend,
        n_workers=args.workers,
        scheduler_address=args.scheduler,
        out_path=path,
        resume=True,
        timeout_s=600.0,
        trials=trials,
        description=f"{spec.name} {args.method}",
    )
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
