"""ledge: tossed off the 0.5 m ledge while commanded Walk(h = 0.25 m, vx = 0.2 m/s), 8 s.

The robot starts in the air past the platform's edge (x = 0.5 m; base at x = 0.9 m, so no
part of it clips the edge), its feet at the platform's height, moving forward at a seeded
0.2-0.5 m/s and yawed by a seeded ±0.2 rad: its feet fall 0.5 m onto the floor (about
3.1 m/s at touchdown).

Success: at the end Walk(0.25, 0.2, 0, 0) is active (>= 1 s) and converged (as in
``nominal``, height measured above the floor). Reported: falls, time from the start to the
final Walk (recover_s), distance walked.
"""

from __future__ import annotations

import numpy as np

from loco.experiments.base import Experiment, no_disturbances

TOSS_X_M = 0.9
#: Base above the platform's top (m): the nominal stance's feet just clear it.
TOSS_HEIGHT_M = 0.31
TOSS_SPEED_RANGE_MPS = (0.2, 0.5)
TOSS_YAW_RAD = 0.2


def toss_state(sim, speed_mps: float, yaw_rad: float):
    """In the air past the edge, feet at the platform's height, moving at ``speed_mps``
    (m/s) along the heading ``yaw_rad`` (rad), which is also the trunk's yaw."""
    speed, yaw = float(speed_mps), float(yaw_rad)
    return sim.named_state(
        "airborne",
        height_m=TOSS_HEIGHT_M,
        base_xy_m=(TOSS_X_M, 0.0),
        rpy_rad=(0.0, 0.0, yaw),
        velocity_world_mps=(speed * np.cos(yaw), speed * np.sin(yaw), 0.0),
    )


def toss(sim, rng: np.random.Generator):
    speed = float(rng.uniform(*TOSS_SPEED_RANGE_MPS))
    return toss_state(sim, speed, float(rng.uniform(-TOSS_YAW_RAD, TOSS_YAW_RAD)))


EXPERIMENT = Experiment(
    name="ledge",
    arena="ledge",
    command="walk",  # the robot's nominal command
    duration_s=8.0,
    start=toss,
    disturbances=no_disturbances,
    description=__doc__,
)
