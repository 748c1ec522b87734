"""Real time in the loop: tick statistics, deadline misses, the planner's warm-up, pacing."""

import argparse
import json
import time

import numpy as np
import pytest

from loco.executive import Executive
from loco.experiments import get_experiment
from loco.ground import spawn_ground_height_m
from loco.log import summary_json
from loco.planning_worker import AsyncPlanner, PlanRequest
from loco.robots import resolve_bundle
from loco.run import run_experiment, tick_stats_ms
from mp_ompl.errors import UnknownNameError

STAND = "kick-stand"  # Stand(h = 0.25) from standing; its first kick is at t = 2 s
TICK_KEYS = {"median", "p99", "p999", "max", "over_1ms", "over_1ms_frac"}


def test_tick_statistics_of_a_synthetic_sequence():
    # 10 000 ticks of 0.2 ms, 15 over the 1 ms budget (one of them 5 ms), two exactly on
    # it (not over), one NaN (a tick that did not run: ignored).
    t = np.full(10_000, 0.2e-3)
    t[100:1500:100] = 1.5e-3
    t[9000] = 5e-3
    t[[20, 30]] = 1e-3
    t[40] = np.nan
    s = tick_stats_ms(t)
    assert s["over_1ms"] == 15
    assert s["over_1ms_frac"] == pytest.approx(15 / 9_999)
    assert s["max"] == pytest.approx(5.0)
    assert s["median"] == pytest.approx(0.2)
    # 17 of 9 999 ticks at or above 1 ms: the 99.9th percentile is among them
    assert 1.0 <= s["p999"] <= 1.5
    assert s["p99"] == pytest.approx(0.2)
    assert set(s) == TICK_KEYS
    empty = tick_stats_ms(np.array([np.nan]))
    assert empty["over_1ms"] == 0 and np.isnan(empty["max"])


def test_the_loop_counts_the_ticks_that_miss_their_deadline(monkeypatch):
    """Ticks made slower than the 1 kHz period (sleeping 3 ms in the executive's tick)
    are counted as deadline misses and show in tick_ms; they reach the JSON."""
    slow = set(range(200, 205)) | {300, 301}
    tick = Executive.tick

    def slowed(self, *a, **kw):
        if self.tick_count + 1 in slow:  # tick_count counts from 1 inside tick
            time.sleep(0.003)
        return tick(self, *a, **kw)

    monkeypatch.setattr(Executive, "tick", slowed)
    r = run_experiment(STAND, 0, 0.4, "lockstep", progress=False)
    slowed_rows = np.array(sorted(slow)) - 1
    assert np.all(r.log.tick_s[slowed_rows] > 3e-3)
    assert r.deadline_misses >= len(slow)
    # at 1 kHz the deadline is the 1 ms budget: the loop's count and the statistics agree
    assert r.deadline_misses == r.tick_ms["over_1ms"]
    assert r.tick_ms["max"] >= 3.0
    assert r.paced_late_ticks is None  # unpaced
    summary = json.loads(summary_json(r))
    assert set(summary["tick_ms"]) == TICK_KEYS and set(summary["tick_cpu_ms"]) == TICK_KEYS
    assert summary["deadline_misses"] == r.deadline_misses
    assert set(summary["plan_refined_ms"]) == {"median", "p95", "n"}
    assert summary["first_reply"]["request_id"] == 1
    assert set(summary["gc"]) == {"collections", "max_pause_ms", "total_pause_ms"}


def _start_request(request_id: int) -> PlanRequest:
    """The kick-stand start: standing, Stand commanded (a path exists at once)."""
    from sim import QuadrupedSim

    exp = get_experiment(STAND)
    sim = QuadrupedSim(exp.arena, 0)
    sim.reset(initial_state=exp.start(sim, np.random.default_rng(0)), disturbances=())
    x = np.concatenate([sim.q, sim.v])
    command = exp.command_for(resolve_bundle(None))
    return PlanRequest(request_id, x, 0.0, command, spawn_ground_height_m(sim), 7, 0.2, "nlp")


def _timing_of(planner: AsyncPlanner, request_id: int, wait_s: float = 60.0) -> dict:
    end = time.monotonic() + wait_s
    while time.monotonic() < end:
        for t in planner.timings:
            if t["request_id"] == request_id:
                return t
        time.sleep(0.01)
    raise AssertionError(f"no timing for request {request_id} within {wait_s} s")


def test_a_warmed_worker_is_ready_only_after_a_search_and_has_the_graph_and_solver():
    request = _start_request(1)
    cold = AsyncPlanner()
    warm = AsyncPlanner()
    try:
        cold.start()
        assert cold.warm_up_info is None
        cold.submit(request, 0)
        t_cold = _timing_of(cold, 1)
        # the cold worker built the graph and the refiner's solver for this request
        assert t_cold["graph_built"] and t_cold["refine_s"] is not None
        assert t_cold["solver_builds"] >= 1

        warm.start(warm_up=request._replace(request_id=0))
        info = warm.warm_up_info  # start() returned: the worker said it is ready
        assert warm.ready and info is not None
        assert info["search_s"] > 0.0 and "feasible_s" in info  # a search ran before
        assert info["refine_s"] is not None  # and the refinement of its path
        warm.submit(request, 0)
        t_warm = _timing_of(warm, 1)
        assert not t_warm["graph_built"]  # the warm-up's graph
        assert t_warm["refine_s"] is not None and t_warm["solver_builds"] == 0
    finally:
        cold.close()
        warm.close()


def test_experiment_flags_pace_and_its_old_name_realtime():
    from loco.cli import experiment

    parser = argparse.ArgumentParser()
    experiment.register(parser.add_subparsers())
    for flag in ("--pace", "--realtime"):
        args = parser.parse_args(["experiment", "nominal", flag])
        assert args.pace is True
    args = parser.parse_args(["experiment", "nominal", "--refine", "none", "--no-warm-up"])
    assert args.pace is False and args.refine == "none" and args.warm_up is False
    with pytest.raises(UnknownNameError, match="refine"):  # before anything runs
        experiment.run(parser.parse_args(["experiment", "nominal", "--refine", "bogus"]))


def test_a_paced_run_keeps_wall_clock_at_sim_time(monkeypatch):
    """No tick starts ahead of real time by more than the pacing slack (2 ms). (A loop
    that does not pace shows it only where the machine runs faster than real time: on a
    machine too loaded for that, both pass.)"""
    stamps = []
    tick = Executive.tick

    def stamped(self, *a, **kw):
        stamps.append(time.perf_counter())
        return tick(self, *a, **kw)

    monkeypatch.setattr(Executive, "tick", stamped)
    duration_s = 1.0
    r = run_experiment(STAND, 0, duration_s, "lockstep", progress=False, pace=True)
    wall_s = np.asarray(stamps) - stamps[0]
    sim_s = r.log.t_s - r.log.t_s[0]
    assert wall_s.size == sim_s.size == 1000
    # never ahead of sim time beyond the slack (2 ms; the first tick may start late)
    assert np.min(wall_s - sim_s) >= -0.02
    # sim / wall <= ~1 over the run
    assert r.real_time_factor <= 1.01
    # ticks that started more than a period behind real time are counted (the machine's
    # load decides how many)
    assert isinstance(r.paced_late_ticks, int) and 0 <= r.paced_late_ticks <= 1000
