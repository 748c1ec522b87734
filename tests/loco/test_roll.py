"""Roll (self-righting) in the simulator: the controller alone from seeded starts on the
back and side, then the executive and the state machine from a supine start.

A start on the back may stop on its side, which the executive rolls again (past its
``fallback_roll_tilt_rad``); pushing on the lower side instead (the wrong choice of
:func:`~control.controllers.roll.rolls_over_left`) leaves side-lying starts on their
backs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import control.controllers.roll as roll_module
from control.controllers.roll import RollController
from loco.executive import Command
from loco.experiments.base import Experiment, no_disturbances
from loco.run import run_experiment
from loco.step_reflex import tilt_rad
from sim import QuadrupedSim
from sim.initial_states import LYING_RAD, supine_state

#: A robot counts as righted when its tilt is below this at the end (rad).
RIGHTED_TILT_RAD = 0.2


def _start(kind: str, rng: np.random.Generator) -> dict[str, object]:
    """Keyword arguments of the supine start: on the back within ±0.5 rad of roll, or on
    a side (0.75-1.45 rad off the back); legs folded with noise, any yaw."""
    offset = (
        rng.uniform(-0.5, 0.5) if kind == "back" else rng.choice([-1, 1]) * rng.uniform(0.75, 1.45)
    )
    folded = (
        LYING_RAD[0] + rng.uniform(-0.3, 0.3),
        LYING_RAD[1] + rng.uniform(-0.8, 0.8),
        LYING_RAD[2] + rng.uniform(0.0, 0.8),
    )
    return {
        "roll_offset_rad": float(offset),
        "folded_rad": folded,
        "yaw_rad": float(rng.uniform(-3, 3)),
    }


def _roll_from(kind: str, n: int) -> list[tuple[float, int]]:
    """(final tilt rad, feet in contact) of n seeded starts, each left to settle unactuated
    for 0.4 s, then Roll until 0.5 s past the end of its profile."""
    rng = np.random.default_rng(20261217)
    controller = RollController()
    out = []
    for k in range(n):
        sim = QuadrupedSim("flat", k, initial_state=supine_state(**_start(kind, rng)))
        for _ in range(400):
            sim.step_passive()
        controller.reset(np.concatenate([sim.q, sim.v]), (), sim.time_s)
        while sim.time_s < controller.done_s + 0.5:
            sim.step(controller.compute(sim.q, sim.v, sim.foot_contacts, sim.time_s))
        out.append((tilt_rad(sim.q), int(sim.foot_contacts.sum())))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["back", "side"])
def test_roll_turns_the_robot_onto_its_belly(kind):
    results = _roll_from(kind, 8)
    righted = [t < RIGHTED_TILT_RAD and feet == 4 for t, feet in results]
    assert sum(righted) >= 7, results


@pytest.mark.slow
def test_pushing_on_the_lower_side_leaves_a_side_lying_robot_on_its_back(monkeypatch):
    shipped_choice = roll_module.rolls_over_left
    monkeypatch.setattr(roll_module, "rolls_over_left", lambda q: not shipped_choice(q))
    results = _roll_from("side", 8)
    on_back = [t > math.pi / 2 for t, _ in results]
    assert sum(on_back) >= 2, results  # the side choice is physics, not a coin toss


def _supine_experiment() -> Experiment:
    def start(sim, rng):
        return sim.named_state(
            "supine",
            yaw_rad=float(rng.uniform(-3, 3)),
            roll_offset_rad=float(rng.uniform(-0.5, 0.5)),
        )

    return Experiment(
        "supine",
        "flat",
        Command("stand", (0.25, 0.0, 0.0, 0.0)),
        8.0,
        start,
        no_disturbances,
        "supine",
    )


@pytest.mark.slow
@pytest.mark.parametrize("method", ["mpg", "fsm"])
def test_from_its_back_the_robot_rolls_then_stands(method):
    results = [
        run_experiment(_supine_experiment(), s, mode="lockstep", method=method, progress=False)
        for s in (0, 1)
    ]
    for r in results:
        used = [e["primitive"] for e in r.timeline]
        assert used[0] == "roll" and used[-1] == "stand", used
        assert r.success, (used, r.converged)
        assert r.converged["height_m"] == pytest.approx(0.25, abs=0.03)
