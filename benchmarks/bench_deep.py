"""Planners against depth: the deep-N family through ompl.tools.Benchmark, plus direct timings.

For N in --depths, on the same SimpleSetup of ``deep-N``: ours (Algorithm 1, batched and,
with --scalar, the sequential loop) and OMPL's RRT, KPIECE1 and EST, --runs runs each
with --time-limit seconds. Printed per (N, planner): success rate (exact solutions,
re-propagated through the transfer functions), median and 95th-percentile time to the
first exact solution (every planner stops there), the harness's memory figure, and for
our paths the cost after refinement (NlpRefiner + pruning) against the grid optimum
(Dijkstra on the gridded graph, mp_ompl.problems.reference) and the analytic optimum;
then direct ``plan()`` timings (no harness) and refinement times, cold (first sight of a
sequence, the primitives' CasADi Functions prepared) and warm.

Writes ``--out``/deep.md (the table), deep.png (time and success against N) and the OMPL
logs deep-N.log; converts them into the Planner Arena database when
``ompl_benchmark_statistics`` is installed.

    python benchmarks/bench_deep.py [--depths 4 8 16 32] [--runs 5] [--time-limit 5]
"""

from __future__ import annotations

import argparse
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import tools as ot
from tqdm import tqdm

from mp_ompl.ompl import FeasiblePathSearch, PlanningSetup, plan, seed_ompl
from mp_ompl.problems import load_problem
from mp_ompl.problems.deep import analytic_optimum
from mp_ompl.problems.reference import grid_optimum
from mp_ompl.refine import NlpRefiner, postprocess
from mp_ompl.refine.verify import require_feasible

OURS = "MPG(p=0)"


def _percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else math.nan


def bench_depth(depth: int, runs: int, limit_s: float, scalar: bool, out_dir: Path) -> list[dict]:
    name = f"deep-{depth}"
    problem = load_problem(name)
    setup = PlanningSetup(problem.graph)
    x0 = setup.set_start(problem.start)
    t = time.perf_counter()
    ref = grid_optimum(problem.graph, problem.start, n_args=41, n_t0=6, n_dt=6)
    print(
        f"[{name}] grid optimum {ref.cost:.4f}, analytic {analytic_optimum(depth):.4f} "
        f"({ref.expanded} states, {time.perf_counter() - t:.1f} s)",
        flush=True,
    )
    bench = ot.Benchmark(setup.simple_setup, name)
    planners = [FeasiblePathSearch(setup.si, seed=17)]
    if scalar:
        scalar_planner = FeasiblePathSearch(setup.si, seed=17, batch=1)
        scalar_planner.setName("MPG(p=0, sequential)")
        planners.append(scalar_planner)
    planners += [setup.make_planner(kind) for kind in ("rrt", "kpiece", "est")]
    for p in planners:
        bench.addPlanner(p)
    refiner = NlpRefiner()
    refiner.prepare(problem.graph)
    # Post-run copies of the run properties are read-only in OMPL 2.0.1's bindings: keep
    # our own figures (exactness after re-propagation, refined cost) here.
    mine: dict[str, list[tuple[bool, float]]] = {}

    def post_run(planner, run) -> None:
        status = ob.PlannerStatus(ob.PlannerStatus.PlannerStatusType(int(run["status ENUM"])))
        result = setup.result(status, x0, planner.getName())
        refined = math.nan
        if result.status == "exact" and planner.getName().startswith("MPG"):
            path = require_feasible(problem.graph, x0, result.steps)
            refined = postprocess(problem.graph, x0, path.steps, refine=refiner).cost_after
        mine.setdefault(planner.getName(), []).append((result.status == "exact", refined))

    bench.setPostRunEvent(post_run)
    bench.benchmark(ot.Request(limit_s, 4096.0, runs, 0.05, False, False, False))
    log = out_dir / f"{name}.log"
    bench.saveResultsToFile(str(log))
    rows = []
    for exp in bench.getRecordedExperimentData().planners:
        label = exp.name.removeprefix("control_")
        props = [r.to_dict() for r in exp.runs]
        times = [float(p["time REAL"]) for p in props]
        memory = [float(p.get("memory REAL", math.nan)) for p in props]
        ours = mine.get(label, [])
        exact = [t for t, (ok, _) in zip(times, ours, strict=True) if ok]
        refined = [c for ok, c in ours if ok and math.isfinite(c)]
        rows.append(
            {
                "N": depth,
                "planner": label,
                "runs": len(times),
                "success": len(exact) / max(len(times), 1),
                "median_ms": float(np.median(exact)) * 1e3 if exact else math.nan,
                "p95_ms": _percentile(exact, 95) * 1e3,
                "memory_mb": float(np.median(memory)) if memory else math.nan,
                "refined_vs_grid": float(np.median(refined)) / ref.cost if refined else math.nan,
                "refined_vs_opt": float(np.median(refined)) / analytic_optimum(depth)
                if refined
                else math.nan,
            }
        )
    return rows


def direct(depth: int, seeds: int, limit_s: float) -> dict:
    """plan() without the harness, then refinement cold and warm, on ``seeds`` seeds."""
    problem = load_problem(f"deep-{depth}")
    times, results = [], []
    for seed in tqdm(range(seeds), desc=f"deep-{depth} direct", leave=False):
        r = plan(problem.graph, problem.start, seed=seed, time_limit_s=limit_s)
        results.append(r)
        if r.status == "exact":
            times.append(r.time_s)
    refiner = NlpRefiner()
    refiner.prepare(problem.graph)
    passes = []
    for _ in range(2):
        t_pass = []
        for r in results:
            if r.status == "exact":
                out = postprocess(problem.graph, problem.start, r.steps, refine=refiner)
                t_pass.append(out.time_s)
        passes.append(t_pass)
    return {
        "N": depth,
        "exact": len(times),
        "seeds": seeds,
        "plan_median_ms": float(np.median(times)) * 1e3 if times else math.nan,
        "plan_p95_ms": _percentile(times, 95) * 1e3,
        "refine_cold_median_ms": float(np.median(passes[0])) * 1e3 if passes[0] else math.nan,
        "refine_cold_p95_ms": _percentile(passes[0], 95) * 1e3,
        "refine_warm_median_ms": float(np.median(passes[1])) * 1e3 if passes[1] else math.nan,
        "refine_warm_p95_ms": _percentile(passes[1], 95) * 1e3,
    }


