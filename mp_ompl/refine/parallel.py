"""Several seeded feasible searches in worker processes, the cheapest refined path kept.

OMPL's Python bindings never release the GIL, so parallel searches need processes. Each
task runs in a process of its own (from a forkserver on Linux, so a worker starts in
milliseconds with the heavy modules already imported): it re-creates the graph from the
problem's name or a picklable factory — OMPL objects do not cross processes — plans
with its seed, post-processes, and sends back a small picklable :class:`WorkerOutcome`.
A worker that raises, dies or overruns its timeout yields an outcome saying so; the
other tasks' results are kept.
"""

from __future__ import annotations

import math
import multiprocessing
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection, wait
from typing import NamedTuple, cast

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.path import Step
from mp_ompl.problems.base import Problem
from mp_ompl.validation import check_finite_scalar

#: How a worker's problem is named: a shipped problem's name, or a picklable
#: zero-argument factory returning a :class:`Problem` (module-level function, partial).
ProblemSpec = str | Callable[[], Problem]

#: Statuses of outcomes whose worker failed (the planner's own statuses are the others).
WORKER_FAILURES = ("crashed", "worker_timeout", "error")


class Task(NamedTuple):
    """One seeded search and its post-processing.

    Attributes:
        problem: the problem's name or factory.
        seed: the planner's seed.
        planner: planner name (``mp_ompl.ompl.PLANNERS``).
        time_limit_s: the planner's time limit (s).
        p: probability of expanding the cheapest node (our planner; None: its default).
        refine: "nlp", "gradient" or "none".
        prune: run node pruning.
    """

    problem: ProblemSpec
    seed: int
    planner: str = "mpg"
    time_limit_s: float = 0.5
    p: float | None = None
    refine: str = "nlp"
    prune: bool = True


class WorkerOutcome(NamedTuple):
    """What one task produced.

    Attributes:
        seed: the task's seed.
        status: the planner's status ("exact", "approximate", "timeout", "infeasible",
            "invalid_start") or a worker failure ("crashed", "worker_timeout", "error").
        steps: the refined path when exact, else the planner's (possibly empty) path.
        states: (len(steps) + 1, n) its rollout (empty (0, 0) after a worker failure).
        cost_before: the planner's path cost; cost_after: after post-processing (equal
            when not exact; nan after a worker failure).
        nodes_before, nodes_after: steps before and after post-processing.
        plan_time_s: the planner's solve time (s); refine_time_s: post-processing (s).
        planner: the planner's name as OMPL reports it (empty after a worker failure).
        error: the failure's description (empty when the worker finished).
    """

    seed: int
    status: str
    steps: tuple[Step, ...]
    states: np.ndarray
    cost_before: float
    cost_after: float
    nodes_before: int
    nodes_after: int
    plan_time_s: float
    refine_time_s: float
    planner: str = ""
    error: str = ""

    @property
    def primitives(self) -> tuple[str, ...]:
        return tuple(s.primitive for s in self.steps)


class ParallelResult(NamedTuple):
    """The outcome of :func:`plan_parallel`.

    Attributes:
        best: the exact outcome of lowest refined cost (ties: lowest seed); None if no
            task found an exact path.
        outcomes: every task's outcome, in seed order.
        wall_time_s: wall time of the whole call (s).
    """

    best: WorkerOutcome | None
    outcomes: tuple[WorkerOutcome, ...]
    wall_time_s: float

    @property
    def status(self) -> str:
        """ "exact" if some task found a path; else the first planner status, in the order
        approximate, infeasible, invalid_start, timeout, then worker failures."""
        if self.best is not None:
            return "exact"
        order = ("approximate", "infeasible", "invalid_start", "timeout", *WORKER_FAILURES)
        seen = {o.status for o in self.outcomes}
        return next((s for s in order if s in seen), "timeout")


def _failure(seed: int, status: str, error: str) -> WorkerOutcome:
    nan = math.nan
    return WorkerOutcome(seed, status, (), np.zeros((0, 0)), nan, nan, 0, 0, nan, nan, "", error)


