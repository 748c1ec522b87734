"""Planning and refinement on the A1's graph, as the recovery loop would run them.

The graph is the A1's four primitives (control.primitives) over x = (q, v) (37), as in
tests/integration/test_a1_graph.py. For each start (lying, airborne, standing) and seeds
0..S-1: ``plan()`` (ours, default settings) and ``postprocess`` (NLP + pruning), with the
refiner prepared ahead of time (``NlpRefiner.prepare``: the primitives' CasADi Functions
and the sequences listed in --prepare) or, with --cold, not at all. Prints median and
95th percentile of planning and of refinement, and whether any CasADi NaN warning
appeared (the refiner's output is captured at the file-descriptor level).

    python benchmarks/bench_a1_loop.py [--seeds 20] [--cold]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

import numpy as np

from control.primitives import quadruped_primitives
from mp_ompl import GoalSpec, MotionPrimitiveGraph, StateBounds, WeightedDistanceCost
from mp_ompl.ompl import plan
from mp_ompl.refine import NlpRefiner, postprocess
from sim import initial_state

N = 37  # x = (q, v)


def quadruped_graph() -> MotionPrimitiveGraph:
    low, high = np.full(N, -50.0), np.full(N, 50.0)
    low[3:7], high[3:7] = -1.0, 1.0  # quaternion
    weights = np.zeros(N)
    weights[:3] = 1.0  # base position (m)
    weights[7:19] = 0.1  # joints (rad)
    return MotionPrimitiveGraph(
        quadruped_primitives(),
        WeightedDistanceCost(weights),
        GoalSpec("walk", (0.25, 0.2, 0.0, 0.0)),
        StateBounds(tuple(low), tuple(high)),
        projection_dims=(2, 0),
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--cold", action="store_true", help="no NlpRefiner.prepare")
    parser.add_argument(
        "--prepare",
        nargs="*",
        default=["walk", "land,walk", "lie,land,walk", "lie,stand,walk", "stand,walk"],
        help="sequences to build ahead of time (comma-separated primitive names)",
    )
    args = parser.parse_args()
    graph = quadruped_graph()
    refiner = NlpRefiner()
    if not args.cold:
        t = time.perf_counter()
        refiner.prepare(graph, [tuple(s.split(",")) for s in args.prepare])
        print(f"prepare: {time.perf_counter() - t:.2f} s ({refiner.cache.builds} NLPs)")
    # CasADi warns on C++'s stdout/stderr: capture both file descriptors.
    capture = tempfile.TemporaryFile(mode="w+b")  # noqa: SIM115 (closed below)
    saved = os.dup(1), os.dup(2)
    sys.stdout.flush()
    os.dup2(capture.fileno(), 1)
    os.dup2(capture.fileno(), 2)
    rows = []
    try:
        for start in ("lying", "airborne", "standing"):
            s = initial_state(start)
            x0 = np.concatenate([s.q, s.v])
            for seed in range(args.seeds):
                r = plan(graph, x0, seed=seed, time_limit_s=2.0)
                ref_s = float("nan")
                if r.status == "exact":
                    ref_s = postprocess(graph, x0, r.steps, refine=refiner).time_s
                rows.append((start, r.status == "exact", r.time_s, ref_s, r.primitives))
    finally:
        sys.stdout.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
    capture.seek(0)
    printed = capture.read().decode(errors="replace")
    capture.close()
    print(f"{'start':<10} {'exact':>6} {'plan med ms':>11} {'p95':>6} {'refine med ms':>13} p95")
    for start in ("lying", "airborne", "standing", "all"):
        sel = [r for r in rows if start in ("all", r[0])]
        plan_t = np.array([r[2] for r in sel if r[1]]) * 1e3
        ref_t = np.array([r[3] for r in sel if r[1]]) * 1e3
        print(
            f"{start:<10} {sum(r[1] for r in sel):>3}/{len(sel):<2} {np.median(plan_t):11.2f} "
            f"{np.percentile(plan_t, 95):6.2f} {np.median(ref_t):13.2f} "
            f"{np.percentile(ref_t, 95):6.2f}"
        )
    print("sequences:", sorted({r[4] for r in rows}))
    print(f"NLP builds: {refiner.cache.builds}; NaN warnings: {printed.count('NaN')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
