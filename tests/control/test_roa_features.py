"""The features S is fitted over: the leg fold Land's S needs, against the robot's poses."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from control.model import default_robot
from control.primitives import PRIMITIVES
from control.roa_features import LEG_FOLD_INDEX, LEG_FOLD_NAME, QuadrupedRoaFeatures
from mp_ompl.identify import IdentifiedRoa
from mp_ompl.ops import CASADI
from robots import A1
from sim.initial_states import lying_state, standing_state

NO_ARGS = np.zeros(0)


def _fold(x: np.ndarray) -> float:
    return float(
        QuadrupedRoaFeatures(default_robot(), "t", 0.0, False, True).numeric(x, NO_ARGS)[-1]
    )


def _flat_x(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.concatenate([q, v])


#: A five-feature Land file (identified without the leg fold).
FIVE = Path(__file__).parents[2] / "docs" / "roa" / "land-grow-seed1.json"


def test_the_data_file_decides_whether_s_reads_the_leg_fold():
    folded = PRIMITIVES["land"]()  # the installed file: six features
    assert PRIMITIVES["land"](identified=False).roa_features().dim == 5
    assert PRIMITIVES["land"](identified=False).roa_features(True).dim == 6
    five = PRIMITIVES["land"](identified=IdentifiedRoa.load(FIVE))
    assert LEG_FOLD_NAME not in five.roa_features().names
    f = folded.roa_features()
    assert f.feature_id == "a1.land.roa.v2" and f.names.index(LEG_FOLD_NAME) == LEG_FOLD_INDEX
    # A collapsed robot at rest on its belly: in S with its feet beside the trunk, out of
    # it with a rear thigh swung back over the trunk; the five-feature S cannot tell.
    q, v = lying_state(folded_rad=A1.lying_rad)
    lying = np.concatenate([q, v])
    over = lying.copy()
    over[7 + 3 * 3 + 1] = 3.3  # RR thigh
    assert folded.safe_roa.contains(lying, NO_ARGS)
    assert not folded.safe_roa.contains(over, NO_ARGS)
    assert five.safe_roa.contains(over, NO_ARGS) and five.safe_roa.contains(lying, NO_ARGS)


def test_the_leg_fold_is_how_high_the_highest_foot_is_above_its_hip():
    robot = default_robot()
    g = robot.geometry
    q, v = standing_state()
    x = _flat_x(q, v)
    # Standing: every foot hangs under its hip, about the stance height down.
    thigh, calf = q[8], q[9]
    below_m = g.thigh_length_m * np.cos(thigh) + g.calf_length_m * np.cos(thigh + calf)
    assert _fold(x) == pytest.approx(-below_m, abs=2e-3)  # the smooth max: within 1.5 mm
    assert -0.3 < _fold(x) < -0.2
    # Lying on the belly: the folded feet sit beside the trunk, 8-9 cm under the hips.
    ql, vl = lying_state(folded_rad=A1.lying_rad)
    assert _fold(_flat_x(ql, vl)) == pytest.approx(-0.0856, abs=2e-3)
    # One rear thigh swung back over the trunk (as a fall leaves it): that foot is above
    # its hip, and the feature follows the highest foot, not the mean.
    folded = x.copy()
    folded[7 + 3 * 3 + 1] = 3.3  # RR thigh
    assert _fold(folded) > 0.0


def test_the_leg_fold_is_the_same_in_numpy_and_casadi():
    f = PRIMITIVES["land"](identified=False).roa_features(True)
    robot = default_robot()
    sym = ca.SX.sym("x", robot.nx)
    fn = ca.Function("phi", [sym], [f(sym, ca.SX.sym("xi", 0), CASADI)])
    rng = np.random.default_rng(4)
    q, v = standing_state()
    for _ in range(5):
        x = _flat_x(q, v) + np.concatenate(
            [np.zeros(7), rng.normal(0, 0.5, 12), rng.normal(0, 1, 18)]
        )
        np.testing.assert_allclose(np.asarray(fn(x)).ravel(), f.numeric(x, NO_ARGS), atol=1e-12)
