"""Planning next to the 1 kHz loop: a worker process (async) or in-process after a latency.

The loop sends a :class:`PlanRequest` (measured state, time, command, ground height) and
later polls for :class:`PlanReply` objects without ever waiting. A request yields up to
two replies: the feasible path as soon as the search finds it (``stage="feasible"``), then
the refined one (``stage="refined"``) when post-processing improved it.

- :class:`AsyncPlanner`: the search runs in a separate process (OMPL's bindings hold the
  GIL). A receiver thread moves replies into a :class:`PolicyBuffer`; the loop takes them
  with a try-lock and a pointer swap (OCS2's MRT hand-over), a "new" flag guarding
  against taking the same reply twice. A worker that dies, or sends nothing for
  ``hang_timeout_s`` of both the loop's (sim) time and wall time while a request is
  unanswered, is logged, killed and restarted; the latest request is re-sent. A newer
  request preempts the search in progress (and its refinement).
- :class:`LockstepPlanner`: the same computation in-process at submit time, its replies
  released ``ceil(latency_s / dt_s)`` ticks later. Deterministic: same seed, same run.

Both planners share :func:`compute_replies`, which never raises: a failure becomes an
``stage="error"`` reply.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing as mp
import threading
import time
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import pairwise
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import OutOfRangeError
from mp_ompl.path import Step

#: Iteration budget of a lockstep search (a fraction of a second of our planner).
LOCKSTEP_MAX_ITERATIONS = 50_000
#: How many of our planner's polls of the termination condition take as long as one of
#: each planner's, on the ledge's exhausted searches (``benchmarks/bench_lockstep_budget.py``
#: prints them). Ours polls every 8 iterations, OMPL's planners once per iteration, and an
#: iteration costs each planner differently; scaled so, a lockstep search of any planner
#: gets about our budget's time. With one poll count for all, a slow planner's search runs
#: into the wall cap, and its runs would depend on the machine's load.
POLL_COST_RELATIVE: dict[str, float] = {"mpg": 1.0, "rrt": 5.5, "est": 3.8, "kpiece": 2.2}
#: Replies of one request, in the order a worker sends them.
STAGES: tuple[str, ...] = ("feasible", "refined", "error")


class PlanRequest(NamedTuple):
    """One planning query.

    Attributes:
        request_id: increasing per executive (1, 2, ...).
        x: measured state (37,) = (q, v) when the request was made.
        t_s: sim time of that measurement (s).
        goal: (primitive name, ξ_d tuple): the command.
        ground_z_m: ground height the primitives' sets assume (m).
        seed: the planner's seed for this request.
        time_limit_s: search time limit (s).
        refine: post-processing: "nlp", "gradient" or "none" (pruning always runs).
        max_iterations: if > 0, the search stops after this many iterations instead
            (deterministic: lockstep mode), with 25 × time_limit_s of wall time as a cap.
        planner: ``mpg`` (ours) or one of OMPL's ``rrt``, ``kpiece``, ``est`` on the same
            SimpleSetup (``mp_ompl.ompl.PLANNERS``).
        exclude_first: primitives the path may not start with
            (``MotionPrimitiveGraph.excluding_at_start``): the executive's answer to a
            missed hand-over. An unknown name gives an "error" reply.
    """

    request_id: int
    x: np.ndarray
    t_s: float
    goal: tuple[str, tuple[float, ...]]
    ground_z_m: float
    seed: int
    time_limit_s: float
    refine: str
    max_iterations: int = 0
    planner: str = "mpg"
    exclude_first: tuple[str, ...] = ()


class PlanReply(NamedTuple):
    """One answer to a :class:`PlanRequest`.

    Attributes:
        request_id: the request's id.
        stage: "feasible", "refined" or "error".
        status: the planner's status ("exact", "timeout", ...; "error" for stage error).
        steps: the path from the request's x (empty unless exact).
        cost: Σ J of the path (nan without one).
        compute_s: wall time spent on this stage (s).
        x: the request's state (37,); t_s: its time (s).
        error: one line (stage "error"), else "".
        step_costs: J of each step along the path's predicted states (Σ = cost).
    """

    request_id: int
    stage: str
    status: str
    steps: tuple[Step, ...]
    cost: float
    compute_s: float
    x: np.ndarray
    t_s: float
    error: str = ""
    step_costs: tuple[float, ...] = ()

    @property
    def primitives(self) -> tuple[str, ...]:
        return tuple(s.primitive for s in self.steps)


@dataclass(frozen=True)
class PlannerFaults:
    """Faults injected into the planner, by request id (for tests; empty by default).

    Attributes:
        raise_on: request ids whose planning raises RuntimeError.
        delay_s: request id -> extra seconds the planner sleeps before answering.
    """

    raise_on: tuple[int, ...] = ()
    delay_s: dict[int, float] = field(default_factory=dict)


class _GraphCache:
    """Graphs of ``robot`` (a :class:`control.model.Robot`; None: the A1) by (goal, ground
    height); building one costs a few ms."""

    def __init__(self, robot=None) -> None:
        self._graphs: dict[tuple, object] = {}
        self._robot = robot
        self.builds = 0  # graphs built so far

    def get(self, goal: tuple[str, tuple[float, ...]], ground_z_m: float):
        from control.graph import quadruped_graph

        key = (goal[0], tuple(goal[1]), float(ground_z_m))
        graph = self._graphs.get(key)
        if graph is None:
            if len(self._graphs) > 64:
                self._graphs.clear()
            graph = quadruped_graph(goal[0], goal[1], ground_z_m=ground_z_m, robot=self._robot)
            self._graphs[key] = graph
            self.builds += 1
        return graph


#: Wall-time cap of an iteration-budgeted search, in multiples of its time limit.
_ITERATION_WALL_CAP = 25.0


def _step_costs(graph, states: np.ndarray) -> tuple[float, ...]:
    """J(x_{i-1}, x_i) of each step of a rollout's states (n_steps + 1, n)."""
    return tuple(float(graph.cost(a, b)) for a, b in pairwise(states))


