"""stones: command Walk(h = 0.25 m, vx = 0.2 m/s) from standing on the loose stones, 20 s.

The stones' layout is drawn from the seed. The controllers assume flat ground; the
executive's ground height follows the highest foot in contact (:mod:`loco.ground`).

Success: at the end Walk(0.25, 0.2, 0, 0) is active (>= 1 s) and converged (the same
test as ``nominal``: no fall in the last 1 s, speed within 0.1 m/s, height within
0.05 m, tilt below 0.15 rad). Reported: falls, replans, recover_s (the start of the final Walk),
distance walked.
"""

from __future__ import annotations

from loco.experiments.base import Experiment, no_disturbances

EXPERIMENT = Experiment(
    name="stones",
    arena="stones",
    command="walk",  # the robot's nominal command
    duration_s=20.0,
    start=lambda sim, rng: sim.named_state("standing"),
    disturbances=no_disturbances,
    description=__doc__,
)
