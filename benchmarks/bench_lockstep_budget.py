"""Lockstep search budgets: wall time per termination-condition poll of each planner.

A lockstep search stops after a number of polls, so a run does not depend on the
machine's speed; ``loco.planning_worker.POLL_COST_RELATIVE`` scales that number per
planner so that every planner gets about the same wall time as ours. This measures the
per-poll cost on the searches of ledge campaign trials (the exhausted ones, where the
budget binds) and prints it next to the shipped ratios. RRT's poll cost grows with its
tree, so its ratio is the one whose searches take as long as ours, not a per-poll ratio.
Run it on an idle machine.

    PYTHONPATH=. python benchmarks/bench_lockstep_budget.py --trials 10 40
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import loco.planning_worker as pw
from loco.campaigns.definitions import campaign
from loco.campaigns.trial import cell_experiment
from loco.executive import ExecutiveConfig
from loco.run import run_experiment
from mp_ompl.campaign import trial_seed


def poll_costs_s(planner: str, trials: list[int]) -> list[tuple[float, float]]:
    """(wall time per poll, wall time) in s of every search of ``planner`` that ran to
    its budget."""
    shipped = pw._plan_with_stop
    costs: list[tuple[float, float]] = []

    def timed(graph, x, request, preempt=None):
        n = [0]

        def counting() -> bool:
            n[0] += 1
            return preempt is not None and preempt()

        t0 = time.perf_counter()
        result = shipped(graph, x, request, counting)
        if result.status in ("approximate", "timeout") and n[0] > 50:
            wall_s = time.perf_counter() - t0
            costs.append((wall_s / n[0], wall_s))
        return result

    spec = campaign("ledge")
    grid = spec.grid(10)
    pw._plan_with_stop = timed
    try:
        for i in trials:
            run_experiment(
                cell_experiment(spec, grid[i]),
                int(trial_seed(0, i)) % 2**31,
                mode="lockstep",
                config=ExecutiveConfig(planner=planner),
                progress=False,
            )
    finally:
        pw._plan_with_stop = shipped
    return costs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, nargs="+", default=[10, 40])
    parser.add_argument("--planners", nargs="+", default=list(pw.POLL_COST_RELATIVE))
    args = parser.parse_args(argv)
    per_poll = {p: poll_costs_s(p, args.trials) for p in args.planners}
    ours = float(np.median([c for c, _ in per_poll["mpg"]])) if per_poll.get("mpg") else None
    print("| planner | exhausted searches | search (ms) | µs per poll | vs mpg | shipped |")
    print("|---|---|---|---|---|---|")
    for p, costs in per_poll.items():
        per = float(np.median([c for c, _ in costs])) if costs else float("nan")
        wall = float(np.median([w for _, w in costs])) if costs else float("nan")
        rel = per / ours if ours else float("nan")
        shipped = pw.POLL_COST_RELATIVE[p]
        print(
            f"| {p} | {len(costs)} | {wall * 1e3:.0f} | {per * 1e6:.0f} | {rel:.1f} | {shipped} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
