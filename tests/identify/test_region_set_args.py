"""An identified S whose features partly read ξ: when no ξ can bring a state back in.

The planner proves a problem infeasible when every primitive's S excludes the start for
all ξ. Walk's speed is measured about its command, so its S depends on ξ; its tilt does
not, and a tilt face alone can rule a start out.
"""

from __future__ import annotations

import numpy as np

from mp_ompl.identify.features import CoordinateFeatures, FeatureMap
from mp_ompl.identify.region import FeatureRegion, RegionUnion
from mp_ompl.identify.region_set import RegionSet
from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.tube import ExitTube


class LeanAndSpeed(FeatureMap):
    """φ(x, ξ) = (x[0], x[1] − ξ[0]): a lean (ξ-free) and a speed about a command."""

    def __init__(self, lean_free: bool = True) -> None:
        self._init("toy.lean-speed", ("lean", "speed_error"), ("rad", "m/s"))
        self._lean_free = lean_free

    def __call__(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        return ops.vector([x[0], x[1] - xi[0]]) if ops.symbolic else np.array([x[0], x[1] - xi[0]])

    def values_without_args(self, x: np.ndarray) -> np.ndarray:
        return np.array([x[0] if self._lean_free else np.nan, np.nan])


BOX = FeatureRegion("box", (0.0, 0.0), (0.1, 0.5), (0.2, 0.5))  # lean in [-0.1, 0.2]
COMMANDS = np.linspace(-3.0, 3.0, 61)  # ξ[0] (m/s), a grid over any Ξ a user might pick


def _enters_for_some_command(s: RegionSet, x: np.ndarray) -> bool:
    return any(s.margin(x, np.array([c])) >= 0.0 for c in COMMANDS)


def test_a_lean_face_excludes_a_start_for_every_command():
    s = RegionSet(LeanAndSpeed(), BOX)
    assert s.depends_on_args
    leaning = np.array([0.3, 1.0])
    assert s.excludes_for_all_args(leaning)
    assert not _enters_for_some_command(s, leaning)
    # Only the speed is off: a command of 1 m/s brings it in, so nothing is claimed.
    upright_fast = np.array([0.0, 1.0])
    assert not s.excludes_for_all_args(upright_fast)
    assert s.contains(upright_fast, np.array([1.0]))


def test_the_claim_is_sound_on_random_starts():
    rng = np.random.default_rng(3)
    s = RegionSet(LeanAndSpeed(), BOX)
    claimed = 0
    for x in rng.uniform(-0.5, 0.5, size=(400, 2)) * (1.0, 4.0):
        if s.excludes_for_all_args(x):
            claimed += 1
            assert not _enters_for_some_command(s, x)
    assert claimed > 100  # the test exercises the claim (lean outside in about 60 %)


def test_every_member_of_a_union_must_exclude():
    other = FeatureRegion("box", (0.5, 0.0), (0.1, 0.5), (0.1, 0.5))  # lean in [0.4, 0.6]
    s = RegionSet(LeanAndSpeed(), RegionUnion((BOX, other)))
    assert s.excludes_for_all_args(np.array([0.3, 0.0]))  # between the two modes
    assert not s.excludes_for_all_args(np.array([0.5, 0.0]))  # in the second mode's lean
    round_ = FeatureRegion("ellipsoid", (0.5, 0.0), (0.1, 0.5), (0.1, 0.5))
    # An ellipsoid couples the lean to the speed: unknown, so never claimed.
    assert not RegionSet(LeanAndSpeed(), RegionUnion((BOX, round_))).excludes_for_all_args(
        np.array([0.3, 0.0])
    )


def test_a_tube_narrows_the_faces_the_claim_reads():
    tube = ExitTube(("lean", "speed_error"), (0.05, 0.0), (0.05, 0.0), quantile=0.95, n_runs=20)
    x = np.array([0.18, 0.0])  # inside the box's lean [-0.1, 0.2], not its [-0.05, 0.15]
    assert not RegionSet(LeanAndSpeed(), BOX).excludes_for_all_args(x)
    assert RegionSet(LeanAndSpeed(), BOX, tube).excludes_for_all_args(x)


def test_maps_without_free_features_claim_nothing_and_free_maps_claim_as_before():
    assert not RegionSet(LeanAndSpeed(lean_free=False), BOX).excludes_for_all_args(
        np.array([0.3, 0.0])
    )
    coords = CoordinateFeatures((0, 1), ("a", "b"))
    np.testing.assert_array_equal(coords.values_without_args(np.array([0.3, 0.0])), [0.3, 0.0])
    s = RegionSet(coords, BOX)
    assert s.excludes_for_all_args(np.array([0.3, 0.0]))
    assert not s.excludes_for_all_args(np.array([0.0, 0.0]))
