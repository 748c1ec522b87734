"""The paper's five experiments, closed loop in lockstep mode (deterministic).

Each experiment must succeed on at least 8 of 10 seeds. Ten seeds of all five are long
for CI, so these tests run fewer seeds and ask for the same share (the full ten are in
benchmarks/bench_executive.py).
"""

import math
from functools import cache

import pytest

from loco.run import run_experiment

pytestmark = pytest.mark.slow

#: Share of seeds that must succeed (8 of 10).
SHARE = 0.8


@cache
def _run(name, seed):
    return run_experiment(name, seed, None, "lockstep", progress=False)


def _rate(name, seeds):
    results = [_run(name, s) for s in seeds]
    return results, sum(r.success for r in results)


def test_nominal_lying_to_walk():
    results, ok = _rate("nominal", range(5))
    assert ok >= SHARE * 5, [r.timeline for r in results]
    for r in results:
        assert r.timeline[-1]["primitive"] == "walk"
        assert r.converged["speed_mps"] == pytest.approx(0.2, abs=0.1)
        assert r.distance_m > 0.5  # it walked


def test_ledge_toss_lands_and_walks():
    results, ok = _rate("ledge", range(3))
    assert ok >= SHARE * 3, [r.timeline for r in results]
    for r in results:
        assert r.timeline[0]["primitive"] == "land"  # the feet leave the platform at t = 0


def test_kick_stand_three_kinds_of_response():
    """The 6 and 11 N·s kicks never take the robot past Land: Stand absorbs them, or, where
    the kick leaves the trunk and legs faster than Stand's certified S admits, the plan is
    Land → Stand. The 17 N·s one goes through Land and back to Stand, or, pushed sideways
    with the capture point outside the feet, steps in place with Walk before Stand again
    (the stepping reflex).

    Anything else may only flicker, or be a planned step: the search's first path can be a
    detour that its refinement replaces one latency later, or a planned step through a
    primitive whose S holds the robot (Lie → Land → Stand, where a periodic replan then
    goes to Stand). A fallback (outside every S) would fail this."""
    results, ok = _rate("kick-stand", range(5))
    assert ok >= SHARE * 5, [r.timeline for r in results]
    third = []
    for r in results:
        assert len(r.responses) == 3
        small, moderate, large = r.responses
        ran_s = {}  # (switch time, primitive) -> how long it ran (s)
        reasons = {
            e["t_s"]: e["reason"]
            for e in r.events
            if e["type"] == "switch" and e["primitive"] != "damping"
        }
        for e, nxt in zip(r.timeline, [*r.timeline[1:], None], strict=True):
            ran_s[(e["t_s"], e["primitive"])] = (nxt["t_s"] if nxt else math.inf) - e["t_s"]
        for resp, end in ((small, moderate["t_s"]), (moderate, large["t_s"])):
            for (t, name), dt in ran_s.items():
                if resp["t_s"] <= t < end and name not in ("land", "stand"):
                    # a flicker, or a planned step (the executive starts one only from
                    # inside its S), never a fallback
                    assert dt < 0.05 or reasons[t].startswith("plan "), (r.seed, name, t, dt)
        third.append(set(large["primitives"]))
    assert any(not r.responses[1]["transition"] for r in results)  # 11 N·s absorbed
    assert any({"land", "lie"} & k and "walk" not in k for k in third)  # through Land or Lie
    assert any("walk" in k for k in third)  # a step
    reflex = [e for r in results[2:4] for e in r.events if e["type"] == "step_reflex"]
    assert reflex and all(e["margin_m"] < -0.03 for e in reflex)


