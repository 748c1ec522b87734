"""kick-stand: command Stand(h = 0.25 m); three horizontal trunk kicks of increasing size
(seeded directions) at t = 2, 6 and 10 s; 15 s in all.

Sizes 6, 11 and 17 N·s, chosen from the kick-stand campaign (12 directions per size, one
trial each, lockstep). Small kicks Stand absorbs without a transition. At 17 N·s the
response depends on the direction: pushed lengthwise Stand absorbs it or leaves its C
with no S holding the state and goes through Land (or Land, Lie) back to Stand; pushed
sideways the capture point lands outside the feet and the executive's stepping reflex
(:mod:`loco.step_reflex`) walks in place before Stand again — the paper's third
response, though here from a reflex, not a plan. So the first two kicks are absorbed and
the third gives the other responses, seed by seed; no size makes the response a planned
transition every time.

Success: at the end Stand(0.25, 0, 0, 0) is active (>= 1 s) and converged: over the last
1 s no fall, the mean height is within 0.03 m of 0.25 m and the mean tilt below 0.1 rad
(the share of the window in Stand's S is reported). Reported per kick: the
primitives passed through until the next kick; falls; time from the last kick to the
final Stand (recover_s).
"""

from __future__ import annotations

import numpy as np

from loco.experiments.base import Experiment

KICK_TIMES_S = (2.0, 6.0, 10.0)
KICK_IMPULSES_NS = (6.0, 11.0, 17.0)
KICK_DURATION_S = 0.01


def kicks(rng: np.random.Generator) -> tuple:
    from sim import TrunkKick

    out = []
    for t, size in zip(KICK_TIMES_S, KICK_IMPULSES_NS, strict=True):
        heading = float(rng.uniform(-np.pi, np.pi))
        impulse = size * np.array([np.cos(heading), np.sin(heading), 0.0])
        out.append(TrunkKick(impulse_ns=impulse, start_s=t, duration_s=KICK_DURATION_S))
    return tuple(out)


EXPERIMENT = Experiment(
    name="kick-stand",
    arena="flat",
    command="stand",  # the robot's nominal command
    duration_s=15.0,
    start=lambda sim, rng: sim.named_state("standing"),
    disturbances=kicks,
    description=__doc__,
)
