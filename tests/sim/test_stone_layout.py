"""An explicit stone layout (:class:`sim.arenas.Stone`): built and placed as given."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mp_ompl.errors import OutOfRangeError
from sim import QuadrupedSim
from sim.arenas import Stone, StonesArena

LAYOUT = (
    Stone(centre_xy_m=(0.0, 0.13), half_size_m=(0.3, 0.05, 0.015)),
    Stone(centre_xy_m=(0.6, -0.1), half_size_m=(0.04, 0.06, 0.03), yaw_rad=0.4),
)


def _yaw_rad(quat_wxyz: np.ndarray) -> float:
    w, x, y, z = quat_wxyz
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def test_an_explicit_layout_is_built_and_placed_as_given_whatever_the_seed() -> None:
    arena = StonesArena(stones=LAYOUT)
    assert arena.n_stones == 2
    for seed in (0, 7):
        sim = QuadrupedSim(arena, seed)
        for reset in range(2):
            if reset:
                sim.reset()  # a new episode draws nothing: the stones go back in place
            pos = arena.stone_positions_m(sim.physics)
            for i, (name, stone) in enumerate(zip(arena.stone_names(), LAYOUT, strict=True)):
                np.testing.assert_allclose(sim.model.geom(name).size, stone.half_size_m)
                np.testing.assert_allclose(pos[i, :2], stone.centre_xy_m, atol=1e-12)
                assert pos[i, 2] == pytest.approx(0.5 * stone.top_m)  # flat on the floor
                quat = sim.data.xquat[sim.model.body(name).id]
                assert _yaw_rad(quat) == pytest.approx(stone.yaw_rad, abs=1e-9)
    second = {"centre_xy_m": [0.6, -0.1], "half_size_m": [0.04, 0.06, 0.03], "yaw_rad": 0.4}
    assert arena.describe()["stones"][1] == second


def test_explicit_stones_stay_put_until_touched() -> None:
    away = tuple(Stone((s.centre_xy_m[0] + 1.0, s.centre_xy_m[1]), s.half_size_m) for s in LAYOUT)
    arena = StonesArena(stones=away)
    sim = QuadrupedSim(arena, 0, initial_state="lying")  # the robot lies clear of both stones
    before = arena.stone_positions_m(sim.physics)
    for _ in range(300):
        sim.step(np.zeros(12))
    # (they sink by the floor contact's softness, a fraction of a millimetre)
    np.testing.assert_allclose(arena.stone_positions_m(sim.physics), before, atol=5e-4)


def test_stone_corners_follow_its_yaw() -> None:
    stone = Stone(centre_xy_m=(1.0, 2.0), half_size_m=(0.2, 0.1, 0.01), yaw_rad=math.pi / 2)
    corners = stone.corners_xy_m()
    np.testing.assert_allclose(np.ptp(corners[:, 0]), 0.2, atol=1e-12)  # x extent: 2 · 0.1
    np.testing.assert_allclose(np.ptp(corners[:, 1]), 0.4, atol=1e-12)
    np.testing.assert_allclose(corners.mean(axis=0), [1.0, 2.0], atol=1e-12)


#: A valid stone's fields; each bad case below overrides one.
GOOD = {"centre_xy_m": (0.0, 0.0), "half_size_m": (0.1, 0.1, 0.01), "yaw_rad": 0.0}


@pytest.mark.parametrize(
    ("override", "field"),
    [
        ({"centre_xy_m": (0.0,)}, "centre_xy_m"),
        ({"centre_xy_m": (0.0, math.nan)}, "centre_xy_m"),
        ({"centre_xy_m": "xy"}, "centre_xy_m"),
        ({"centre_xy_m": (12.0, 0.0)}, "centre_xy_m"),
        ({"half_size_m": (0.1, 0.1)}, "half_size_m"),
        ({"half_size_m": (0.1, -0.1, 0.01)}, "half_size_m[0:2]"),
        ({"half_size_m": (0.1, 0.1, 0.2)}, "half_size_m[2]"),
        ({"yaw_rad": math.inf}, "yaw_rad"),
    ],
)
def test_a_bad_stone_names_its_field(override: dict, field: str) -> None:
    with pytest.raises(OutOfRangeError) as info:
        Stone(**{**GOOD, **override})
    assert info.value.field == field


def test_a_bad_layout_names_the_stone() -> None:
    a = Stone(centre_xy_m=(0.0, 0.0), half_size_m=(0.1, 0.1, 0.01))
    touching = Stone(centre_xy_m=(0.15, 0.15), half_size_m=(0.1, 0.1, 0.01), yaw_rad=0.3)
    with pytest.raises(OutOfRangeError, match=r"stones\[1\]\.centre_xy_m.*stones\[0\]"):
        StonesArena(stones=(a, touching))
    beside = Stone(centre_xy_m=(0.2, 0.0), half_size_m=(0.09, 0.1, 0.01))  # 1 cm apart
    assert StonesArena(stones=[a, beside]).stones == (a, beside)
    with pytest.raises(OutOfRangeError, match="stones"):
        StonesArena(stones=())
    with pytest.raises(OutOfRangeError, match=r"stones\[0\]"):
        StonesArena(stones=((0.0, 0.0),))