def _one_kick(impulse_world_ns, start_s: float, duration_s: float):
    """kick-stand's command and start with one trunk kick (impulse in world x, y, z)."""
    import numpy as np

    from loco.executive import Command
    from loco.experiments.base import Experiment
    from loco.experiments.kick_stand import KICK_DURATION_S

    def kick(rng):
        from sim import TrunkKick

        del rng
        impulse = np.asarray(impulse_world_ns, dtype=float)
        return (TrunkKick(impulse_ns=impulse, start_s=start_s, duration_s=KICK_DURATION_S),)

    return Experiment(
        name="kick-stand",
        arena="flat",
        command=Command("stand", (0.25, 0.0, 0.0, 0.0)),
        duration_s=duration_s,
        start=lambda sim, rng: sim.named_state("standing"),
        disturbances=kick,
        description="kick-stand with one kick",
    )


def test_kick_stand_without_the_reflex_goes_over_and_only_roll_gets_it_back():
    """kick-stand's largest kick (17 N·s), straight sideways, puts the capture point
    outside the feet: the stepping reflex walks in place and the robot stays upright.
    With the reflex off Stand slides to a joint stop, the fallback damps it onto its side
    and it goes over onto its back. Roll rights it and plans stand it up; with Roll off as
    well it ends upside down, as before either existed."""
    from loco.executive import ExecutiveConfig
    from loco.step_reflex import tilt_rad

    exp = _one_kick((0.0, 17.0, 0.0), 2.0, 9.0)
    stepped = run_experiment(exp, 0, None, "lockstep", progress=False)
    assert any(e["type"] == "step_reflex" for e in stepped.events)
    assert max(tilt_rad(q) for q in stepped.log.q[::50]) < 0.3
    assert stepped.success
    r = run_experiment(
        exp, 0, None, "lockstep", progress=False, config=ExecutiveConfig(step_reflex_m=None)
    )
    assert not any(e["type"] == "step_reflex" for e in r.events)
    assert max(tilt_rad(q) for q in r.log.q[::50]) > 0.9 * math.pi  # it went over
    assert [e["primitive"] for e in r.timeline][-3:] == ["roll", "land", "stand"]
    assert r.success and tilt_rad(r.log.q[-1]) < 0.1
    stuck = run_experiment(
        exp,
        0,
        None,
        "lockstep",
        progress=False,
        config=ExecutiveConfig(step_reflex_m=None, fallback_roll_tilt_rad=None),
    )
    assert not stuck.success and tilt_rad(stuck.log.q[-1]) > 0.9 * math.pi


def test_leg_pull_recovers_through_another_primitive():
    """The pull takes Walk out of its C; Land catches the robot (in its S, or outside it
    while the trunk is upright) and a plan takes it back to Walk."""
    for r in (_run("leg-pull", 0), _run("leg-pull", 1)):
        (pull,) = r.responses
        assert "land" in pull["primitives"]
        assert r.success and r.timeline[-1]["primitive"] == "walk"


def test_leg_pull_success_rate():
    _, ok = _rate("leg-pull", range(5))
    assert ok >= SHARE * 5


def test_stones_walks_on_through_the_footholds():
    """A stance foot that slides off a stone hangs above the feet still down; C's contact
    condition against the highest recent foothold keeps Walk going where the flat estimate
    made it fall back to Land."""
    results, ok = _rate("stones", range(2))
    assert ok >= SHARE * 2, [r.timeline for r in results]
    for r in results:
        assert r.distance_m > 3.0  # about 0.2 m/s for most of the 20 s


def _pulled_walks(force_n: float, pull_s: float, pulls) -> list:
    """Walk at 0.2 m/s on flat ground, one rear foot pulled backward by ``force_n`` for
    ``pull_s`` from each (leg, start time) of ``pulls``: one experiment per pull."""
    import numpy as np

    from loco.executive import Command
    from loco.experiments.base import Experiment

    def experiment(leg: str, start_s: float) -> Experiment:
        def pull(rng):
            from sim import LegPull

            del rng
            force = np.array([-force_n, 0.0, 0.0])
            return (LegPull(leg=leg, force_n=force, start_s=start_s, duration_s=pull_s),)

        return Experiment(
            name="leg-pull",
            arena="flat",
            command=Command("walk", (0.25, 0.2, 0.0, 0.0)),
            duration_s=8.0,
            start=lambda sim, rng: sim.named_state("standing"),
            disturbances=pull,
            description=f"{force_n} N on {leg} for {pull_s} s",
        )

    return [experiment(leg, start_s) for leg, start_s in pulls]


