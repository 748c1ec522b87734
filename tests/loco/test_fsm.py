"""The state-machine baseline's transitions, on scripted states (no simulator)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from loco.baselines.fsm import (
    AIRBORNE_S,
    FOLD_HOLD_S,
    SETTLE_S,
    STAND_UP_S,
    Mode,
    RecoveryStateMachine,
)
from sim.initial_states import standing_state

FEET = np.ones(4, dtype=bool)
NO_FEET = np.zeros(4, dtype=bool)


def _tilted(roll_rad: float = 0.0, pitch_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    st = standing_state()
    q = st.q.copy()
    cr, sr = math.cos(roll_rad / 2), math.sin(roll_rad / 2)
    cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
    q[3:7] = (sr * cp, cr * sp, -sr * sp, cr * cp)  # xyzw of Ry(pitch) Rx(roll)
    return q, st.v.copy()


@pytest.fixture()
def fsm() -> RecoveryStateMachine:
    machine = RecoveryStateMachine("walk", (0.25, 0.2, 0.0, 0.0))
    q, v = _tilted()
    machine.reset(q, v, 0.0)
    return machine


def _run(machine, q, v, contacts, t0_s, duration_s, dt_s=0.001):
    t = t0_s
    for _ in range(round(duration_s / dt_s)):
        machine.compute(q, v, contacts, t)
        t += dt_s
    return t


def test_upright_start_runs_the_command(fsm):
    assert fsm.mode is Mode.COMMAND and fsm.active == "walk"


@pytest.mark.parametrize(
    ("roll", "pitch", "mode"),
    [(0.45, 0.0, Mode.COMMAND), (0.51, 0.0, Mode.FOLD), (0.0, -0.51, Mode.FOLD)],
)
def test_the_cheetah_orientation_check_starts_the_recovery(fsm, roll, pitch, mode):
    q, v = _tilted(roll, pitch)
    fsm.compute(q, v, FEET, 0.001)
    assert fsm.mode is mode


def test_past_sixty_degrees_goes_passive_like_unitree_guide(fsm):
    q, v = _tilted(math.radians(61.0))
    tau = fsm.compute(q, v, FEET, 0.001)
    assert fsm.mode is Mode.PASSIVE
    np.testing.assert_allclose(tau, -2.0 * v[6:])  # damping
    assert "60 deg" in fsm.transitions[-1].reason


def test_airborne_goes_passive_after_the_contact_timeout(fsm):
    q, v = _tilted()
    t = _run(fsm, q, v, NO_FEET, 0.001, AIRBORNE_S - 0.002)
    assert fsm.mode is Mode.COMMAND  # a trot's flight phase is not a fall
    _run(fsm, q, v, NO_FEET, t, 0.005)
    assert fsm.mode is Mode.PASSIVE


def test_the_whole_recovery_sequence_ends_in_the_command(fsm):
    q, v = _tilted()
    t = _run(fsm, q, v, NO_FEET, 0.001, 0.1)
    assert fsm.mode is Mode.PASSIVE
    t = _run(fsm, q, v, FEET, t, SETTLE_S + 0.01)  # settled on its feet, at rest
    assert fsm.mode is Mode.FOLD and fsm.active == "lie"
    fold_s = fsm._controllers["lie"].duration_s + FOLD_HOLD_S
    t = _run(fsm, q, v, FEET, t, fold_s + 0.01)
    assert fsm.mode is Mode.STAND_UP and fsm.active == "stand"
    _run(fsm, q, v, FEET, t, STAND_UP_S + 0.01)
    assert fsm.mode is Mode.COMMAND
    assert [tr.target for tr in fsm.transitions] == [
        Mode.COMMAND,
        Mode.PASSIVE,
        Mode.FOLD,
        Mode.STAND_UP,
        Mode.COMMAND,
    ]


def test_a_moving_robot_never_settles(fsm):
    q, v = _tilted()
    t = _run(fsm, q, v, NO_FEET, 0.001, 0.1)
    moving = v.copy()
    moving[0] = 0.5
    _run(fsm, q, moving, FEET, t, 1.0)
    assert fsm.mode is Mode.PASSIVE


@pytest.mark.parametrize("feet", [NO_FEET, FEET])
def test_upside_down_at_rest_rolls_over_like_cheetah_then_folds(fsm, feet):
    q, v = _tilted()
    t = _run(fsm, q, v, NO_FEET, 0.001, 0.1)
    flipped, _ = _tilted(math.pi * 0.9)
    spinning = v.copy()
    spinning[3] = 1.5  # rad/s: still tumbling
    t = _run(fsm, flipped, spinning, feet, t, 1.0)
    assert fsm.mode is Mode.PASSIVE
    t = _run(fsm, flipped, v, feet, t, SETTLE_S - 0.01)
    assert fsm.mode is Mode.PASSIVE
    t = _run(fsm, flipped, v, feet, t, 0.02)
    assert fsm.mode is Mode.ROLL_OVER and fsm.active == "roll"
    assert "upside down" in fsm.transitions[-1].reason
    # Neither the tilt check nor the contact timeout interrupts the roll (both hold here).
    roll_s = fsm._controllers["roll"].done_s - t
    t = _run(fsm, flipped, v, NO_FEET, t, roll_s - 0.01)
    assert fsm.mode is Mode.ROLL_OVER
    t = _run(fsm, q, v, FEET, t, 0.02)  # on its belly now
    assert fsm.mode is Mode.FOLD and fsm.active == "lie"
    assert [tr.target for tr in fsm.transitions][-3:] == [
        Mode.PASSIVE,
        Mode.ROLL_OVER,
        Mode.FOLD,
    ]