def _plan_with_stop(graph, x: np.ndarray, request: PlanRequest, preempt=None):
    """The request's planner on ``graph`` from x, stopped by its iteration budget (if any,
    scaled by :data:`POLL_COST_RELATIVE`), its time limit (or the wall cap of a budgeted
    search) or ``preempt()``."""
    from ompl import base as ob

    from mp_ompl.ompl import PlanningSetup
    from mp_ompl.ompl.planner import PTC_PERIOD

    setup = PlanningSetup(graph)
    x0 = setup.set_start(x)
    planner = setup.make_planner(request.planner, seed=request.seed)
    setup.simple_setup.setPlanner(planner)
    polls = [0]
    if request.max_iterations > 0:
        ours = request.max_iterations / PTC_PERIOD  # our planner's polls
        budget = ours / POLL_COST_RELATIVE[request.planner]
        deadline = time.perf_counter() + _ITERATION_WALL_CAP * request.time_limit_s
    else:
        budget = math.inf
        deadline = time.perf_counter() + request.time_limit_s

    def stop() -> bool:
        polls[0] += 1
        if polls[0] > budget or time.perf_counter() > deadline:
            return True
        return preempt is not None and preempt()

    status = setup.simple_setup.solve(ob.PlannerTerminationCondition(stop))
    return setup.result(status, x0, planner.getName())


