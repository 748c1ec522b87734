"""Disturbances deliver their commanded impulse, inside their window, and validate input."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mp_ompl.errors import OutOfRangeError
from sim import LegPull, QuadrupedSim, TrunkKick, airborne_state
from sim.model import TRUNK_BODY


def linear_momentum_ns(sim: QuadrupedSim) -> np.ndarray:
    """Total linear momentum (3,) of the robot, world, N·s: mass times its CoM velocity."""
    mujoco.mj_subtreeVel(sim.model, sim.data)
    trunk = sim.model.body(TRUNK_BODY).id
    return sim.model.body_subtreemass[trunk] * sim.data.subtree_linvel[trunk].copy()


def momentum_change_over(sim: QuadrupedSim, start_step: int, end_step: int) -> np.ndarray:
    """Momentum change (3,) between two step indices, gravity's impulse removed, N·s."""
    while sim.step_count < start_step:
        sim.step_passive()
    before = linear_momentum_ns(sim)
    while sim.step_count < end_step:
        sim.step_passive()
    mass = sim.model.body_subtreemass[sim.model.body(TRUNK_BODY).id]
    gravity_impulse = mass * sim.model.opt.gravity * (end_step - start_step) * sim.dt_s
    return linear_momentum_ns(sim) - before - gravity_impulse


HIGH_UP = airborne_state(height_m=3.0, angular_velocity_world_radps=(0.3, -0.2, 0.5))


@pytest.mark.parametrize(
    "disturbance",
    [
        TrunkKick(impulse_ns=np.array([12.0, -5.0, 3.0]), start_s=0.05, duration_s=0.01),
        TrunkKick(impulse_ns=np.array([0.0, 20.0, 0.0]), start_s=0.1, duration_s=0.0037),
        LegPull(
            leg="RL",
            segment="foot",
            force_n=np.array([-40.0, 10.0, 25.0]),
            start_s=0.02,
            duration_s=0.2,
        ),
        LegPull(
            leg="FR",
            segment="calf",
            force_n=np.array([15.0, 30.0, -20.0]),
            start_s=0.0,
            duration_s=0.15,
        ),
    ],
    ids=["kick", "short-kick", "pull-foot", "pull-calf"],
)
def test_disturbance_changes_momentum_by_the_commanded_impulse(disturbance) -> None:
    """Free flight, motors off: the robot's momentum changes by the impulse (plus
    gravity's) within 2 %.

    The applied impulse is exact; what remains is MuJoCo's semi-implicit integration, which
    conserves momentum only to O(dt) when the legs swing, more for a pull on a foot (whose
    leg swings) than for a kick on the trunk.
    """
    sim = QuadrupedSim("flat", 0, initial_state=HIGH_UP, disturbances=[disturbance])
    plan = disturbance.schedule(sim.dt_s)
    change = momentum_change_over(sim, plan.first_step, plan.end_step)
    impulse = disturbance.impulse_world_ns(sim.dt_s)
    assert np.linalg.norm(change - impulse) <= 0.02 * np.linalg.norm(impulse)
    after = momentum_change_over(sim, plan.end_step, plan.end_step + 50)
    # The force stops at the window's end: only the integration drift remains.
    assert np.linalg.norm(after) <= 0.01 * np.linalg.norm(impulse)


def test_nothing_acts_before_the_window() -> None:
    kick = TrunkKick(impulse_ns=np.array([10.0, 0.0, 0.0]), start_s=0.1)
    sim = QuadrupedSim("flat", 0, initial_state=HIGH_UP, disturbances=[kick])
    np.testing.assert_allclose(momentum_change_over(sim, 0, 100), 0.0, atol=1e-5)


def test_short_kick_impulse_is_exact_despite_rounding() -> None:
    kick = TrunkKick(impulse_ns=np.array([0.0, 20.0, 0.0]), start_s=0.1, duration_s=0.0037)
    plan = kick.schedule(0.001)
    assert (plan.first_step, plan.end_step) == (100, 104)
    np.testing.assert_allclose(plan.force_world_n * 4 * 0.001, [0.0, 20.0, 0.0])


def test_kick_pushes_a_standing_robot_sideways() -> None:
    kick = TrunkKick(impulse_ns=np.array([0.0, 15.0, 0.0]), start_s=0.01)
    sim = QuadrupedSim("flat", 0, disturbances=[kick])
    for _ in range(60):
        sim.step(np.zeros(12))
    base_vel_world = sim.data.qvel[1]
    assert base_vel_world > 0.5  # 15 N·s on 13.7 kg is ~1.1 m/s before ground friction


def test_disturbances_given_at_reset_replace_the_schedule() -> None:
    sim = QuadrupedSim("flat", 0, initial_state=HIGH_UP)
    pull = LegPull(
        leg="FL", segment="foot", force_n=np.array([0.0, 0.0, 50.0]), start_s=0.0, duration_s=0.1
    )
    sim.reset(disturbances=[pull])
    change = momentum_change_over(sim, 0, 100)
    assert np.linalg.norm(change - [0.0, 0.0, 5.0]) <= 0.02 * 5.0
    sim.reset(disturbances=[])
    np.testing.assert_allclose(momentum_change_over(sim, 0, 100), 0.0, atol=1e-5)


def test_random_kick_is_seeded_and_horizontal() -> None:
    a = TrunkKick.random(np.random.RandomState(3))
    b = TrunkKick.random(np.random.RandomState(3))
    c = TrunkKick.random(np.random.RandomState(4))
    np.testing.assert_array_equal(a.impulse_ns, b.impulse_ns)
    assert a.start_s == b.start_s and not np.array_equal(a.impulse_ns, c.impulse_ns)
    assert a.impulse_ns[2] == 0.0 and 5.0 <= np.linalg.norm(a.impulse_ns) <= 20.0
    assert 0.5 <= a.start_s <= 1.0


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: TrunkKick(impulse_ns=np.array([60.0, 0.0, 0.0])), r"^\|impulse_ns\|=60\.0 not"),
        (lambda: TrunkKick(impulse_ns=[1.0, 2.0]), r"^impulse_ns=\[1\.0, 2\.0\] not in 3 finite"),
        (lambda: TrunkKick(start_s=-1.0), r"^start_s=-1\.0 not in \[0, inf\) s$"),
        (lambda: TrunkKick(duration_s=0.0), r"^duration_s=0\.0 not in \[0\.001, 600\.0\] s$"),
        (lambda: LegPull(leg="XX"), r"^leg='XX' not in \{FL, FR, RL, RR\}$"),
        (lambda: LegPull(segment="thigh"), r"^segment='thigh' not in \{foot, calf\}$"),
        (lambda: LegPull(force_n=np.array([np.nan, 0, 0])), r"^force_n=.* not in 3 finite"),
    ],
)
def test_bad_disturbances_are_rejected(build, message: str) -> None:
    with pytest.raises(OutOfRangeError, match=message):
        build()


def test_non_disturbances_are_rejected() -> None:
    with pytest.raises(OutOfRangeError, match=r"^disturbances\[0\]="):
        QuadrupedSim("flat", 0, disturbances=["kick"])
