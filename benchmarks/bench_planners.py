"""Planner comparison on the shipped problems, through ompl.tools.Benchmark.

For each planner — ours (Algorithm 1) with p in {0, 0.3, 0.7}, OMPL's RRT, KPIECE1 and
EST, all on the same SimpleSetup — it prints the success rate (exact solutions), the
median and 95th-percentile solve time of the exact runs (the time to the first exact
solution: every planner stops there), and the median path cost relative to the
grid optimum (Dijkstra over a gridded (ξ, t0, Δt) graph, mp_ompl.problems.reference).

The OMPL log is written to ``--out`` (default benchmarks/results/); convert it into the
Planner Arena database with ``ompl_benchmark_statistics LOG -d DB``, which this script
also runs when the command is on PATH.

    python benchmarks/bench_planners.py [--runs 100] [--time-limit 1.0] [--problems chain]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import tools as ot

from mp_ompl.ompl import FeasiblePathSearch, PlanningSetup, plan, seed_ompl
from mp_ompl.problems import PROBLEMS, load_problem
from mp_ompl.problems.reference import grid_optimum


def run_problem(name: str, runs: int, time_limit_s: float, out_dir: Path) -> list[dict]:
    problem = load_problem(name)
    setup = PlanningSetup(problem.graph)
    x0 = setup.set_start(problem.start)
    t = time.perf_counter()
    ref = grid_optimum(problem.graph, problem.start, n_args=11, n_t0=6, n_dt=6)
    print(
        f"[{name}] grid optimum {ref.cost:.4f} ({ref.expanded} states, "
        f"{time.perf_counter() - t:.1f} s)",
        flush=True,
    )

    bench = ot.Benchmark(setup.simple_setup, name)
    planners = [FeasiblePathSearch(setup.si, p=p, seed=17) for p in (0.0, 0.3, 0.7)]
    for p in planners:
        bench.addPlanner(p)
    for kind in ("rrt", "kpiece", "est"):
        planners.append(setup.make_planner(kind))
        bench.addPlanner(planners[-1])

    # RunProperties handed to the post-run event are copies (OMPL 2.0.1's bindings), so
    # our own per-run figures are kept here rather than in the log.
    graph_runs: dict[str, list[tuple[bool, float]]] = {}

    def post_run(planner, run) -> None:
        # Re-propagate the solution with our transfer functions: exactness and cost.
        status = ob.PlannerStatus(ob.PlannerStatus.PlannerStatusType(int(run["status ENUM"])))
        result = setup.result(status, x0, planner.getName())
        graph_runs.setdefault(planner.getName(), []).append((result.status == "exact", result.cost))

    bench.setPostRunEvent(post_run)
    request = ot.Request(time_limit_s, 4096.0, runs, 0.05, False, False, False)
    bench.benchmark(request)
    out_dir.mkdir(parents=True, exist_ok=True)
    log = out_dir / f"{name}.log"
    bench.saveResultsToFile(str(log))
    # The script is installed beside the interpreter (the venv's bin/), maybe not on PATH.
    beside = Path(sys.executable).with_name("ompl_benchmark_statistics")
    stats = str(beside) if beside.exists() else shutil.which("ompl_benchmark_statistics")
    if stats:
        db = out_dir / "planner_arena.db"
        subprocess.run([stats, str(log), "-d", str(db)], check=True, capture_output=True)
        print(f"[{name}] log {log} -> Planner Arena database {db}")

    rows = []
    for exp in bench.getRecordedExperimentData().planners:
        name_ = exp.name.removeprefix("control_")
        times = [float(r.to_dict()["time REAL"]) for r in exp.runs]
        ours = graph_runs.get(name_, [])
        exact_times = [t for t, (ok, _) in zip(times, ours, strict=True) if ok]
        exact_costs = [c for ok, c in ours if ok]
        rows.append(
            {
                "problem": name,
                "planner": name_,
                "runs": len(times),
                "success": len(exact_times) / max(len(times), 1),
                "median_ms": statistics.median(exact_times) * 1e3 if exact_times else np.nan,
                "p95_ms": float(np.percentile(exact_times, 95)) * 1e3 if exact_times else np.nan,
                "cost_ratio": statistics.median(exact_costs) / ref.cost
                if exact_costs and np.isfinite(ref.cost)
                else np.nan,
            }
        )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--time-limit", type=float, default=1.0)
    # The deep-N family has its own benchmark (bench_deep.py: fewer runs, longer limits).
    shallow = [name for name in PROBLEMS if not name.startswith("deep-")]
    parser.add_argument("--problems", nargs="+", default=shallow)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args()
    seed_ompl(args.seed)
    rows = []
    for name in args.problems:
        runs = args.runs if name != "unreachable" else max(3, args.runs // 20)
        limit = args.time_limit if name != "unreachable" else min(args.time_limit, 0.2)
        rows.extend(run_problem(name, runs, limit, args.out))
    header = f"{'problem':12s} {'planner':12s} {'runs':>5s} {'success':>8s} "
    header += f"{'median ms':>10s} {'p95 ms':>9s} {'cost/grid':>10s}"
    print(header)
    for r in rows:
        print(
            f"{r['problem']:12s} {r['planner']:12s} {r['runs']:5d} {r['success']:8.0%} "
            f"{r['median_ms']:10.2f} {r['p95_ms']:9.2f} {r['cost_ratio']:10.3f}"
        )
    print("\ndirect plan() on chain (no Benchmark harness: thread, memory sampling), 100 seeds:")
    chain = load_problem("chain")
    direct = {}
    for planner in ("mpg", "rrt"):
        times = []
        for seed in range(100):
            result = plan(chain.graph, chain.start, planner=planner, seed=seed, time_limit_s=1.0)
            if result.status == "exact":
                times.append(result.time_s)
        direct[planner] = statistics.median(times) * 1e3
        print(
            f"  {planner:6s} exact {len(times)}/100, solve median {direct[planner]:.2f} ms, "
            f"p95 {np.percentile(times, 95) * 1e3:.2f} ms"
        )
    print(f"  RRT / MPG(p=0) median: {direct['rrt'] / direct['mpg']:.1f}x")
    for name in args.problems:
        ours = [r for r in rows if r["problem"] == name and r["planner"] == "MPG(p=0)"]
        rrt = [r for r in rows if r["problem"] == name and r["planner"] == "RRT"]
        if ours and rrt and np.isfinite(ours[0]["median_ms"]) and np.isfinite(rrt[0]["median_ms"]):
            print(
                f"[{name}] RRT / MPG(p=0) median time to first exact solution: "
                f"{rrt[0]['median_ms'] / ours[0]['median_ms']:.1f}x"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
