"""Planning on the A1 graph with and without exit tubes: success, time, what is planned.

Point-wise composition (the installed sets with their tubes stripped) tests the next S at
x* alone; with exit tubes (the installed files', or those measured with ``mp-ompl roa
validate NAME --tube-out FILE``, one data file per primitive in ``--tubes DIR``) a
prediction must keep the whole tube inside the next S. For each start (lying, standing,
airborne, kicked: simulator states) and goal, it plans ``--runs`` seeds with our planner
and prints the exact-solution rate, the median and 95th-percentile solve time, and the
most common primitive sequences; the figure (``--out``) shows the solve times.

    python benchmarks/bench_exit_tubes.py [--tubes DIR] [--stand FILE] [--runs 30] [--out DIR]

``tubes+S`` is the tubes with ``--stand``'s Stand data file.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import statistics
from pathlib import Path

import numpy as np

from control.graph import quadruped_graph
from control.model import default_robot
from control.primitives import PRIMITIVES
from control.primitives.base import roa_data_path
from loco.problems import STARTS, a1_start
from mp_ompl import MotionPrimitiveGraph
from mp_ompl.identify import IdentifiedRoa
from mp_ompl.ompl import plan

GOALS = {"walk": {"h": 0.25, "vx": 0.2}, "stand": {"h": 0.25}}


def graph(
    goal: str, tubes: Path | None, stand: Path | None = None, pointwise: bool = False
) -> MotionPrimitiveGraph:
    """The A1 graph: data files from ``tubes`` (None: the installed ones), Stand's from
    ``stand`` if given; ``pointwise`` strips every tube."""
    data = {}
    for name in PRIMITIVES:
        path = stand if name == "stand" and stand else tubes and tubes / f"{name}.json"
        if path or pointwise:  # otherwise the graph loads the installed file itself
            data[name] = IdentifiedRoa.load(path or roa_data_path(default_robot(), name))
        if pointwise:
            data[name] = dataclasses.replace(data[name], exit_tube=None)
    return quadruped_graph(goal, GOALS[goal], identified=data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--tubes", type=Path, default=None, help="data files with tubes (default: installed)"
    )
    parser.add_argument(
        "--stand",
        type=Path,
        default=None,
        help="also plan with this Stand data file (with its tube) and the other tubes",
    )
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--time-limit", type=float, default=1.0, help="s per plan")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args()
    starts = {s: a1_start(s) for s in STARTS}
    rows = []
    print(f"{'config':<10} {'goal':<6} {'start':<9} exact  median ms  p95 ms  sequences")
    for goal in GOALS:
        configs = [("point", args.tubes, None, True), ("tubes", args.tubes, None, False)]
        if args.stand:
            configs.append(("tubes+S", args.tubes, args.stand, False))
        for config, tubes, stand, pointwise in configs:
            g = graph(goal, tubes, stand, pointwise)
            for start, x0 in starts.items():
                times, seqs = [], collections.Counter()
                for seed in range(args.runs):
                    r = plan(g, x0, seed=seed, time_limit_s=args.time_limit)
                    if r.status == "exact":
                        times.append(1e3 * r.time_s)
                        seqs["→".join(s.primitive for s in r.steps)] += 1
                med = statistics.median(times) if times else float("nan")
                p95 = float(np.percentile(times, 95)) if times else float("nan")
                top = ", ".join(f"{k} x{v}" for k, v in seqs.most_common(3))
                print(
                    f"{config:<10} {goal:<6} {start:<9} {len(times):>2}/{args.runs}"
                    f"  {med:>9.1f}  {p95:>6.1f}  {top}",
                    flush=True,
                )
                rows.append((config, goal, start, times))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4))
    labels = [f"{g}\n{s}\n{c}" for c, g, s, _ in rows]
    ax.boxplot([t or [np.nan] for *_, t in rows], tick_labels=labels)
    ax.set_ylabel("solve time (ms), exact runs")
    ax.set_yscale("log")
    ax.tick_params(axis="x", labelsize=6)
    ax.set_title("A1 graph: point-wise composition vs exit tubes")
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "exit_tubes.png"
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
