"""The executive in closed loop: determinism in lockstep, and faults that never stop the loop."""

import math

import numpy as np
import pytest

from loco.planning_worker import (
    POLL_COST_RELATIVE,
    LockstepPlanner,
    PlannerFaults,
    PlanReply,
    PlanRequest,
    PolicyBuffer,
    _GraphCache,
    _plan_with_stop,
    compute_replies,
)
from loco.run import FaultInjection, run_experiment
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.ompl import PLANNERS
from mp_ompl.ompl.planner import PTC_PERIOD
from mp_ompl.problems import load_problem

STAND = "kick-stand"  # Stand(h = 0.25) from standing; its first kick is at t = 2 s


def _kinds(result, event_type="fault"):
    return [e.get("kind") for e in result.events if e["type"] == event_type]


def _finite_controlled(result, n_ticks):
    assert result.log.t_s.size == n_ticks  # the loop ran every tick
    assert np.all(np.isfinite(result.log.tau_nm))
    assert np.all(np.abs(result.log.tau_nm) <= 33.5 + 1e-9)


def test_a_lockstep_search_stops_after_its_planners_share_of_the_budget():
    # On a goal no planner reaches every search runs to its budget: our planner's polls
    # (one per 8 iterations) divided by the planner's poll cost. Unscaled, RRT would
    # search 5.5 times as long as ours (and, under load, into the wall cap).
    assert set(POLL_COST_RELATIVE) == set(PLANNERS) and POLL_COST_RELATIVE["mpg"] == 1.0
    problem = load_problem("unreachable")
    for name, cost in POLL_COST_RELATIVE.items():
        polls = [0]

        def under_budget(polls: list[int] = polls) -> bool:  # polled while the budget lasts
            polls[0] += 1
            return False

        request = PlanRequest(
            1,
            problem.start,
            0.0,
            ("unreachable", ()),
            0.0,
            3,
            10.0,
            "none",
            max_iterations=PTC_PERIOD * 440,
            planner=name,
        )
        result = _plan_with_stop(problem.graph, problem.start, request, under_budget)
        assert result.status != "exact", name
        assert polls[0] == math.floor(440 / cost), name


def test_policy_buffer_hands_each_reply_over_once():
    buf = PolicyBuffer()
    assert buf.take() is None
    reply = PlanReply(1, "feasible", "exact", (), 0.0, 0.0, np.zeros(37), 0.0)
    buf.put(reply)
    assert buf.take() is reply
    assert buf.take() is None  # the flag is down: the same policy is not swapped twice


def test_lockstep_latency_is_rounded_up_to_whole_ticks():
    assert LockstepPlanner(0.0201, 0.001).latency_ticks == 21
    assert LockstepPlanner(0.02, 0.001).latency_ticks == 20
    with pytest.raises(OutOfRangeError):
        LockstepPlanner(-1.0)


def test_bad_names_raise_at_the_entry():
    with pytest.raises(UnknownNameError, match="experiment"):
        run_experiment("nope")
    with pytest.raises(UnknownNameError, match="mode"):
        run_experiment("nominal", mode="sync")
    with pytest.raises(OutOfRangeError, match="duration"):
        run_experiment("nominal", duration_s=-1.0)