def compute_replies(
    request: PlanRequest,
    cache: _GraphCache,
    faults: PlannerFaults | None = None,
    preempt: Callable[[], bool] | None = None,
    timing: dict | None = None,
) -> Iterator[PlanReply]:
    """Plan (and then post-process) ``request``; yields the feasible reply, then the
    refined one when it is cheaper. ``preempt()`` True (a newer request is waiting) stops
    the search (status "preempted") and skips the refinement. Never raises: a failure
    yields one "error" reply.

    ``timing`` (a dict, filled in as the stages end): request_id; graph_s (graph lookup
    or build), search_s (the search), feasible_s (the feasible reply's compute_s);
    refine_s (post-processing, pruning included, whether or not it was cheaper; None when
    it did not run), prune_s, nlp_s (the refiner's share), cost_before, cost_after,
    refined (a "refined" reply was yielded); graph_built (the graph was built, not found
    in ``cache``), solver_builds (refiner solvers built for this request). Times in s,
    wall unless named ``*_cpu_s`` (the thread's CPU time)."""
    from mp_ompl.refine import get_refiner, postprocess

    x = np.asarray(request.x, dtype=float)
    t0 = time.perf_counter()
    c0 = time.thread_time()
    if timing is None:
        timing = {}
    timing.update(request_id=request.request_id, refine_s=None, refined=False)
    try:
        if faults is not None:
            if request.request_id in faults.raise_on:
                raise RuntimeError(f"injected planner fault on request {request.request_id}")
            delay = faults.delay_s.get(request.request_id, 0.0)
            if delay > 0.0:
                time.sleep(delay)
        builds = cache.builds
        graph = cache.get(request.goal, request.ground_z_m)
        timing["graph_built"] = cache.builds > builds
        if request.exclude_first:
            graph = graph.excluding_at_start(request.exclude_first)
        t_graph = time.perf_counter()
        timing["graph_s"] = t_graph - t0
        result = _plan_with_stop(graph, x, request, preempt)
        timing["search_s"] = time.perf_counter() - t_graph
        timing["search_cpu_s"] = time.thread_time() - c0
        exact = result.status == "exact"
        status = result.status
        if not exact and preempt is not None and preempt():
            status = "preempted"
        yield PlanReply(
            request.request_id,
            "feasible",
            status,
            tuple(result.steps) if exact else (),
            float(result.cost) if exact else math.nan,
            time.perf_counter() - t0,
            x,
            request.t_s,
            step_costs=_step_costs(graph, result.states) if exact else (),
        )
        timing["feasible_s"] = time.perf_counter() - t0
        if not exact or (preempt is not None and preempt()):
            return
        t1 = time.perf_counter()
        c1 = time.thread_time()
        solvers = getattr(get_refiner(request.refine), "cache", None)
        solver_builds = 0 if solvers is None else solvers.builds
        out = postprocess(graph, x, result.steps, refine=request.refine, prune=True)
        timing.update(
            solver_builds=0 if solvers is None else solvers.builds - solver_builds,
            refine_s=time.perf_counter() - t1,
            refine_cpu_s=time.thread_time() - c1,
            prune_s=out.prune_time_s,
            nlp_s=out.refine_time_s,
            cost_before=float(out.cost_before),
            cost_after=float(out.cost_after),
        )
        if out.verified and out.cost_after < result.cost - 1e-9:
            timing["refined"] = True
            yield PlanReply(
                request.request_id,
                "refined",
                "exact",
                tuple(out.steps),
                float(out.cost_after),
                time.perf_counter() - t1,
                x,
                request.t_s,
                step_costs=_step_costs(graph, out.states),
            )
    except Exception as exc:  # the loop must survive any planner failure
        detail = f"{type(exc).__name__}: {exc}".splitlines()[0][:300]
        yield PlanReply(
            request.request_id,
            "error",
            "error",
            (),
            math.nan,
            time.perf_counter() - t0,
            x,
            request.t_s,
            detail,
        )


