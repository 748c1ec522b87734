"""Walk's foot placement rejects a sideways push (Raibert feedback on the velocity error)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from control.kinematics import world_velocity_rows
from loco.robots import resolve_bundle
from loco.runner import run_primitive

PUSH_START_S = 1.0
PUSH_S = 1.0
PUSH_N = 40.0
AFTER_S = 0.5
IN_PLACE = {"h": 0.25, "vx": 0.0, "vy": 0.0, "wz": 0.0}


def _pushed_walk(raibert_gain_s: float | None = None) -> tuple[float, float, bool]:
    """Walk in place, pushed sideways by a steady PUSH_N for PUSH_S: (mean lateral speed
    over the push's second half, RMS lateral speed over the AFTER_S after it (m/s), fell).
    ``raibert_gain_s``: Walk's Raibert gain (s) in place of the A1's (None: the A1's)."""
    from sim import TrunkKick

    push = TrunkKick(
        impulse_ns=np.array([0.0, PUSH_N * PUSH_S, 0.0]), start_s=PUSH_START_S, duration_s=PUSH_S
    )
    r = run_primitive(
        "walk",
        IN_PLACE,
        start="standing",
        duration_s=PUSH_START_S + PUSH_S + AFTER_S,
        disturbances=(push,),
        robot=_a1_with_raibert_gain(raibert_gain_s),
    )
    t = r.log.t_s - r.log.t_s[0]
    vy = world_velocity_rows(r.log.q, r.log.v)[:, 1]
    end = PUSH_START_S + PUSH_S
    during = vy[(t >= end - PUSH_S / 2) & (t < end)]
    after = vy[t >= end]
    return float(during.mean()), float(np.sqrt(np.mean(after**2))), bool(r.fell)


def _a1_with_raibert_gain(raibert_gain_s: float | None):
    a1 = resolve_bundle(None)
    if raibert_gain_s is None:
        return a1
    walk = replace(a1.control.walk, raibert_gain_s=raibert_gain_s)
    return replace(a1, control=replace(a1.control, walk=walk))


def test_a_sideways_push_is_slowed_by_foot_placement_and_the_speed_error_shrinks():
    drift, after, fell = _pushed_walk()
    assert not fell
    assert drift > 0.05  # the push does move the robot sideways (v* = 0)
    # Once the push ends, the lateral speed error decays.
    assert after < 0.5 * drift, (after, drift)
    # Under the push, placing the swing feet along the speed error (Raibert's term) is
    # what slows the drift beyond what the stance feet's forces alone achieve: the same
    # walk with the term off drifts faster (and with its sign flipped, faster still).
    drift_off, _, fell_off = _pushed_walk(raibert_gain_s=0.0)
    assert not fell_off
    assert drift < 0.95 * drift_off, (drift, drift_off)
