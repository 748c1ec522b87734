"""The stepping reflex's capture point and the footholds the contact condition uses."""

import math

import numpy as np
import pytest

from loco.ground import GroundEstimate
from loco.step_reflex import capture_point_margin_m, tilt_rad

# Feet of a standing A1 about a base at the origin, 0.25 m up (a 0.37 x 0.26 m box).
FEET = np.array(
    [[0.18, -0.13, 0.02], [0.18, 0.13, 0.02], [-0.19, -0.13, 0.02], [-0.19, 0.13, 0.02]]
)


def _state(yaw_rad=0.0, v_body=(0.0, 0.0, 0.0)):
    q = np.zeros(19)
    q[2] = 0.25
    q[5], q[6] = math.sin(yaw_rad / 2), math.cos(yaw_rad / 2)  # quaternion xyzw
    v = np.zeros(18)
    v[:3] = v_body
    return q, v


def test_at_rest_the_capture_point_is_the_base_inside_the_feet():
    q, v = _state()
    assert capture_point_margin_m(q, v, FEET, 0.0) == pytest.approx(0.13)  # the nearer side


def test_a_sideways_push_moves_the_capture_point_by_v_sqrt_z_over_g():
    q, v = _state(v_body=(0.0, 1.0, 0.0))
    offset = 1.0 * math.sqrt(0.25 / 9.81)  # 0.160 m: the linear inverted pendulum's
    assert capture_point_margin_m(q, v, FEET, 0.0) == pytest.approx(0.13 - offset)
    q, v = _state(v_body=(0.0, 1.2, 0.0))  # ~17 N·s sideways on the 12.5 kg A1: the reflex
    assert capture_point_margin_m(q, v, FEET, 0.0) < -0.03
    q, v = _state(v_body=(1.0, 0.0, 0.0))  # the same speed lengthwise stays inside
    assert capture_point_margin_m(q, v, FEET, 0.0) == pytest.approx(0.18 - offset)


def test_the_margin_is_taken_in_the_heading_frame():
    # Turned 90°: a body-frame sideways velocity is world -x; the feet turn with the robot.
    yaw = math.pi / 2
    q, v = _state(yaw, (0.0, 1.0, 0.0))
    c, s = math.cos(yaw), math.sin(yaw)
    feet = FEET.copy()
    feet[:, 0], feet[:, 1] = c * FEET[:, 0] - s * FEET[:, 1], s * FEET[:, 0] + c * FEET[:, 1]
    assert capture_point_margin_m(q, v, feet, 0.0) == pytest.approx(
        0.13 - math.sqrt(0.25 / 9.81), abs=1e-12
    )
    assert tilt_rad(q) == pytest.approx(0.0)


def test_footholds_keep_a_foot_that_slid_off_a_stone_below_the_highest_one():
    g = GroundEstimate(0.0, 0.02)
    feet = FEET.copy()
    feet[:, 2] = 0.02
    feet[1, 2] = 0.02 + 0.05  # front-left on a 5 cm stone
    assert g.update(np.ones(4, bool), feet) == pytest.approx(0.05)
    feet[1, 2] = 0.02 + 0.03  # it slid off and hangs 3 cm up, out of contact
    contacts = np.array([True, False, True, True])
    assert g.update(contacts, feet) == pytest.approx(0.0)  # the feet still down
    assert g.foothold_top_m == pytest.approx(0.05)  # the stone it stood on
    feet[1, 2] = 0.02
    assert g.update(np.ones(4, bool), feet) == pytest.approx(0.0)
    assert g.foothold_top_m == pytest.approx(0.0)  # on flat ground the two agree
