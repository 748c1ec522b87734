"""Closed-loop benchmark: the five experiments over seeds (not a test; prints its figures).

Per experiment: success rate, falls, replans, plan latency inside the loop (median, p95 of
the feasible replies' compute time; the first request's reply; the post-processing's
time), the executive's time per tick (controller + executive, physics excluded; wall
and thread-CPU, median, p99, p99.9, max and ticks over 1 ms) and the real-time factor.
Optionally with an artificially delayed planner (every request sleeps), paced to real
time (``--pace``), with a cold planner (``--no-warm-up``) or the garbage collector left
alone (``--no-gc-control``). Wall figures depend on the machine's load: the table
prints the 1-minute load average before each run.

    PYTHONPATH=. python benchmarks/bench_executive.py --mode async --seeds 10
    PYTHONPATH=. python benchmarks/bench_executive.py --experiments nominal ledge --seeds 3
    PYTHONPATH=. python benchmarks/bench_executive.py --experiments nominal --seeds 3 --pace
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from loco.executive import ExecutiveConfig
from loco.experiments import EXPERIMENTS
from loco.log import summary_json
from loco.planning_worker import PlannerFaults
from loco.run import FaultInjection, run_experiment


def _fmt(v, spec=".2f"):
    return "n/a" if v is None else format(v, spec)


def _median_or_none(values):
    v = [x for x in values if x is not None]
    return float(np.median(v)) if v else None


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
    parser.add_argument(
        "--pace",
        "--realtime",
        dest="pace",
        action="store_true",
        help="hold each loop to real time (wall clock = sim time)",
    )
    parser.add_argument("--no-warm-up", dest="warm_up", action="store_false")
    parser.add_argument("--no-gc-control", dest="gc_control", action="store_false")
    parser.add_argument("--refine", default=None, help="nlp, gradient or none")
    parser.add_argument("--jsonl", default=None, help="append one summary per run here")
    args = parser.parse_args(argv)
    config = None if args.refine is None else ExecutiveConfig(refine=args.refine)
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
            load = Path("/proc/loadavg").read_text().split()[0]
            r = run_experiment(
                name,
                seed,
                args.duration,
                args.mode,
                out,
                config=config,
                faults=faults,
                progress=False,
                pace=args.pace,
                warm_up=args.warm_up,
                gc_control=args.gc_control,
            )
            runs.append(r)
            prims = [e["primitive"] for e in r.timeline]
            w, c = r.tick_ms, r.tick_cpu_ms
            first = r.first_reply or {}
            print(
                f"{name:10s} seed {seed:2d} load {load}: success={r.success!s:5s} "
                f"fell={r.fell!s:5s} replans={r.replans:3d} recover={_fmt(r.recover_s)} "
                f"dist={r.distance_m:.2f} tick wall p99/p999/max={w['p99']:.3f}/"
                f"{w['p999']:.3f}/{w['max']:.2f} over1ms={w['over_1ms']} "
                f"cpu p99/p999/max={c['p99']:.3f}/{c['p999']:.3f}/{c['max']:.2f} "
                f"over1ms={c['over_1ms']} first reply={_fmt(first.get('compute_ms'), '.1f')} "
                f"ms (sim latency {_fmt(first.get('latency_ms'), '.0f')} ms) "
                f"refine p95={_fmt(r.plan_refined_ms['p95'], '.1f')} "
                f"gc={r.gc['collections']} rtf={r.real_time_factor:.2f} {prims}",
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
                "tick_ms_p999": float(np.max([r.tick_ms["p999"] for r in runs])),
                "over_1ms_frac": float(np.max([r.tick_ms["over_1ms_frac"] for r in runs])),
                "tick_cpu_ms_p99": float(np.max([r.tick_cpu_ms["p99"] for r in runs])),
                "tick_cpu_ms_p999": float(np.max([r.tick_cpu_ms["p999"] for r in runs])),
                "cpu_over_1ms_frac": float(np.max([r.tick_cpu_ms["over_1ms_frac"] for r in runs])),
                "first_reply_ms_max": float(
                    np.max([(r.first_reply or {}).get("compute_ms", np.nan) for r in runs])
                ),
                "refined_ms_p95": _median_or_none(r.plan_refined_ms["p95"] for r in runs),
                "rtf_median": float(np.median([r.real_time_factor for r in runs])),
            }
        )
    print()
    head = (
        "experiment",
        "success",
        "fell",
        "replans_median",
        "plan_ms_median",
        "plan_ms_p95",
        "tick_ms_median",
        "tick_ms_p99",
        "tick_ms_p999",
        "over_1ms_frac",
        "tick_cpu_ms_p99",
        "tick_cpu_ms_p999",
        "cpu_over_1ms_frac",
        "first_reply_ms_max",
        "refined_ms_p95",
        "rtf_median",
    )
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
