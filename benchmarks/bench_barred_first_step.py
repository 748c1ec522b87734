"""How often each planner's path is reported exact on ``chain`` with one primitive barred
from the first step (the replanning case after a missed hand-over).

From (0, 0.1) both ``settle`` and ``rise`` hold the start; barring one of them leaves a
path through the other. A path that re-propagates is reported exact; one that does not
(a decoding that disagrees with the propagator) is demoted to approximate, which counts
against the planner. Prints, per barred primitive and planner, exact runs of ``--seeds``.

    python benchmarks/bench_barred_first_step.py [--seeds 20] [--time-limit 1.0]
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from mp_ompl.ompl import plan
from mp_ompl.problems import load_problem

BOTH = np.array([0.0, 0.1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--time-limit", type=float, default=1.0)
    args = parser.parse_args()
    chain = load_problem("chain")
    for barred in ("rise", "settle"):
        graph = chain.graph.excluding_at_start([barred])
        for planner in ("mpg", "rrt", "kpiece", "est"):
            statuses = Counter(
                plan(graph, BOTH, planner=planner, seed=s, time_limit_s=args.time_limit).status
                for s in range(args.seeds)
            )
            print(
                f"{barred:>6} barred  {planner:>6}: exact {statuses['exact']}/{args.seeds}"
                f"  ({dict(statuses)})"
            )


if __name__ == "__main__":
    main()
