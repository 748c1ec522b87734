"""``mp-ompl roa estimate|validate``: identify an A1 primitive's safe RoA in the simulator.

``estimate`` runs the seeded identification campaign of :mod:`loco.roa` (Dask: a local
cluster of ``--workers`` processes, or ``--scheduler ADDRESS``), fits ε, (M, α) and S with
:mod:`mp_ompl.identify` and writes the data file, the table and the figures to ``--out``;
``--install`` also copies the data file to where the primitives read it. ``validate``
measures a data file (the shipped one by default) on fresh seeded samples.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
import sys
from pathlib import Path

from loco.cli import add_robot_argument, robot_of
from loco.robots import DEFAULT_ROBOT
from mp_ompl.errors import MpOmplError, OutOfRangeError, UnavailableError

ERRORS: tuple[type[BaseException], ...] = (MpOmplError,)
NAMES = ("lie", "stand", "walk", "land")


def _campaign_kwargs(args: argparse.Namespace) -> dict[str, object]:
    if args.workers is not None and args.workers < 1:
        raise OutOfRangeError("--workers", args.workers, "integers >= 1")
    if args.samples < 4:
        raise OutOfRangeError("--samples", args.samples, "integers >= 4")
    if args.workers == 1 and args.scheduler is None:
        return {"backend": "serial"}
    return {"backend": "dask", "n_workers": args.workers, "scheduler_address": args.scheduler}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``roa`` (``estimate`` and ``validate``) to the CLI."""
    p = subparsers.add_parser(
        "roa",
        help="identify a robot primitive's safe region of attraction in the simulation",
        description=__doc__.splitlines()[0],
    )
    sub = p.add_subparsers(dest="roa_command", required=True)
    for name, help_text in (
        ("estimate", "run the identification campaign and fit S, epsilon, M, alpha"),
        ("validate", "measure an identified S on fresh samples"),
    ):
        q = sub.add_parser(name, help=help_text)
        q.add_argument("primitive", choices=NAMES)
        q.add_argument("--samples", type=int, default=1000, help="trials (default 1000)")
        q.add_argument("--seed", type=int, default=1 if name == "estimate" else 2)
        q.add_argument(
            "--workers",
            type=int,
            default=None,
            help="local Dask workers (default: one per core; 1: in-process)",
        )
        q.add_argument(
            "--scheduler", default=None, metavar="ADDR", help="an existing Dask scheduler"
        )
        q.add_argument("--json", action="store_true", help="print one JSON object")
        add_robot_argument(q)
        if name == "estimate":
            q.add_argument(
                "--out", type=Path, default=None, help="directory (default roa-PRIMITIVE)"
            )
            q.add_argument(
                "--search",
                default="grow",
                help="how S's box is searched: grow (default, the shipped sets) or peel (PRIM "
                "with the tilt's and speeds' lower faces held at the rest)",
            )
            q.add_argument(
                "--leg-fold",
                action="store_true",
                help="fit S over the leg fold too: the highest foot above its hip "
                "(control.roa_features)",
            )
            q.add_argument(
                "--install",
                action="store_true",
                help="also copy the data file to where the primitives read it",
            )
            q.set_defaults(run=run_estimate)
        else:
            q.add_argument("--data", type=Path, default=None, help="data file (default: shipped)")
            q.add_argument("--out", type=Path, default=None, help="write the table here")
            q.add_argument(
                "--tube-out",
                type=Path,
                default=None,
                metavar="FILE",
                help="write the data file with the exit tube measured here (what the robot's "
                "features do about x* after Δt_min) to FILE",
            )
            q.add_argument(
                "--leg-fold",
                action="store_true",
                help="record the leg fold too, so that the exit tube covers it (the sets of "
                "the primitives that follow may read it); S is measured over its own features",
            )
            q.set_defaults(run=run_validate)


def _summary(result) -> dict[str, object]:
    return {
        "primitive": result.primitive,
        "samples": result.n_samples,
        "m": result.m,
        "alpha_per_s": result.alpha_per_s,
        "epsilon": result.epsilon,
        "meets_target": result.meets_target,
        "soundness": result.soundness.as_dict(),
        "coverage": result.coverage.as_dict(),
        "within_eps_at_dt_min": result.within_eps_at_dt_min.as_dict(),
    }


def run_estimate(args: argparse.Namespace) -> int:
    """Estimate and write; exit 0 when S meets its target, 1 otherwise."""
    from control.primitives.base import roa_data_path
    from mp_ompl.identify import estimate_roa

    bundle = robot_of(args)
    kwargs = _campaign_kwargs(args)
    out = args.out or Path(f"roa-{args.primitive}")
    params: dict[str, object] = {"primitive": args.primitive}
    if args.leg_fold:  # recorded in the file, so validation measures the same features
        params["leg_fold"] = True
    if bundle.name != DEFAULT_ROBOT:  # recorded too (the A1's files name none: the default)
        params["robot"] = bundle.name
    config = bundle.fit_config(args.primitive, search=args.search, leg_fold=args.leg_fold)
    result, _ = estimate_roa(
        bundle.identification_system,
        params,
        n_samples=args.samples,
        seed=args.seed,
        config=config,
        out_dir=out,
        resume=True,  # the engine skips what the table or its parts already hold
        **kwargs,
    )
    if args.install:
        target = roa_data_path(bundle.robot(), args.primitive)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / f"{args.primitive}.json", target)
    summary = _summary(result)
    if args.json:
        print(json.dumps(summary))
    else:
        s = result.soundness
        print(
            f"{args.primitive}: M={result.m:.3g} alpha={result.alpha_per_s:.3g}/s "
            f"eps={result.epsilon:.3g}; soundness {s.successes}/{s.trials} "
            f"(lower95 {s.lower:.4f}), coverage {result.coverage.rate:.3f}; "
            f"target {'met' if result.meets_target else 'NOT met'}; wrote {out}"
        )
    sys.stdout.flush()
    return 0 if result.meets_target else 1


def run_validate(args: argparse.Namespace) -> int:
    """Validate; exit 0 when the fresh soundness lower bound meets the target, else 1.
    The robot simulated is the one the data file's system parameters name; ``--robot``
    chooses where the default data file is."""
    from control.primitives.base import roa_data_path
    from mp_ompl.identify import IdentifiedRoa, validate_roa

    bundle = robot_of(args)
    kwargs = _campaign_kwargs(args)
    path = args.data or roa_data_path(bundle.robot(), args.primitive)
    result = IdentifiedRoa.load(path)
    record = {"leg_fold": True} if args.leg_fold else None
    validation, table = validate_roa(
        result, n_samples=args.samples, seed=args.seed, record_params=record, **kwargs
    )
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        table.to_parquet(args.out / f"{args.primitive}-validate.parquet")
    if args.tube_out is not None:
        if validation.exit_tube is None:  # the table is kept (--out) before this
            raise UnavailableError(
                f"{args.primitive}'s exit tube", "no run started in S and succeeded"
            )
        dataclasses.replace(result, exit_tube=validation.exit_tube).save(args.tube_out)
    doc = validation.as_dict()
    if args.json:
        print(json.dumps(doc))
    else:
        s = validation.soundness
        print(
            f"{args.primitive}: soundness {s.successes}/{s.trials} = {s.rate:.4f} "
            f"[{s.lower:.4f}, {s.upper:.4f}], coverage {validation.coverage.rate:.3f}, "
            f"within eps at dt_min {validation.within_eps_at_dt_min.rate:.3f}"
        )
    return 0 if validation.soundness.lower >= result.target else 1