def figure(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, (ax_t, ax_s) = plt.subplots(1, 2, figsize=(10, 4))
    for label in dict.fromkeys(r["planner"] for r in rows):
        mine = [r for r in rows if r["planner"] == label]
        n = [r["N"] for r in mine]
        ax_t.plot(n, [r["median_ms"] for r in mine], "o-", label=label)
        ax_s.plot(n, [100 * r["success"] for r in mine], "o-", label=label)
    ours = [r for r in rows if r["planner"] == OURS and math.isfinite(r["median_ms"])]
    if ours:  # guides through our first point: linear and quadratic growth in N
        n0, t0 = ours[0]["N"], ours[0]["median_ms"]
        n = np.array(sorted({r["N"] for r in rows}), dtype=float)
        ax_t.plot(n, t0 * n / n0, "k:", lw=1, label="∝ N")
        ax_t.plot(n, t0 * (n / n0) ** 2, "k--", lw=1, label="∝ N²")
        ax_t.legend(fontsize=8)
    ax_t.set(xscale="log", yscale="log", xlabel="N (transfers needed)")
    ax_t.set(ylabel="median time to first exact solution (ms)")
    ax_s.set(xscale="log", xlabel="N (transfers needed)", ylabel="exact solutions (%)")
    ax_s.set_ylim(-5, 105)
    for ax in (ax_t, ax_s):
        ax.set_xticks(
            sorted({r["N"] for r in rows}), [str(v) for v in sorted({r["N"] for r in rows})]
        )
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
    ax_s.legend(fontsize=8)
    fig.suptitle("deep-N: ours (Algorithm 1) against OMPL's control planners")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depths", type=int, nargs="+", default=[4, 8, 16, 32])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=5.0)
    parser.add_argument("--direct-seeds", type=int, default=20)
    parser.add_argument("--scalar", action="store_true", help="also the sequential loop")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args()
    seed_ompl(args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for depth in tqdm(args.depths, desc="depths"):
        rows.extend(bench_depth(depth, args.runs, args.time_limit, args.scalar, args.out))
    header = (
        "| N | planner | runs | exact | median ms | p95 ms | memory MB | refined/grid "
        "| refined/optimum |\n|---|---|---|---|---|---|---|---|---|"
    )
    lines = [header]
    for r in rows:
        lines.append(
            f"| {r['N']} | {r['planner']} | {r['runs']} | {r['success']:.0%} | "
            f"{r['median_ms']:.1f} | {r['p95_ms']:.1f} | {r['memory_mb']:.1f} | "
            f"{r['refined_vs_grid']:.4f} | {r['refined_vs_opt']:.4f} |"
        )
    lines.append("")
    lines.append("| N | best OMPL | its median ms | ours median ms | speed-up |")
    lines.append("|---|---|---|---|---|")
    for depth in args.depths:
        at = [r for r in rows if r["N"] == depth]
        ours = next(r for r in at if r["planner"] == OURS)
        others = [r for r in at if not r["planner"].startswith("MPG") and r["success"] > 0]
        if others:
            best = min(others, key=lambda r: r["median_ms"])
            lines.append(
                f"| {depth} | {best['planner']} ({best['success']:.0%}) | "
                f"{best['median_ms']:.1f} | {ours['median_ms']:.1f} | "
                f"{best['median_ms'] / ours['median_ms']:.0f}x |"
            )
        else:
            lines.append(
                f"| {depth} | none solved in {args.time_limit:g} s | - | "
                f"{ours['median_ms']:.1f} | > {args.time_limit * 1e3 / ours['median_ms']:.0f}x |"
            )
    lines.append("")
    lines.append(
        "| N | direct plan() exact | median ms | p95 ms | refine cold median / p95 ms "
        "| refine warm median / p95 ms |\n|---|---|---|---|---|---|"
    )
    for depth in tqdm(args.depths, desc="direct"):
        d = direct(depth, args.direct_seeds, args.time_limit)
        lines.append(
            f"| {depth} | {d['exact']}/{d['seeds']} | {d['plan_median_ms']:.1f} | "
            f"{d['plan_p95_ms']:.1f} | {d['refine_cold_median_ms']:.1f} / "
            f"{d['refine_cold_p95_ms']:.1f} | {d['refine_warm_median_ms']:.1f} / "
            f"{d['refine_warm_p95_ms']:.1f} |"
        )
    table = "\n".join(lines)
    print(table)
    (args.out / "deep.md").write_text(table + "\n")
    figure(rows, args.out / "deep.png")
    print(f"wrote {args.out / 'deep.md'} and {args.out / 'deep.png'}")
    beside = Path(sys.executable).with_name("ompl_benchmark_statistics")
    stats = str(beside) if beside.exists() else shutil.which("ompl_benchmark_statistics")
    if stats:
        logs = [str(args.out / f"deep-{d}.log") for d in args.depths]
        db = args.out / "planner_arena_deep.db"
        subprocess.run([stats, *logs, "-d", str(db)], check=True, capture_output=True)
        print(f"logs -> Planner Arena database {db}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
