"""nominal: from an unactuated lying start, command Walk(h = 0.25 m, vx = 0.2 m/s), 8 s.

The seed draws the start's yaw (uniform in ±π) and folded leg angles (each of hip, thigh,
calf perturbed by up to ±0.05 rad, the calf only unfolding; mirrored over the legs).

Success: at the end Walk(0.25, 0.2, 0, 0) is the active primitive, has been for >= 1 s,
and has converged: over the last 1 s no fall, the mean forward speed is within 0.1 m/s of
0.2, the mean base height within 0.05 m of 0.25 m above the ground and the mean tilt below
0.15 rad (the share of that window spent in Walk's S is reported, not required).
Reported: falls, time from the start to entering the final Walk (recover_s), distance
walked.
"""

from __future__ import annotations

import numpy as np

from loco.experiments.base import Experiment, no_disturbances

FOLD_NOISE_RAD = 0.05


def lying(sim, rng: np.random.Generator):
    yaw = float(rng.uniform(-np.pi, np.pi))
    # the folded calf sits at its joint limit: it may only unfold
    noise = rng.uniform(-FOLD_NOISE_RAD, FOLD_NOISE_RAD, size=3)
    noise[2] = abs(noise[2])
    folded = np.asarray(sim.robot.lying_rad) + noise
    return sim.named_state("lying", yaw_rad=yaw, folded_rad=tuple(folded))


EXPERIMENT = Experiment(
    name="nominal",
    arena="flat",
    command="walk",  # the robot's nominal command
    duration_s=8.0,
    start=lying,
    disturbances=no_disturbances,
    description=__doc__,
)
