"""State sets: membership, margins, and NumPy/CasADi agreement."""

import casadi as ca
import numpy as np
import pytest

from mp_ompl import CASADI
from mp_ompl.errors import OutOfRangeError
from mp_ompl.sets import Ball, Box, Everywhere, Intersection

RNG = np.random.default_rng(3)


def test_ball_margin_is_distance_to_first_order():
    ball = Ball((1.0, 0.0), 0.5)
    assert ball.contains(np.array([1.2, 0.1]), np.empty(0))
    assert not ball.contains(np.array([1.6, 0.0]), np.empty(0))
    # Just outside by 1e-3 m: margin ≈ -1e-3.
    assert ball.margin(np.array([1.501, 0.0]), np.empty(0)) == pytest.approx(-1e-3, rel=1e-2)


def test_ball_center_follows_arguments():
    ball = Ball(lambda xi, ops: ops.vector([xi[0]]), 0.25, dims=(0,))
    assert ball.contains(np.array([2.1, 9.0]), np.array([2.0]))
    assert not ball.contains(np.array([2.1, 9.0]), np.array([1.5]))
    assert not ball.excludes_for_all_args(np.array([5.0, 0.0]))  # unknown for moving centres


def test_box_margins_and_open_sides():
    box = Box((0.0, -np.inf), (1.0, 2.0))
    assert box.n_margins == 3
    np.testing.assert_allclose(box.margins(np.array([0.25, 1.5]), np.empty(0)), [0.25, 0.75, 0.5])
    assert box.margin(np.array([0.25, 1.5]), np.empty(0)) == pytest.approx(0.25)
    assert box.excludes_for_all_args(np.array([2.0, 0.0]))


def test_box_rejects_low_above_high():
    with pytest.raises(OutOfRangeError, match=r"^low\[1\]=3\.0 not in \(-inf, high\[1\]=2\]$"):
        Box((0.0, 3.0), (1.0, 2.0))


def test_ball_rejects_bad_radius():
    with pytest.raises(OutOfRangeError, match=r"^radius=0\.0 not in \(0, inf\)$"):
        Ball((0.0,), 0.0)


def test_everywhere_and_intersection():
    inter = Intersection(Everywhere(), Box((0.0,), (1.0,)), Ball((0.5,), 0.2))
    assert inter.n_margins == 3
    assert inter.contains(np.array([0.5]), np.empty(0))
    assert not inter.contains(np.array([0.9]), np.empty(0))
    assert Everywhere().margin(np.zeros(3), np.empty(0)) == float("inf")


@pytest.mark.parametrize(
    "state_set",
    [
        Ball((0.3, -0.2, 0.1), 0.7),
        Ball(lambda xi, ops: ops.vector([xi[0], 2 * xi[0]]), 0.4, dims=(0, 2)),
        Box((-1.0, 0.0), (1.0, np.inf), dims=(1, 2)),
        Intersection(Ball((0.0, 0.0, 0.0), 1.0), Box((-0.5,), (0.5,), dims=(0,))),
    ],
)
def test_numpy_and_casadi_margins_agree(state_set):
    x_sym = ca.SX.sym("x", 3)
    xi_sym = ca.SX.sym("xi", 1)
    fn = ca.Function("m", [x_sym, xi_sym], [state_set.margins(x_sym, xi_sym, CASADI)])
    for _ in range(20):
        x = RNG.uniform(-1.5, 1.5, 3)
        xi = RNG.uniform(-1, 1, 1)
        np.testing.assert_allclose(
            np.asarray(fn(x, xi)).ravel(), state_set.margins(x, xi), atol=1e-12
        )
        assert state_set.margin(x, xi) == pytest.approx(min(state_set.margins(x, xi)))