def run_task(task: Task) -> WorkerOutcome:
    """Run one task in this process: load the problem, plan, post-process if exact.

    Raises:
        MpOmplError subclasses: bad task parameters (unknown problem, planner, refine).
    """
    from mp_ompl.ompl import plan
    from mp_ompl.problems import load_problem
    from mp_ompl.refine.postprocess import postprocess

    problem = load_problem(task.problem) if isinstance(task.problem, str) else task.problem()
    graph, x0 = problem.graph, problem.start
    extra = {} if task.p is None else {"p": task.p}
    res = plan(
        graph, x0, planner=task.planner, seed=task.seed, time_limit_s=task.time_limit_s, **extra
    )
    if res.status != "exact":
        n = len(res.steps)
        return WorkerOutcome(
            task.seed,
            res.status,
            res.steps,
            res.states,
            res.cost,
            res.cost,
            n,
            n,
            res.time_s,
            0.0,
            res.planner,
        )
    out = postprocess(graph, x0, res.steps, refine=task.refine, prune=task.prune)
    return WorkerOutcome(
        task.seed,
        "exact",
        out.steps,
        out.states,
        out.cost_before,
        out.cost_after,
        out.nodes_before,
        out.nodes_after,
        res.time_s,
        out.time_s,
        res.planner,
    )


def _worker_main(task: Task, conn: Connection) -> None:
    try:
        outcome = run_task(task)
    except BaseException as exc:  # report anything, the parent decides
        detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        outcome = _failure(task.seed, "error", detail)
    conn.send(outcome)
    conn.close()


def _context(start_method: str | None) -> multiprocessing.context.BaseContext:
    if start_method is None:
        start_method = "forkserver" if sys.platform.startswith("linux") else "spawn"
    methods = multiprocessing.get_all_start_methods()
    if start_method not in methods:
        raise OutOfRangeError("start_method", start_method, f"one of {methods}")
    ctx = multiprocessing.get_context(start_method)
    if start_method == "forkserver":
        # imported once in the server, inherited by every forked worker
        ctx.set_forkserver_preload(["mp_ompl.refine.postprocess", "mp_ompl.ompl"])
    return ctx


def run_tasks(
    tasks: Sequence[Task],
    *,
    max_workers: int | None = None,
    timeout_s: float = 60.0,
    start_method: str | None = None,
) -> tuple[WorkerOutcome, ...]:
    """Run tasks in worker processes, one process per task, ``max_workers`` at a time.

    Args:
        tasks: the tasks; outcomes come back in the same order.
        max_workers: processes at once (default: one per task).
        timeout_s: a task still running this long after its process started is
            terminated and reported as "worker_timeout" (s).
        start_method: multiprocessing start method (default forkserver on Linux, else
            spawn; never fork, which would copy OMPL's state).

    Raises:
        OutOfRangeError: max_workers < 1, timeout_s not positive, or an unknown
            start method.
    """
    timeout = check_finite_scalar("timeout_s", timeout_s, 1e-3, math.inf)
    workers = max(len(tasks), 1) if max_workers is None else max_workers
    if not (isinstance(workers, int) and workers >= 1):
        raise OutOfRangeError("max_workers", max_workers, "integers >= 1")
    ctx = _context(start_method)
    outcomes: list[WorkerOutcome | None] = [None] * len(tasks)
    pending = list(enumerate(tasks))
    running: dict[Connection, tuple[int, multiprocessing.process.BaseProcess, float]] = {}
    try:
        while pending or running:
            while pending and len(running) < workers:
                index, task = pending.pop(0)
                recv, send = ctx.Pipe(duplex=False)
                # Every concrete context has Process; typeshed's BaseContext does not declare it.
                proc = ctx.Process(target=_worker_main, args=(task, send), daemon=True)  # type: ignore[attr-defined]
                proc.start()
                send.close()  # the child holds the write end: EOF here when it dies
                running[recv] = (index, proc, time.monotonic() + timeout)
            next_deadline = min(d for _, _, d in running.values())
            # wait() returns the objects it was given: here Connections.
            ready = wait(list(running), timeout=max(0.0, next_deadline - time.monotonic()))
            for conn in cast(list[Connection], ready):
                index, proc, _ = running.pop(conn)
                try:
                    outcomes[index] = conn.recv()
                except (EOFError, OSError):
                    proc.join(5.0)
                    outcomes[index] = _failure(
                        tasks[index].seed, "crashed", f"worker exited with code {proc.exitcode}"
                    )
                conn.close()
                proc.join(5.0)
            now = time.monotonic()
            for conn, (index, proc, deadline) in list(running.items()):
                if now >= deadline:
                    _stop(proc)
                    conn.close()
                    del running[conn]
                    outcomes[index] = _failure(
                        tasks[index].seed, "worker_timeout", f"no result after {timeout:g} s"
                    )
    finally:
        for conn, (_, proc, _) in running.items():  # only on an exception in the parent
            _stop(proc)
            conn.close()
    return tuple(o for o in outcomes if o is not None)