def test_executive_settings_are_checked_where_they_enter():
    from loco.executive import ExecutiveConfig

    with pytest.raises(OutOfRangeError, match=r"^switch_gain=1\.0 not in \[0, 1\)$"):
        ExecutiveConfig(switch_gain=1.0)
    with pytest.raises(OutOfRangeError, match=r"^damping_nms=-0\.1 not in \[0, inf\)$"):
        ExecutiveConfig(damping_nms=-0.1)
    with pytest.raises(OutOfRangeError, match="tube_scale=0"):
        ExecutiveConfig(tube_scale=0.0)
    with pytest.raises(UnknownNameError, match="planner='prm'"):
        ExecutiveConfig(planner="prm")
    with pytest.raises(OutOfRangeError, match=r"^step_reflex_m=-0\.01 not in \[0, inf\) m"):
        ExecutiveConfig(step_reflex_m=-0.01)
    assert ExecutiveConfig(step_reflex_m=None).step_reflex_m is None  # the reflex off
    with pytest.raises(
        OutOfRangeError, match=r"^fallback_land_tilt_rad=4\.0 not in \[0, pi\] rad or None"
    ):
        ExecutiveConfig(fallback_land_tilt_rad=4.0)
    assert ExecutiveConfig(fallback_land_tilt_rad=None).fallback_land_tilt_rad is None
    with pytest.raises(
        OutOfRangeError, match=r"^fallback_lie_speed_mps=0\.0 not in \(0, inf\) m/s or None$"
    ):
        ExecutiveConfig(fallback_lie_speed_mps=0.0)
    with pytest.raises(OutOfRangeError, match=r"^fallback_lie_after_s=-0\.1 not in \[0, inf\) s$"):
        ExecutiveConfig(fallback_lie_after_s=-0.1)
    assert ExecutiveConfig(fallback_lie_speed_mps=None).fallback_lie_speed_mps is None
    with pytest.raises(
        OutOfRangeError, match=r"^fallback_roll_tilt_rad=0\.0 not in \(0, pi\] rad or None$"
    ):
        ExecutiveConfig(fallback_roll_tilt_rad=0.0)
    assert ExecutiveConfig(fallback_roll_tilt_rad=None).fallback_roll_tilt_rad is None
    with pytest.raises(
        OutOfRangeError, match=r"^missed_handover_s=-1\.0 not in \[0, inf\) s or None$"
    ):
        ExecutiveConfig(missed_handover_s=-1.0)
    assert ExecutiveConfig(missed_handover_s=None).missed_handover_s is None
    with pytest.raises(
        OutOfRangeError, match=r"^forced_handover_s=nan not in \[0, inf\) s or None$"
    ):
        ExecutiveConfig(forced_handover_s=float("nan"))
    assert ExecutiveConfig(forced_handover_s=None).forced_handover_s is None


@pytest.mark.slow
def test_lockstep_same_seed_gives_a_bit_identical_run():
    # the ledge toss: Land catches it, then plans take it to Walk within 2.5 s
    a = run_experiment("ledge", 3, 2.5, "lockstep", progress=False)
    b = run_experiment("ledge", 3, 2.5, "lockstep", progress=False)
    assert a.timeline == b.timeline
    assert len(a.timeline) >= 2  # it did switch primitives
    assert np.array_equal(a.log.q, b.log.q)
    assert np.array_equal(a.log.tau_nm, b.log.tau_nm)
    assert np.array_equal(a.log.active, b.log.active)
    c = run_experiment("ledge", 4, 2.5, "lockstep", progress=False)
    assert not np.array_equal(a.log.q, c.log.q)  # the seed matters


def test_planner_that_raises_is_logged_and_the_loop_goes_on():
    faults = FaultInjection(planner=PlannerFaults(raise_on=(1, 2)))
    r = run_experiment(STAND, 0, 1.5, "lockstep", faults=faults, progress=False)
    _finite_controlled(r, 1500)
    assert _kinds(r).count("planner_error") == 2
    # with no path, the fallback ran a primitive (Land holds the standing state)
    assert r.timeline[0]["primitive"] == "land"
    assert r.timeline[-1]["primitive"] == "stand"  # a later plan brought it back
    assert not r.fell


def test_nan_in_the_measured_state_sends_damping_and_recovers():
    faults = FaultInjection(nan_state_s=(0.6, 0.02))
    r = run_experiment(STAND, 0, 1.8, "lockstep", faults=faults, progress=False)
    _finite_controlled(r, 1800)
    assert "nonfinite_state" in _kinds(r)
    nan_ticks = slice(600, 620)
    assert np.all(r.log.active[nan_ticks] == -1)  # damping while the state is NaN
    assert any(e["type"] == "fault_cleared" for e in r.events)
    assert r.log.active[-1] != -1  # controlled again afterwards
    assert not r.fell
    # damping is an uncertified move, of the state fault's kind
    assert {"t_s": 0.6, "kind": "state_fault", "primitive": "damping"} in r.uncertified