def test_a_short_pull_is_caught_by_land_instead_of_dropped_by_damping():
    """60 N for 0.5 s on a rear foot, pulled early and late in a gait period: the
    lifted foot takes Walk out of its C where no S holds the state. Joint damping drops
    the robot and Land, once its S holds, leaves its C; Land at once, outside its S while
    the trunk is upright, catches it and a plan takes it back to Walk. (Where the pulled
    walker's state is in Land's S, a plan catches it with damping as the fallback too.)"""
    from loco.executive import ExecutiveConfig

    exps = _pulled_walks(60.0, 0.5, [("RL", 2.029), ("RL", 2.903), ("RR", 2.035)])
    land = [run_experiment(exp, 0, mode="lockstep", progress=False) for exp in exps]
    assert sum(r.success for r in land) >= 2, [r.timeline for r in land]
    # Roll off too: a robot dropped onto its side by damping is otherwise rolled back
    # over and stood up late, which is not what is compared here.
    damping = ExecutiveConfig(fallback_land_tilt_rad=None, fallback_roll_tilt_rad=None)
    dropped = [
        run_experiment(exp, 0, mode="lockstep", config=damping, progress=False) for exp in exps
    ]
    assert sum(r.success for r in dropped) <= 1, [r.timeline for r in dropped]
    assert sum(r.fell for r in dropped) >= 2, [r.timeline for r in dropped]


def test_a_long_drag_is_ended_by_lying_down_instead_of_held_upright_by_land():
    """120 N for 2 s on a rear foot drags the robot backwards at 2-3 m/s. Land keeps it
    upright through the drag, and when the pull lets go it trips and rolls onto its back,
    where no primitive gets up. Lying down once the drag has lasted 0.2 s stops it on the
    belly, and plans take the robot back up to Walk after the release."""
    from loco.executive import ExecutiveConfig

    exps = _pulled_walks(120.0, 2.0, [("RR", 2.928), ("RL", 2.957), ("RL", 2.040)])
    lie = [run_experiment(exp, 0, mode="lockstep", progress=False) for exp in exps]
    assert sum(r.success for r in lie) >= 2, [r.timeline for r in lie]
    assert all("lie" in {e["primitive"] for e in r.timeline} for r in lie)
    upright = ExecutiveConfig(fallback_lie_speed_mps=None)
    rolled = [
        run_experiment(exp, 0, mode="lockstep", config=upright, progress=False) for exp in exps
    ]
    assert sum(r.success for r in rolled) <= 1, [r.timeline for r in rolled]


def test_a_robot_lying_down_for_a_drag_stays_down_until_the_drag_ends():
    """160 N for 1 s on a rear foot. Without hysteresis the drag fallback laid the robot
    down, Lie left its C within a fraction of a second, the upright rule handed it to
    Land, Land stood it up into the pull, and the two alternated until the robot lay on
    its back, where no primitive reaches. Kept down until it has been slow for 0.2 s, it
    stops on its belly and plans take it up to Walk."""
    from loco.step_reflex import tilt_rad

    exps = _pulled_walks(160.0, 1.0, [("RL", 2.131), ("RL", 2.834), ("RR", 2.130)])
    runs = [run_experiment(exp, 0, mode="lockstep", progress=False) for exp in exps]
    assert sum(r.success for r in runs) >= 2, [r.timeline for r in runs]
    final_tilt_deg = [math.degrees(tilt_rad(r.log.q[-1])) for r in runs]
    assert max(final_tilt_deg) < 30.0, final_tilt_deg
    for r in runs:  # Lie, laid down for the drag, is never handed back to Land upright
        back_up = [
            e
            for e in r.events
            if e["type"] == "switch" and e["previous"] == "lie" and "upright" in e["reason"]
        ]
        assert not back_up, back_up
