"""leg-pull: command Walk(h = 0.25 m, vx = 0.2 m/s); at t = 2 s a rear foot (RL) is pulled
backward with a seeded 80-120 N horizontal force for 1.5 s; 9 s in all.

Success: at the end Walk(0.25, 0.2, 0, 0) is active (>= 1 s) and converged (as in
``nominal``). Reported: falls, the primitives passed through (the paper's response goes
through Land and Stand), time from the pull's release to the final Walk (recover_s),
distance walked.
"""

from __future__ import annotations

import numpy as np

from loco.experiments.base import Experiment

PULL_START_S = 2.0
PULL_DURATION_S = 1.5
PULL_FORCE_RANGE_N = (80.0, 120.0)


def pull(rng: np.random.Generator) -> tuple:
    from sim import LegPull

    force = float(rng.uniform(*PULL_FORCE_RANGE_N))
    return (
        LegPull(
            leg="RL",
            segment="foot",
            force_n=np.array([-force, 0.0, 0.0]),
            start_s=PULL_START_S,
            duration_s=PULL_DURATION_S,
        ),
    )


EXPERIMENT = Experiment(
    name="leg-pull",
    arena="flat",
    command="walk",  # the robot's nominal command
    duration_s=9.0,
    start=lambda sim, rng: sim.named_state("standing"),
    disturbances=pull,
    description=__doc__,
)
