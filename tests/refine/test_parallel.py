"""Parallel seeded searches in worker processes."""

from __future__ import annotations

import functools
import os
import time

import pytest

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.path import reaches_goal
from mp_ompl.problems import load_problem
from mp_ompl.refine.parallel import Task, plan_parallel, run_task, run_tasks


def test_parallel_is_the_best_of_the_same_seeds_run_one_after_another(chain):
    par = plan_parallel("chain", k=4, seed=20, time_limit_s=2.0)
    sequential = [run_task(Task("chain", s, time_limit_s=2.0)) for s in range(20, 24)]
    assert [o.seed for o in par.outcomes] == [20, 21, 22, 23]
    assert all(o.status == "exact" for o in sequential)
    assert par.status == "exact"
    assert par.best.cost_after <= min(o.cost_after for o in sequential)
    # each worker did exactly what the same seed does in this process
    for a, b in zip(par.outcomes, sequential, strict=True):
        assert a.steps == b.steps and a.cost_after == b.cost_after
    assert reaches_goal(chain.graph, chain.start, par.best.steps)
    assert par.best.cost_after <= par.best.cost_before


def test_same_seeds_same_result_the_best_of_those_seeds_run_here(chain):
    a = plan_parallel("chain", k=2, seed=7, time_limit_s=2.0, refine="gradient")
    b = plan_parallel("chain", k=2, seed=7, time_limit_s=2.0, refine="gradient")
    assert a.best.steps == b.best.steps and a.best.cost_after == b.best.cost_after
    # what the workers returned is what seeds 7 and 8 give in this process, refined
    here = [run_task(Task("chain", s, time_limit_s=2.0, refine="gradient")) for s in (7, 8)]
    best = min(here, key=lambda o: (o.cost_after, o.seed))
    assert a.best.seed == best.seed and a.best.steps == best.steps
    assert a.best.cost_after == best.cost_after < best.cost_before  # the refinement helped
    assert reaches_goal(chain.graph, chain.start, a.best.steps)
    # and other seeds search other paths
    c = plan_parallel("chain", k=2, seed=9, time_limit_s=2.0, refine="gradient")
    assert {o.steps for o in c.outcomes}.isdisjoint({o.steps for o in a.outcomes})


@pytest.mark.slow
def test_a_crashed_or_hung_worker_loses_nobody_elses_result():
    tasks = [
        Task("chain", 0, time_limit_s=2.0),
        Task(functools.partial(os._exit, 3), 1),  # the worker process dies
        Task(functools.partial(time.sleep, 600), 2),  # the worker hangs
        Task(functools.partial(load_problem, "maze"), 3),  # the worker raises
        Task("chain", 4, time_limit_s=2.0),
    ]
    t0 = time.monotonic()
    outcomes = run_tasks(tasks, timeout_s=4.0)
    assert time.monotonic() - t0 < 30.0
    assert [o.status for o in outcomes] == ["exact", "crashed", "worker_timeout", "error", "exact"]
    assert outcomes[1].error == "worker exited with code 3"
    assert outcomes[2].error == "no result after 4 s"
    assert "problem='maze' not in" in outcomes[3].error
    for o in (outcomes[0], outcomes[4]):
        assert o.cost_after <= o.cost_before and o.nodes_after >= 4


def test_no_exact_path_gives_no_best():
    res = plan_parallel("unreachable", k=2, seed=0, time_limit_s=0.1)
    assert res.best is None
    assert res.status in ("approximate", "timeout")
    assert all(o.cost_after == o.cost_before for o in res.outcomes)


def test_bad_arguments_are_refused_before_any_worker_starts():
    with pytest.raises(OutOfRangeError, match="k=0 not in integers >= 1"):
        plan_parallel("chain", k=0)
    with pytest.raises(UnknownNameError, match="problem='maze' not in"):
        plan_parallel("maze", k=2)
    with pytest.raises(UnknownNameError, match="planner='prm' not in"):
        plan_parallel("chain", planner="prm")
    with pytest.raises(UnknownNameError, match="refinement='newton' not in"):
        plan_parallel("chain", refine="newton")
    with pytest.raises(OutOfRangeError, match=r"p=1\.5 not in \[0, 1\]"):
        plan_parallel("chain", p=1.5)