def test_async_worker_killed_is_restarted():
    # The ledge toss: Land catches the robot and the loop keeps asking for plans (Walk is
    # commanded) while the worker is dead and after it is restarted.
    faults = FaultInjection(kill_worker_at_s=(0.5,))
    # paced to real time: unpaced, the loop can finish before a fresh worker (a new
    # process) has answered at all on a loaded machine
    r = run_experiment("ledge", 0, 3.0, "async", faults=faults, progress=False, pace=True)
    _finite_controlled(r, 3000)
    assert "worker_died" in _kinds(r)
    assert r.planner_restarts >= 1
    later = [
        e for e in r.events if e["type"] == "result" and e["t_s"] > 0.5 and e["status"] == "exact"
    ]
    assert later, "the restarted worker answered"
    # Walk again, within 3 s (a drop from above Land's S touches down on its belly, fault
    # or not, and gets up).
    assert r.timeline[-1]["primitive"] == "walk"


def test_async_planner_delayed_2s_is_treated_as_hung():
    faults = FaultInjection(planner=PlannerFaults(delay_s={1: 2.0}))
    r = run_experiment(STAND, 0, 1.9, "async", faults=faults, progress=False, pace=True)
    _finite_controlled(r, 1900)
    assert "worker_hung" in _kinds(r)
    fallback = [e for e in r.events if e["type"] == "switch" and "fallback" in e["reason"]]
    assert fallback, "the robot was kept controlled by the fallback meanwhile"
    assert r.timeline[-1]["primitive"] == "stand"
    assert not r.fell
    assert math.isfinite(r.tick_ms["p99"])


def test_the_first_plan_starts_from_the_first_measured_state():
    """The start request carries the state measured on the first tick (a request of zeros
    would fail the first search and leave the robot a second in Land)."""
    r = run_experiment(STAND, 0, 1.0, "lockstep", progress=False)
    first = next(e for e in r.events if e["type"] == "result")
    assert first["status"] == "exact" and first["primitives"] == ["stand"]
    stand = next(e for e in r.timeline if e["primitive"] == "stand")
    assert stand["t_s"] <= 0.05  # one lockstep latency (20 ms) after the first tick
    assert [e["primitive"] for e in r.timeline][-1] == "stand" and len(r.timeline) <= 2
    # every switch classified, and certified: the standing start lies in Land's and Stand's S
    switches = [e for e in r.events if e["type"] == "switch"]
    assert all(e["certified"] for e in switches) and r.uncertified == []
    assert switches[-1]["kind"] == "plan_first_step"


def test_a_request_can_bar_primitives_from_the_first_step():
    """After a missed hand-over the executive asks for a path that does not start with
    the primitive that missed it; an unknown name is an error reply, not a crash."""
    from sim import initial_state

    s = initial_state("standing")
    x = np.concatenate([s.q, s.v])
    cache = _GraphCache()
    goal = ("walk", (0.25, 0.2, 0.0, 0.0))
    free = next(compute_replies(PlanRequest(1, x, 0.0, goal, 0.0, 0, 2.0, "none"), cache))
    assert free.status == "exact" and free.steps[0].primitive in ("walk", "land")
    barred = PlanRequest(2, x, 0.0, goal, 0.0, 0, 2.0, "none", exclude_first=("walk", "land"))
    replies = list(compute_replies(barred, cache))
    assert replies[0].status == "exact"
    assert all(r.steps[0].primitive in ("stand", "lie") for r in replies)
    bad = PlanRequest(3, x, 0.0, goal, 0.0, 0, 2.0, "none", exclude_first=("fly",))
    (reply,) = compute_replies(bad, cache)
    assert reply.stage == "error" and "primitive='fly'" in reply.error