class PolicyBuffer:
    """OCS2-MRT-style hand-over of replies from a receiver thread to the loop.

    ``put`` (receiver) stores the latest reply under the lock and raises the "new" flag;
    ``take`` (loop) reads the flag without locking, then try-locks (never blocks) and
    swaps the pointer out, lowering the flag so the same reply is never taken twice.
    Replies queue (at most a few) so that a feasible reply is not lost behind its
    refined successor.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._pending: deque[PlanReply] = deque(maxlen=8)
        self._new = False

    def put(self, reply: PlanReply) -> None:
        with self._lock:
            self._pending.append(reply)
            self._new = True

    def take(self) -> PlanReply | None:
        if not self._new:
            return None
        if not self._lock.acquire(blocking=False):
            return None  # the receiver is writing: try again next tick
        try:
            reply = self._pending.popleft() if self._pending else None
            self._new = bool(self._pending)
            return reply
        finally:
            self._lock.release()


class PlannerEvent(NamedTuple):
    """Something the planner host noticed (for the executive's event log)."""

    kind: str  # "worker_started", "worker_died", "worker_hung", "worker_restarted"
    detail: str


def warm_planner(
    request: PlanRequest, cache: _GraphCache, search: bool = True, sequences: bool = True
) -> dict:
    """Build what ``request`` needs before the loop asks: its graph (into ``cache``),
    the refiner's transfer functions on it, with ``sequences`` the refiner's solvers of
    the short sequences (the goal alone, and each other primitive then the goal) and,
    with ``search``, a throwaway search and post-processing from its state (the solver
    of the path found is then built too). Returns its timing (see
    :func:`compute_replies`; ``prepare_s``: the refiner's preparation, ``error``: one line
    if the search failed, which leaves the planner usable)."""
    from mp_ompl.refine import get_refiner

    t0 = time.perf_counter()
    graph = cache.get(request.goal, request.ground_z_m)
    refiner = get_refiner(request.refine)
    if refiner is not None and hasattr(refiner, "prepare"):
        goal = request.goal[0]
        short = [(goal,), *((name, goal) for name in graph.names if name != goal)]
        refiner.prepare(graph, short if sequences else ())
    timing: dict = {"prepare_s": time.perf_counter() - t0}
    if search:
        for reply in compute_replies(request, cache, timing=timing):
            if reply.stage == "error":
                timing["error"] = reply.error
    timing["warm_up_s"] = time.perf_counter() - t0
    return timing


def _warm_all(requests: tuple[PlanRequest, ...], cache: _GraphCache) -> dict | None:
    """:func:`warm_planner` on each request; the first's timing, with ``warm_up_s`` the
    total and ``ground_z_m`` the heights warmed (m)."""
    if not requests:
        return None
    t0 = time.perf_counter()
    info = [warm_planner(r, cache) for r in requests]
    out = dict(info[0])
    out["warm_up_s"] = time.perf_counter() - t0
    out["ground_z_m"] = [float(r.ground_z_m) for r in requests]
    return out


def _worker_main(
    conn, faults: PlannerFaults, robot_spec=None, warm: tuple[PlanRequest, ...] = ()
) -> None:
    """Worker process: (warm up on ``warm``, then) answer requests, newest first (older
    pending ones are dropped). ``robot_spec``: the robot's (description, control params),
    or None for the A1. Messages are (kind, payload, monotonic_ns at send)."""
    import mp_ompl.ompl
    import mp_ompl.refine  # noqa: F401

    robot = None
    if robot_spec is not None:
        from control.model import robot_for

        robot = robot_for(*robot_spec)
    cache = _GraphCache(robot)
    info = _warm_all(warm, cache)
    conn.send(("ready", info, time.monotonic_ns()))
    while True:
        try:
            request = conn.recv()
            while conn.poll(0):  # only the newest request matters
                request = conn.recv()
        except (EOFError, OSError):
            return
        if request is None:
            return
        timing: dict = {}
        try:
            for reply in compute_replies(request, cache, faults, conn.poll, timing):
                conn.send(("reply", reply, time.monotonic_ns()))
            conn.send(("timing", timing, time.monotonic_ns()))
        except (BrokenPipeError, OSError):
            return


class AsyncPlanner:
    """The planner in a separate process; every method returns at once.

    Args:
        faults: injected faults (tests).
        hang_timeout_s: time without any reply while a request is unanswered after which
            the worker counts as hung (s), in sim time and in wall time both (a run
            faster than real time must not call a 1 s NLP refinement a hang).
        start_timeout_s: wall time :meth:`start` waits for the worker's first "ready"
            (after its warm-up, if any).
        context: multiprocessing start method ("fork" is fastest to restart).
        robot: the :class:`control.model.Robot` whose graphs are planned on (None: the
            A1); the worker rebuilds it from its description and parameters.

    Attributes:
        timings: per answered request, the worker's timing dict (see
            :func:`compute_replies`) plus ``handoff_s``: wall time from the worker's
            send of the request's last reply to the receiver thread's receipt (s).
        warm_up_info: the first warm-up request's timing (see :func:`warm_planner`),
            with ``warm_up_s`` the whole warm-up's wall time and ``ground_z_m`` the
            heights warmed; None without a warm-up.
        ready: the worker said it is ready (after its warm-up).

    Raises:
        OutOfRangeError: a timeout not positive.
    """

    lockstep = False

    def __init__(
        self,
        faults: PlannerFaults | None = None,
        *,
        hang_timeout_s: float = 1.5,
        start_timeout_s: float = 60.0,
        context: str = "fork",
        robot=None,
    ) -> None:
        self._robot_spec = None if robot is None else (robot.description, robot.params)
        for name, value in (
            ("hang_timeout_s", hang_timeout_s),
            ("start_timeout_s", start_timeout_s),
        ):
            if not (math.isfinite(value) and value > 0.0):
                raise OutOfRangeError(name, value, "(0, inf) s")
        self.faults = faults or PlannerFaults()
        self.hang_timeout_s = float(hang_timeout_s)
        self.start_timeout_s = float(start_timeout_s)
        self._ctx = mp.get_context(context)
        self._buffer = PolicyBuffer()
        self._events: deque[PlannerEvent] = deque()
        self._process = None
        self._conn = None
        self._thread = None
        self._latest: PlanRequest | None = None
        self._waiting_since_s: float | None = None  # sim time since no reply came
        self._waiting_since_wall = 0.0
        self._answered_id = 0  # written by the receiver thread (an int store is atomic)
        self._replies = 0
        self._replies_seen = 0
        self._generation = 0
        self.restarts = 0
        self.timings: list[dict] = []
        self.warm_up_info: dict | None = None
        self.ready = False
        self._last_handoff_s = math.nan

    # -- lifecycle ---------------------------------------------------------------------

    def start(self, warm_up: PlanRequest | Sequence[PlanRequest] | None = None) -> None:
        """Start (or restart) the worker; waits for its "ready" only on the first start.

        ``warm_up``: requests (one or several, e.g. one per ground height) the worker
        answers for itself (see :func:`warm_planner`) before it reports ready, so that
        the loop's first requests meet a warm planner.
        """
        if isinstance(warm_up, PlanRequest):
            warm_up = (warm_up,)
        warm = tuple(warm_up or ())
        # Import the planner here so that a forked worker inherits it: a restart then
        # costs a fork (~ms), not OMPL's and CasADi's imports (~1 s).
        import mp_ompl.ompl
        import mp_ompl.refine  # noqa: F401

        parent, child = self._ctx.Pipe(duplex=True)
        self._generation += 1
        process = self._ctx.Process(
            target=_worker_main,
            args=(child, self.faults, self._robot_spec, warm),
            daemon=True,
            name="loco-planner",
        )
        process.start()
        child.close()
        self._process, self._conn = process, parent
        generation = self._generation
        first = self._thread is None
        ready = threading.Event()
        self._thread = threading.Thread(
            target=self._receive, args=(parent, generation, ready), daemon=True
        )
        self._thread.start()
        if first:
            ready.wait(self.start_timeout_s)
        self._events.append(PlannerEvent("worker_started", f"pid {process.pid}"))

    def _receive(self, conn, generation: int, ready: threading.Event) -> None:
        while True:
            try:
                kind, payload, sent_ns = conn.recv()  # blocking read: releases the GIL
            except (EOFError, OSError, TypeError, ValueError):
                return
            handoff_s = 1e-9 * (time.monotonic_ns() - sent_ns)
            if generation != self._generation:
                return
            if kind == "ready":
                if payload is not None:  # a restart's worker is not warmed: keep the first's
                    self.warm_up_info = payload
                self.ready = True
                ready.set()
                self._replies += 1  # alive: restarts the hang clock
            elif kind == "reply":
                self._answered_id = max(self._answered_id, payload.request_id)
                self._replies += 1
                self._last_handoff_s = handoff_s
                self._buffer.put(payload)
            elif kind == "timing":
                payload["handoff_s"] = self._last_handoff_s
                self.timings.append(payload)

    def close(self) -> None:
        """Stop the worker (joins it briefly, then kills it)."""
        self._generation += 1
        if self._conn is not None:
            with contextlib.suppress(BrokenPipeError, OSError):
                self._conn.send(None)
        if self._process is not None:
            self._process.join(0.5)
            if self._process.is_alive():
                self._process.kill()
                self._process.join(1.0)
        if self._conn is not None:
            self._conn.close()
        self._process = self._conn = None

    @property
    def pid(self) -> int | None:
        return None if self._process is None else self._process.pid

    # -- the loop's side -----------------------------------------------------------------

    def submit(self, request: PlanRequest, tick: int) -> None:
        """Send ``request`` (never blocks on the worker; a dead pipe triggers a restart)."""
        del tick
        self._latest = request
        if self._waiting_since_s is None:
            self._waiting_since_s = float(request.t_s)
            self._waiting_since_wall = time.perf_counter()
        try:
            self._conn.send(request)
        except (BrokenPipeError, OSError, AttributeError) as exc:
            self._restart("worker_died", f"send failed: {type(exc).__name__}")

    def poll(self, tick: int) -> PlanReply | None:
        """The next reply, or None; never waits."""
        del tick
        return self._buffer.take()

    def check_health(self, t_s: float) -> None:
        """Restart a dead or hung worker (call it every few ticks at sim time ``t_s``)."""
        if self._process is None:
            return
        if not self._process.is_alive():
            self._restart("worker_died", f"exit code {self._process.exitcode}")
            return
        latest = 0 if self._latest is None else self._latest.request_id
        if self._answered_id >= latest:
            self._waiting_since_s = None
        elif self._replies != self._replies_seen:
            # it is alive and answering: restart the clocks
            self._waiting_since_s = t_s
            self._waiting_since_wall = time.perf_counter()
        self._replies_seen = self._replies
        if (
            self._waiting_since_s is not None
            and t_s - self._waiting_since_s > self.hang_timeout_s
            and time.perf_counter() - self._waiting_since_wall > self.hang_timeout_s
        ):
            self._restart("worker_hung", f"no reply for {self.hang_timeout_s:g} s", t_s)

    def events(self) -> list[PlannerEvent]:
        out = list(self._events)
        self._events.clear()
        return out

    def _restart(self, kind: str, detail: str, t_s: float | None = None) -> None:
        self._events.append(PlannerEvent(kind, detail))
        old = self._process
        self._generation += 1
        if old is not None and old.is_alive():
            old.kill()
        if self._conn is not None:
            self._conn.close()
        if old is not None:
            old.join(0.05)
        self.restarts += 1
        self._waiting_since_s = None
        self._answered_id = 0
        self._replies = self._replies_seen = 0
        self.start()
        self._events.append(PlannerEvent("worker_restarted", f"restart {self.restarts}"))
        if self._latest is not None:
            # the request was lost with the worker: send it again (it is answered only if
            # its first transfer still applies when it comes back)
            self.submit(self._latest, 0)
            if t_s is not None:
                self._waiting_since_s = t_s
                self._waiting_since_wall = time.perf_counter()


class LockstepPlanner:
    """The planner in-process, its replies released after a fixed latency (deterministic).

    Args:
        latency_s: delay between a request and its feasible reply (s of sim time, rounded
            up to whole ticks); the refined reply follows one more latency later.
        dt_s: tick length (s).
        faults: injected faults; a delay fault adds its seconds (rounded up to ticks) to
            the release instead of sleeping.
        max_iterations: every search stops after this many iterations rather than at its
            time limit, so that the run does not depend on the machine's speed.
        robot: the :class:`control.model.Robot` whose graphs are planned on (None: the A1).

    Raises:
        OutOfRangeError: latency negative or dt not positive.
    """

    lockstep = True

    def __init__(
        self,
        latency_s: float = 0.02,
        dt_s: float = 0.001,
        faults: PlannerFaults | None = None,
        max_iterations: int = LOCKSTEP_MAX_ITERATIONS,
        robot=None,
    ) -> None:
        if not (math.isfinite(latency_s) and latency_s >= 0.0):
            raise OutOfRangeError("latency_s", latency_s, "[0, inf) s")
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise OutOfRangeError("dt_s", dt_s, "(0, inf) s")
        if not (isinstance(max_iterations, int) and max_iterations >= 1):
            raise OutOfRangeError("max_iterations", max_iterations, "integers >= 1")
        self.max_iterations = max_iterations
        self.latency_ticks = max(1, math.ceil(latency_s / dt_s - 1e-9))
        self.dt_s = float(dt_s)
        self.faults = faults or PlannerFaults()
        self._cache = _GraphCache(robot)
        self._queue: list[tuple[int, int, PlanReply]] = []  # (release tick, order, reply)
        self._order = 0
        self.restarts = 0
        self.pid = None
        self.timings: list[dict] = []
        self.warm_up_info: dict | None = None
        self.ready = True

    def start(self, warm_up: PlanRequest | Sequence[PlanRequest] | None = None) -> None:
        """With ``warm_up``: build its (their) graphs and the refiner's transfer functions
        (no search, no solvers: the run stays what it was without them)."""
        if isinstance(warm_up, PlanRequest):
            warm_up = (warm_up,)
        t0 = time.perf_counter()
        for request in warm_up or ():
            info = warm_planner(request, self._cache, search=False, sequences=False)
            if self.warm_up_info is None:
                self.warm_up_info = info
        if self.warm_up_info is not None:
            self.warm_up_info["warm_up_s"] = time.perf_counter() - t0

    def close(self) -> None:
        self._queue.clear()

    def submit(self, request: PlanRequest, tick: int) -> None:
        request = request._replace(max_iterations=self.max_iterations)
        extra = math.ceil(self.faults.delay_s.get(request.request_id, 0.0) / self.dt_s - 1e-9)
        no_sleep = PlannerFaults(self.faults.raise_on, {})
        release = tick + self.latency_ticks + extra
        timing: dict = {}
        for reply in compute_replies(request, self._cache, no_sleep, timing=timing):
            self._queue.append((release, self._order, reply))
            self._order += 1
            release += self.latency_ticks
        self.timings.append(timing)
        self._queue.sort(key=lambda item: (item[0], item[1]))

    def poll(self, tick: int) -> PlanReply | None:
        if self._queue and self._queue[0][0] <= tick:
            return self._queue.pop(0)[2]
        return None

    def check_health(self, t_s: float) -> None:
        pass

    def events(self) -> list[PlannerEvent]:
        return []


def make_planner(
    mode: str, *, dt_s: float = 0.001, latency_s: float = 0.02, faults=None, robot=None, **kw
) -> AsyncPlanner | LockstepPlanner:
    """``"async"`` → :class:`AsyncPlanner`, ``"lockstep"`` → :class:`LockstepPlanner`,
    planning on ``robot``'s graphs (None: the A1).

    Raises:
        UnknownNameError: another mode.
    """
    from mp_ompl.errors import UnknownNameError

    if mode == "async":
        return AsyncPlanner(faults, robot=robot, **kw)
    if mode == "lockstep":
        return LockstepPlanner(latency_s, dt_s, faults, robot=robot)
    raise UnknownNameError("mode", mode, ("async", "lockstep"))


PlannerFactory = Callable[[], AsyncPlanner | LockstepPlanner]
