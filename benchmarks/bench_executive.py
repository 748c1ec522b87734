"""Closed-loop benchmark: the five experiments over seeds (not a test; prints its figures).

Per experiment: success rate, falls, replans, plan latency inside the loop (median, p95 of
the feasible replies' compute time), the executive's time per tick (controller +
executive, physics excluded; wall and thread-CPU, median and p99) and the real-time
factor. Optionally with an artificially delayed planner (every request sleeps).

    PYTHONPATH=. python benchmarks/bench_executive.py --mode async --seeds 10
    PYTHONPATH=. python benchmarks/bench_executive.py --experiments nominal ledge --seeds 3
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from loco.experiments import EXPERIMENTS
from loco.log import summary_json
from loco.planning_worker import PlannerFaults
from loco.run import FaultInjection, run_experiment


def _fmt(v, spec=".2f"):
    return "n/a" if v is None else format(v, spec)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiments", nargs="*", default=list(EXPERIMENTS))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--mode", default="async")
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument(
        "--delay", type=float, default=0.0, help="sleep (s) added to every planner request"
    )
    parser.add_argument("--out", default=None, help="write each run's files under here")
    parser.add_argument("--realtime", action="store_true", help="hold each loop to real time")
    parser.add_argument("--jsonl", default=None, help="append one summary per run here")
    args = parser.parse_args(argv)
    rows = []
    for name in args.experiments:
        runs = []
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            faults = None
            if args.delay > 0:
                faults = FaultInjection(
                    planner=PlannerFaults(delay_s={i: args.delay for i in range(1, 100_000)})
                )
            out = None if args.out is None else Path(args.out) / f"{name}_{seed}"
            r = run_experiment(
                name,
                seed,
                args.duration,
                args.mode,
                out,
                faults=faults,
                progress=False,
                pace=args.realtime,
            )
            runs.append(r)
            prims = [e["primitive"] for e in r.timeline]
            print(
                f"{name:10s} seed {seed:2d}: success={r.success!s:5s} fell={r.fell!s:5s} "
                f"replans={r.replans:3d} recover={_fmt(r.recover_s)} "
                f"dist={r.distance_m:.2f} tick_ms p99={r.tick_ms['p99']:.3f} "
                f"cpu p99={r.tick_cpu_ms['p99']:.3f} rtf={r.real_time_factor:.2f} {prims}",
                flush=True,
            )
            if args.jsonl:
                with open(args.jsonl, "a") as f:
                    f.write(summary_json(r) + "\n")
        plan = [r.plan_ms["median"] for r in runs if r.plan_ms["median"] is not None]
        plan95 = [r.plan_ms["p95"] for r in runs if r.plan_ms["p95"] is not None]
        rows.append(
            {
                "experiment": name,
                "mode": args.mode,
                "success": f"{sum(r.success for r in runs)}/{len(runs)}",
                "fell": f"{sum(r.fell for r in runs)}/{len(runs)}",
                "replans_median": float(np.median([r.replans for r in runs])),
                "plan_ms_median": float(np.median(plan)) if plan else None,
                "plan_ms_p95": float(np.median(plan95)) if plan95 else None,
                "tick_ms_median": float(np.median([r.tick_ms["median"] for r in runs])),
                "tick_ms_p99": float(np.max([r.tick_ms["p99"] for r in runs])),
                "tick_cpu_ms_p99": float(np.max([r.tick_cpu_ms["p99"] for r in runs])),
                "rtf_median": float(np.median([r.real_time_factor for r in runs])),
            }
        )
    print()
    head = (
        "experiment", "success", "fell", "replans_median", "plan_ms_median", "plan_ms_p95",
        "tick_ms_median", "tick_ms_p99", "tick_cpu_ms_p99", "rtf_median",
    )  # fmt: skip
    print(" | ".join(head))
    for row in rows:
        print(
            " | ".join(
                _fmt(row[h], ".3f") if isinstance(row[h], float) or row[h] is None else str(row[h])
                for h in head
            )
        )
    print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
