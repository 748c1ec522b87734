"""A missed hand-over, built directly: Land settles the robot tilted on a stone.

The robot is dropped from just above a stone that lies under its left feet. Land catches
it and settles it, feet on the stone and on the floor, with the trunk tilted beyond the
tilt face of every identified S but Land's: Land → Walk is due and Walk's S never holds.
The executive must find the hand-over missed, bar Land from the first step of the plans it
asks for from then on, and, with no path and the robot at rest, make the hand-over anyway.

The stone's height comes from the A1's geometry and the identified S files, so the
scenario follows a re-identification or a new stone draw instead of relying on one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from control.model import Robot
from control.primitives import StandPrimitive, WalkPrimitive
from control.primitives.base import rest_floor
from loco.executive import Command, ExecutiveConfig
from loco.experiments.base import Experiment, no_disturbances
from loco.run import ExperimentResult, run_experiment
from loco.step_reflex import tilt_rad
from sim.arenas import Stone, StonesArena
from sim.initial_states import airborne_min_height_m

#: How far past the widest non-Land tilt face the stance's feet are to tilt the trunk (rad).
TILT_MARGIN_RAD = math.radians(2.0)
#: The stone's half length along x (m): it runs under both left feet with room to spare.
STONE_HALF_LENGTH_M = 0.3
#: The stone's half width (m): the feet land on it, well inside its edges.
STONE_HALF_WIDTH_M = 0.05
#: Drop height of the lowest foot above the stone's top (m).
DROP_CLEARANCE_M = 0.02
#: Long enough for a later hand-over (Land's Δt is the plan's) plus the wait and a walk.
DURATION_S = 9.0
WALK = Command("walk", (0.25, 0.2, 0.0, 0.0))
#: Robot "at rest" for the tilt check: base speed below this (m/s).
REST_SPEED_MPS = 0.02


def tilt_face_rad(primitive) -> float:
    """The upper tilt face (rad) of a primitive's identified S, as the executive loads it."""
    versine = rest_floor(primitive.identification).region.upper[0]
    return math.acos(1.0 - versine)


def stone_height_m(stance_tilt_rad: float) -> float:
    """Height (m) of a stone under the left feet that tilts the line through the left and
    right feet of the A1's nominal stance by ``stance_tilt_rad``: the feet stand under the
    thigh joints, ``track`` apart across the trunk, so h = track · sin θ. (Land's feet are
    compliant springs held by friction where they touched down, so the trunk settles at
    least this tilted.)"""
    feet = Robot().geometry.nominal_feet_base  # (FL, FR, RL, RR) xy, base frame
    track_m = float(feet[0, 1] - feet[1, 1])
    return track_m * math.sin(stance_tilt_rad)


def roll_rad(q: np.ndarray) -> float:
    """The trunk's roll (rad, > 0: left side up) of q (19,) (quaternion xyzw)."""
    x, y, z, w = q[3:7]
    return math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))


def tilted_landing(config: ExecutiveConfig | None = None) -> tuple[ExperimentResult, dict]:
    """The drop onto the stone, run in lockstep with ``config`` (default: the executive's),
    and {"faces_rad": Walk's and Stand's tilt faces, "stone_height_m": the stone's height}."""
    faces = {"walk": tilt_face_rad(WalkPrimitive(0.0)), "stand": tilt_face_rad(StandPrimitive(0.0))}
    height_m = stone_height_m(max(faces.values()) + TILT_MARGIN_RAD)
    left_y_m = float(Robot().geometry.nominal_feet_base[0, 1])
    stone = Stone(
        centre_xy_m=(0.0, left_y_m),
        half_size_m=(STONE_HALF_LENGTH_M, STONE_HALF_WIDTH_M, 0.5 * height_m),
    )
    drop_m = airborne_min_height_m() + height_m + DROP_CLEARANCE_M
    exp = Experiment(
        name="tilted-landing",
        arena=StonesArena(stones=(stone,)),
        command=WALK,
        duration_s=DURATION_S,
        start=lambda sim, rng: sim.named_state("airborne", height_m=drop_m),
        disturbances=no_disturbances,
        description=__doc__,
    )
    result = run_experiment(exp, 0, mode="lockstep", config=config, progress=False)
    return result, {"faces_rad": faces, "stone_height_m": height_m}


def _tick(r: ExperimentResult, t_s: float) -> int:
    return int(np.searchsorted(r.log.t_s, t_s - 1e-9))


def test_a_missed_hand_over_is_not_planned_again_from_the_same_primitive():
    r, info = tilted_landing()
    faces = info["faces_rad"]
    events = r.events
    missed_at = [i for i, e in enumerate(events) if e["type"] == "missed_handover"]
    assert missed_at, [e for e in events if e["type"] not in ("replan_request", "result")]
    i = missed_at[0]
    missed = events[i]
    assert (missed["primitive"], missed["next"]) == ("land", "walk")
    due_at = [e["t_s"] for e in events[:i] if e["type"] == "next_not_in_S"]
    assert due_at and events[i]["t_s"] > due_at[-1]
    due = due_at[-1]
    assert missed["t_s"] - due == pytest.approx(0.5, abs=2e-3)
    after = events[i + 1 :]
    until = next((e["t_s"] for e in after if e["type"] == "switch"), math.inf)
    # The robot is at rest on the stone, tilted beyond Walk's (and Stand's) tilt face, from
    # the missed hand-over to the switch.
    lo, hi = _tick(r, missed["t_s"]), _tick(r, until)
    tilt = np.array([tilt_rad(q) for q in r.log.q[lo:hi]])
    speed = np.linalg.norm(r.log.v[lo:hi, :3], axis=1)
    assert (r.log.active[lo:hi] == r.log.active[lo]).all()  # Land throughout
    assert speed.max() < REST_SPEED_MPS, speed.max()
    assert tilt.min() > max(faces.values()), (np.degrees(tilt.min()), faces)
    assert roll_rad(r.log.q[lo]) > 0.9 * tilt[0]  # it leans off the stone under its left feet
    # Every request from then on bars Land from the first step, and no path starting with
    # Land is taken: only Land's S holds the robot there, so each search proves it has no
    # path rather than running to its time limit.
    requests = [e for e in after if e["type"] == "replan_request" and e["t_s"] < until]
    assert requests and all(e.get("barred") == ["land"] for e in requests)
    barred_ids = {e["request_id"] for e in requests}
    taken = [e for e in after if e["type"] == "result" and e["request_id"] in barred_ids]
    assert taken and all(e["primitives"][:1] != ["land"] for e in taken), taken
    assert all(e["status"] == "infeasible" for e in taken), taken
    # With no path for ExecutiveConfig.forced_handover_s more, the robot at rest and in
    # Walk's C, the hand-over is made anyway (uncertified) and Walk carries the robot off.
    forced = [e for e in after if e["type"] == "forced_handover"]
    assert forced, r.timeline
    forced = forced[0]
    cfg = ExecutiveConfig()
    assert forced["t_s"] == pytest.approx(until)
    assert forced["t_s"] - due >= cfg.missed_handover_s + cfg.forced_handover_s - 2e-3
    switch = next(e for e in after if e["type"] == "switch")
    assert switch["primitive"] == "walk" and "outside S" in switch["reason"]
    assert not switch["certified"]
    assert r.success, r.timeline
    assert r.timeline[-1]["primitive"] == "walk"
    assert r.distance_m > 0.2  # it walked off the stone
    assert tilt_rad(r.log.q[-1]) < faces["walk"] + TILT_MARGIN_RAD
