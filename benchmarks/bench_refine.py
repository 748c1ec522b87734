"""Cost and time added by each post-processing step, against the grid-optimum reference.

For seeds 0..N-1 the planner (mpg, its default p) finds a path on the problem; each mode
then post-processes the same raw path:

    raw        nothing
    +prune     node pruning only
    +nlp       the CasADi NLP only                 (refine="nlp", prune=False)
    +gradient  the per-node gradient descent only  (refine="gradient", prune=False)
    +both      pruning and the NLP, alternated     (the CLI default)
    +both/grad pruning and the gradient descent, alternated
    +both/sqp  pruning and the NLP solved by CasADi's sqpmethod (qrqp) instead of IPOPT

Each mode runs twice over the seeds with a fresh refiner: the first pass ("cold") pays for
building each primitive sequence's NLP once, the second ("warm") reuses the cache, as a
long-running planner process would. Times are wall clock of ``postprocess`` (planning
excluded), plus this process's CPU time, which other load on the machine inflates less.
Then K = 1, 2, 4 searches in worker processes (``plan_parallel``, seeds 4b..4b+K-1 for
b < N_K) keep the cheapest refined path.

Reference: ``grid_optimum`` (Dijkstra over the gridded graph, the slow one) or, with
``--reference analytic``, ``chain.analytic_optimum()``. Targets: refined cost <= 1.1x the
reference, refinement median <= 20 ms.

    python benchmarks/bench_refine.py [--seeds 100] [--k-bases 10] [--reference grid]
"""

from __future__ import annotations

import argparse
import importlib
import time

import numpy as np

from mp_ompl.ompl import plan
from mp_ompl.problems import load_problem
from mp_ompl.refine import GradientRefiner, NlpRefiner, postprocess
from mp_ompl.refine.parallel import plan_parallel

MODES = {
    "raw": ("none", False),
    "+prune": ("none", True),
    "+nlp": ("nlp", False),
    "+gradient": ("gradient", False),
    "+both": ("nlp", True),
    "+both/grad": ("gradient", True),
    "+both/sqp": ("sqp", True),
}

#: refine spec -> a fresh refiner (None for "none").
REFINER_FACTORIES = {
    "none": lambda: "none",
    "nlp": NlpRefiner,
    "gradient": GradientRefiner,
    "sqp": lambda: NlpRefiner("sqp"),
}


def reference_cost(name: str, problem, kind: str) -> float:
    if kind == "analytic":
        return importlib.import_module("mp_ompl.problems.chain").analytic_optimum()
    from mp_ompl.problems.reference import grid_optimum

    t = time.perf_counter()
    ref = grid_optimum(problem.graph, problem.start)
    print(
        f"grid optimum of {name}: {ref.cost:.6f} ({len(ref.steps)} steps, "
        f"{ref.expanded} expanded, {time.perf_counter() - t:.1f} s)"
    )
    return ref.cost


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="chain")
    parser.add_argument("--seeds", type=int, default=100)
    parser.add_argument("--k-bases", type=int, default=10, help="parallel runs per K")
    parser.add_argument("--reference", choices=("grid", "analytic"), default="grid")
    parser.add_argument("--time-limit", type=float, default=1.0)
    args = parser.parse_args()

    problem = load_problem(args.problem)
    graph, x0 = problem.graph, problem.start
    ref = reference_cost(args.problem, problem, args.reference)
    analytic = importlib.import_module("mp_ompl.problems.chain").analytic_optimum()
    print(f"analytic optimum of settle-rise-move-dock: {analytic:.6f}")

    raw = []
    plan_times = []
    for s in range(args.seeds):
        r = plan(graph, x0, seed=s, time_limit_s=args.time_limit)
        if r.status == "exact":
            raw.append(r.steps)
            plan_times.append(r.time_s)
    print(
        f"planner: {len(raw)}/{args.seeds} exact, median {np.median(plan_times) * 1e3:.2f} ms, "
        f"mean {np.mean([len(s) for s in raw]):.2f} nodes"
    )

    header = (
        f"{'mode':<11} {'cost/ref med':>12} {'p90':>7} {'max':>7} {'<=1.1x':>7} "
        f"{'nodes':>6} {'cold ms med':>11} {'warm ms med':>11} {'p90':>7} {'max':>7} "
        f"{'warm cpu ms med':>15}"
    )
    print(f"\nreference cost {ref:.6f}; {len(raw)} planner paths\n{header}\n{'-' * len(header)}")
    for mode, (refine, prune) in MODES.items():
        instance = REFINER_FACTORIES[refine]()
        passes = []
        for _ in range(2):
            rows = []
            for steps in raw:
                cpu = time.process_time()
                out = postprocess(graph, x0, steps, refine=instance, prune=prune)
                cpu = time.process_time() - cpu
                assert out.cost_after <= out.cost_before
                rows.append((out.cost_after, out.nodes_after, out.time_s, cpu))
            passes.append(np.array(rows))
        cold, warm = passes
        ratio = warm[:, 0] / ref
        print(
            f"{mode:<11} {np.median(ratio):12.4f} {np.percentile(ratio, 90):7.4f} "
            f"{ratio.max():7.4f} {np.mean(ratio <= 1.1):7.0%} {warm[:, 1].mean():6.2f} "
            f"{np.median(cold[:, 2]) * 1e3:11.2f} {np.median(warm[:, 2]) * 1e3:11.2f} "
            f"{np.percentile(warm[:, 2], 90) * 1e3:7.2f} {warm[:, 2].max() * 1e3:7.1f} "
            f"{np.median(warm[:, 3]) * 1e3:15.2f}"
        )

    header = (
        f"{'K':>2} {'cost/ref med':>12} {'max':>7} {'<=1.1x':>7} {'wall s med':>10} "
        f"{'plan+refine ms med (per worker)':>32}"
    )
    print(f"\nparallel (refine=nlp, prune), {args.k_bases} runs per K")
    print(f"{header}\n{'-' * len(header)}")
    for k in (1, 2, 4):
        costs, walls, work = [], [], []
        for b in range(args.k_bases):
            res = plan_parallel(args.problem, k=k, seed=4 * b, time_limit_s=args.time_limit)
            if res.best is None:
                costs.append(np.inf)
            else:
                costs.append(res.best.cost_after)
            walls.append(res.wall_time_s)
            work.extend(
                o.plan_time_s + o.refine_time_s for o in res.outcomes if o.status == "exact"
            )
        ratio = np.array(costs) / ref
        print(
            f"{k:>2} {np.median(ratio):12.4f} {ratio.max():7.4f} {np.mean(ratio <= 1.1):7.0%} "
            f"{np.median(walls):10.3f} {np.median(work) * 1e3:32.2f}"
        )


if __name__ == "__main__":
    main()
