"""nominal: from an unactuated lying start, command Walk(h = 0.25 m, vx = 0.2 m/s), 8 s.

Success: at the end Walk(0.25, 0.2, 0, 0) is the active primitive, has been for >= 1 s,
and has converged: over the last 1 s no fall, the mean forward speed is within 0.1 m/s of
0.2, the mean base height within 0.05 m of 0.25 m above the ground and the mean tilt below
0.15 rad (the share of that window spent in Walk's S is reported, not required). Reported: falls, time from the start to
entering the final Walk (recover_s), distance walked.
"""

from __future__ import annotations

from loco.executive import Command
from loco.experiments.base import Experiment, no_disturbances

EXPERIMENT = Experiment(
    name="nominal",
    arena="flat",
    command=Command("walk", (0.25, 0.2, 0.0, 0.0)),
    duration_s=8.0,
    start=lambda sim, rng: sim.named_state("lying"),
    disturbances=no_disturbances,
    description=__doc__,
)
