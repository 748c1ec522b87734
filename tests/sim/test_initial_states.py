"""The named initial states are what they claim to be."""

from __future__ import annotations

import numpy as np
import pytest

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from robots import A1
from sim import (
    INITIAL_STATES,
    QuadrupedSim,
    airborne_state,
    initial_state,
    lying_state,
    standing_state,
    supine_state,
)
from sim.initial_states import STANDING_PENETRATION_M


def lowest_geom_points_m(sim: QuadrupedSim) -> dict[str, float]:
    """Lowest point (world z, m) of each robot collision geom, exact for box/sphere/cylinder."""
    model, data = sim.model, sim.data
    lowest = {}
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == 0:
            continue
        rot = data.geom_xmat[g].reshape(3, 3)
        z, size, kind = data.geom_xpos[g][2], model.geom_size[g], model.geom_type[g]
        if kind == 6:  # box
            low = z - np.abs(rot[2]) @ size
        elif kind == 2:  # sphere
            low = z - size[0]
        else:  # cylinder along its local z
            c = abs(rot[2, 2])
            low = z - c * size[1] - size[0] * np.sqrt(max(0.0, 1.0 - c * c))
        lowest[model.geom(g).name] = float(low)
    return lowest


def within_limits(q: np.ndarray) -> bool:
    limits = A1.joint_limits()
    return bool(np.all(q[7:] >= limits.lower_rad) and np.all(q[7:] <= limits.upper_rad))


def test_standing_feet_touch_flat_ground_at_nominal_height() -> None:
    q, v = standing_state()
    assert 0.25 <= q[2] <= 0.30
    assert within_limits(q) and np.all(v == 0.0)
    sim = QuadrupedSim("flat", 0, initial_state=(q, v))
    depth = STANDING_PENETRATION_M
    np.testing.assert_allclose(sim.foot_pos_world[:, 2], A1.foot_radius_m() - depth, atol=1e-12)
    lowest = lowest_geom_points_m(sim)
    assert min(lowest.values()) == pytest.approx(-depth, abs=1e-12)
    assert all(z > 0.05 for name, z in lowest.items() if not name.endswith(("foot", "calf")))
    assert sim.foot_contacts.all() and not sim.fell


def test_lying_trunk_rests_on_the_ground_legs_above_it() -> None:
    q, v = lying_state()
    assert within_limits(q) and np.all(v == 0.0)
    sim = QuadrupedSim("flat", 0, initial_state="lying")
    lowest = lowest_geom_points_m(sim)
    assert lowest["trunk"] == pytest.approx(0.0, abs=1e-12)
    legs = [z for name, z in lowest.items() if name != "trunk"]
    assert min(legs) >= 0.0
    assert min(legs) < 0.005  # folded legs lie on the ground too (within 5 mm)
    assert sim.has_fallen and sim.fall_time_s == 0.0
    # Nearly at rest without torque: joints move less than 0.05 rad in 1 s.
    for _ in range(1000):
        sim.step_passive()
    assert np.abs(sim.q[7:] - q[7:]).max() < 0.05
    assert sim.mujoco_warnings == 0


def test_airborne_pose_and_world_velocity() -> None:
    q, v = airborne_state(height_m=0.5, velocity_world_mps=(1.0, 0.0, 0.0), rpy_rad=(0, 0, np.pi))
    assert q[2] == 0.5 and within_limits(q)
    np.testing.assert_allclose(v[0:3], [-1.0, 0.0, 0.0], atol=1e-12)  # yawed 180 deg
    sim = QuadrupedSim("flat", 0, initial_state=(q, v))
    assert float(sim.foot_pos_world[:, 2].min()) > 0.2
    assert sim.foot_contacts.tolist() == [False] * 4


def test_supine_lies_on_its_back_and_settles_there() -> None:
    sim = QuadrupedSim("flat", 0, initial_state="supine")
    for _ in range(500):
        sim.step_passive()
    up = 1.0 - 2.0 * (sim.q[3] ** 2 + sim.q[4] ** 2)  # world z of the trunk's z axis
    assert up < -0.95  # still on its back after 0.5 s unactuated
    assert sim.foot_contacts.tolist() == [False] * 4
    assert float(np.linalg.norm(sim.v[:6])) < 0.05
    with pytest.raises(OutOfRangeError, match=r"^roll_offset_rad=2\.0 not in \[-pi/2, pi/2\]"):
        supine_state(roll_offset_rad=2.0)


def test_airborne_too_low_is_rejected() -> None:
    with pytest.raises(OutOfRangeError, match=r"^height_m=0\.1 not in \[0\.2686"):
        airborne_state(height_m=0.1)


def test_named_lookup_and_arena_spawn_height() -> None:
    assert set(INITIAL_STATES) == {"lying", "supine", "standing", "airborne"}
    np.testing.assert_array_equal(initial_state("standing").q, standing_state().q)
    ledge = QuadrupedSim("ledge", 0, initial_state="standing")
    assert ledge.q[2] == pytest.approx(0.5 + standing_state().q[2], abs=1e-12)
    feet_z = 0.5 + A1.foot_radius_m() - STANDING_PENETRATION_M
    np.testing.assert_allclose(ledge.foot_pos_world[:, 2], feet_z, atol=1e-12)
    with pytest.raises(
        UnknownNameError,
        match=r"^initial state='sitting' not in \{standing, lying, supine, airborne\}$",
    ):
        initial_state("sitting")