def _stop(proc: multiprocessing.process.BaseProcess) -> None:
    proc.terminate()
    proc.join(2.0)
    if proc.is_alive():
        proc.kill()
        proc.join(2.0)


def plan_parallel(
    problem: ProblemSpec,
    *,
    k: int = 4,
    seed: int = 0,
    time_limit_s: float = 0.5,
    planner: str = "mpg",
    p: float | None = None,
    refine: str = "nlp",
    prune: bool = True,
    max_workers: int | None = None,
    timeout_s: float | None = None,
    start_method: str | None = None,
) -> ParallelResult:
    """k searches with seeds seed, seed + 1, ..., seed + k - 1 in worker processes, each
    post-processed; the exact path of lowest refined cost wins.

    The same arguments give the same result (every task is seeded and runs in a fresh
    process), provided no search hits its time limit, which depends on the load.

    Args:
        problem: a shipped problem's name or a picklable factory of a Problem.
        k: number of searches (>= 1).
        seed: first seed.
        time_limit_s: each planner's time limit (s).
        planner, p: as for ``mp_ompl.ompl.plan``.
        refine, prune: as for :func:`postprocess`.
        max_workers: processes at once (default k).
        timeout_s: per-task limit (s) before a worker is killed; default
            2 * time_limit_s + 30 (process start, imports and post-processing included).
        start_method: see :func:`run_tasks`.

    Raises:
        OutOfRangeError: k < 1, p outside [0, 1] or a bad limit.
        UnknownNameError: unknown problem, planner or refine (checked here, before any
            process starts).
    """
    from mp_ompl.ompl import PLANNERS
    from mp_ompl.problems import problem_names
    from mp_ompl.refine.postprocess import get_refiner

    if not (isinstance(k, int) and k >= 1):
        raise OutOfRangeError("k", k, "integers >= 1")
    limit = check_finite_scalar("time_limit_s", time_limit_s, 1e-6, 3600.0)
    if p is not None and not (0.0 <= p <= 1.0):
        raise OutOfRangeError("p", p, "[0, 1]")
    if isinstance(problem, str) and problem not in problem_names():
        raise UnknownNameError("problem", problem, problem_names())
    if planner not in PLANNERS:
        raise UnknownNameError("planner", planner, PLANNERS)
    get_refiner(refine)
    t_start = time.perf_counter()
    tasks = [Task(problem, seed + i, planner, limit, p, refine, bool(prune)) for i in range(k)]
    outcomes = run_tasks(
        tasks,
        max_workers=max_workers,
        timeout_s=2.0 * limit + 30.0 if timeout_s is None else timeout_s,
        start_method=start_method,
    )
    exact = [o for o in outcomes if o.status == "exact"]
    best = min(exact, key=lambda o: (o.cost_after, o.seed)) if exact else None
    return ParallelResult(best, outcomes, time.perf_counter() - t_start)
