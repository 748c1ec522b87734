"""Run a named experiment closed loop: the executive, a planner host and the simulated A1."""

from __future__ import annotations

import copy
import gc
import math
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from control.kinematics import heading_speed_rows, tilt_rows
from loco.executive import DAMPING, PRIMITIVE_INDEX, Executive, ExecutiveConfig
from loco.experiments import get_experiment
from loco.experiments.base import (
    CONVERGED_WINDOW_S,
    HEIGHT_TOL_M,
    MIN_ACTIVE_S,
    STAND_HEIGHT_TOL_M,
    STAND_TILT_TOL_RAD,
    WALK_SPEED_TOL_MPS,
    WALK_TILT_TOL_RAD,
    Experiment,
)
from loco.ground import quantise_ground_m, spawn_ground_height_m
from loco.planning_worker import PlannerFaults, PlanRequest, make_planner
from loco.switches import classify_logged_switches, uncertified_moves
from mp_ompl.errors import OutOfRangeError, UnknownNameError

if TYPE_CHECKING:
    from loco.robots.bundle import RobotBundle

MODES: tuple[str, ...] = ("async", "lockstep")
MAX_DURATION_S = 600.0
#: Video frame rate (1/s) and size (pixels) of --out's video.mp4.
VIDEO_FPS = 30.0
VIDEO_SIZE = (480, 360)
#: A paced loop sleeps when it is this far ahead of real time (s).
PACE_SLACK_S = 0.002
#: Runs longer than this (s of sim time) show a progress bar on a terminal.
PROGRESS_MIN_S = 3.0
#: A tick over this much of the executive's time (s) counts in ``over_1ms``.
TICK_BUDGET_S = 1e-3
#: Generation-0 threshold of the garbage collector during the loop (Python's default is
#: 700 allocations): with everything built before the loop frozen, the loop's own cyclic
#: garbage is collected between ticks every :data:`GC_COLLECT_TICKS` ticks instead.
LOOP_GC_THRESHOLD = 1_000_000
#: The loop collects generation 0 between ticks this often (ticks).
GC_COLLECT_TICKS = 1000


@dataclass(frozen=True)
class FaultInjection:
    """Faults injected into a run (tests and benchmarks).

    Attributes:
        planner: faults inside the planner (raise / delay by request id).
        kill_worker_at_s: sim times at which the async worker process is SIGKILLed.
        nan_state_s: (start, duration) (s) during which the executive is fed NaN in q.
    """

    planner: PlannerFaults = field(default_factory=PlannerFaults)
    kill_worker_at_s: tuple[float, ...] = ()
    nan_state_s: tuple[float, float] | None = None


class TickLog(NamedTuple):
    """Per-tick records (n ticks).

    t_s (n,), q (n, 19), v (n, 18), tau_nm (n, 12), contacts (n, 4) bool, active (n,) int8
    (index in PRIMITIVE_INDEX, -1 damping), ground_z_m (n,), tick_s (n,) the executive's
    wall time per tick (controller + executive, physics excluded), tick_cpu_s (n,) the
    same in the loop thread's CPU time (excludes time the OS gave to other processes),
    replan (n,) bool (a request
    was sent), disturbance_n (n,) the norm of the scheduled disturbance force (N),
    fell (n,) bool.
    """

    t_s: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau_nm: np.ndarray
    contacts: np.ndarray
    active: np.ndarray
    ground_z_m: np.ndarray
    tick_s: np.ndarray
    tick_cpu_s: np.ndarray
    replan: np.ndarray
    disturbance_n: np.ndarray
    fell: np.ndarray


class ExperimentResult(NamedTuple):
    """What a run gives (see :func:`run_experiment`); ``summary()`` is its JSON.

    plan_ms: compute time of every request's first reply (the search, whatever its
    status: a search from a state no path leaves runs to its limit); plan_exact_ms: the
    same over the replies that carried a path. plan_refined_ms: compute time of the
    post-processing (pruning + refinement) of every feasible path that got one, whether
    or not it was cheaper (only cheaper ones are sent as "refined" replies); n: how many.
    first_reply: the loop's first request's feasible reply: compute_ms (worker wall),
    search_cpu_ms (its CPU time), latency_ms (sim time from the request to its receipt),
    status; warm_up_ms: the planner's warm-up before the loop (None without one).
    tick_ms: the executive's *wall* time per tick (controller + executive, physics
    excluded): median, p99, p999, max (ms), over_1ms (ticks over 1 ms) and over_1ms_frac
    (their share); tick_cpu_ms: the same statistics in the loop thread's *CPU* time (time
    the OS gave to others excluded). deadline_misses: ticks whose executive wall time
    exceeded the tick period dt_s, counted in the loop; paced_late_ticks: paced runs,
    ticks that started more than one period behind real time (None unpaced). gc:
    collections by generation during the loop and their longest pause (ms), the loop's
    own between-tick collections included. recover_s: from the onset of the last
    disturbance (the start if none) to the final entry into the commanded primitive (0
    if the disturbance never took it out), None if it does not end there. responses: per
    disturbance, the primitives entered until the next one. uncertified: the switches
    that started a primitive outside its S, Roll or damping, ``{t_s, kind, primitive}``
    each (empty when every switch was certified; :mod:`loco.switches`).
    """

    experiment: str
    seed: int
    mode: str
    success: bool
    timeline: list[dict]
    replans: int
    plan_ms: dict[str, float | None]
    plan_exact_ms: dict[str, float | None]
    plan_refined_ms: dict[str, float | None]
    first_reply: dict[str, object] | None
    warm_up_ms: float | None
    recover_s: float | None
    fell: bool
    tick_ms: dict[str, float]
    tick_cpu_ms: dict[str, float]
    deadline_misses: int
    paced_late_ticks: int | None
    gc: dict[str, object]
    real_time_factor: float
    duration_s: float
    distance_m: float
    falls: int
    converged: dict[str, object]
    responses: list[dict]
    faults: list[dict]
    planner_restarts: int
    uncertified: list[dict]
    log: TickLog
    events: list[dict]

    def summary(self) -> dict[str, object]:
        """The JSON-able summary (no log, no events)."""
        out = self._asdict()
        del out["log"], out["events"]
        return out


def judge_converged(exp: Experiment, ex: Executive, log: TickLog, n: int) -> dict[str, object]:
    """The success test of the experiments' docstrings, over the run's first n ticks."""
    cmd = ex.command
    out: dict[str, object] = {
        "commanded_active": ex.commanded_active,
        "active_for_s": float(log.t_s[n - 1] - ex.active_since_s) if n else 0.0,
    }
    window = max(1, round(CONVERGED_WINDOW_S / ex.config.dt_s))
    lo = max(0, n - window)
    idx = np.arange(lo, n, 10)
    if idx.size == 0:
        out["ok"] = False
        return out
    xi = np.asarray(cmd.args)
    in_s = 0
    for k in idx:
        p = ex.primitives_at(float(log.ground_z_m[k]))[cmd.primitive]
        x = np.concatenate([log.q[k], log.v[k]])
        in_s += bool(p.safe_roa.contains(x, xi))
    share = in_s / idx.size
    q, v = log.q[lo:n], log.v[lo:n]
    height = float(np.mean(q[:, 2] - log.ground_z_m[lo:n]))
    out["in_S_share"] = share
    out["height_m"] = height
    ok = bool(out["commanded_active"]) and out["active_for_s"] >= MIN_ACTIVE_S
    ok = ok and not bool(log.fell[lo:n].any())
    tilt = float(np.mean(tilt_rows(q)))
    out["tilt_rad"] = tilt
    if cmd.primitive == "walk":
        speed = float(np.mean(heading_speed_rows(q, v)))
        out["speed_mps"] = speed
        ok = ok and abs(speed - cmd.args[1]) <= WALK_SPEED_TOL_MPS
        ok = ok and abs(height - cmd.args[0]) <= HEIGHT_TOL_M and tilt <= WALK_TILT_TOL_RAD
    elif cmd.primitive == "stand":
        ok = ok and abs(height - cmd.args[0]) <= STAND_HEIGHT_TOL_M and tilt <= STAND_TILT_TOL_RAD
    out["ok"] = bool(ok)
    return out


def _open_video(sim, out_dir: Path, ex: Executive):
    """(renderer, writer) for out_dir/video.mp4, or (None, None) with the reason logged."""
    from sim.render import OffscreenRenderer, rendering_unavailable_reason
    from sim.video import Mp4Writer, video_unavailable_reason

    reason = rendering_unavailable_reason() or video_unavailable_reason()
    if reason is None:
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
            renderer = OffscreenRenderer(sim.model, width=VIDEO_SIZE[0], height=VIDEO_SIZE[1])
        except Exception as exc:  # rendering is optional: say why and go on
            reason = f"{type(exc).__name__}: {exc}"
        else:
            try:
                writer = Mp4Writer(
                    out_dir / "video.mp4", width=VIDEO_SIZE[0], height=VIDEO_SIZE[1], fps=VIDEO_FPS
                )
            except Exception as exc:
                renderer.close()
                reason = f"{type(exc).__name__}: {exc}"
            else:
                return renderer, writer
    ex.events.append({"t_s": 0.0, "type": "video_unavailable", "reason": str(reason)[:300]})
    return None, None


def _thread_time_overhead_s() -> float:
    """Median cost of one time.thread_time() reading (s), subtracted from each sample."""
    samples = []
    for _ in range(21):
        a = time.thread_time()
        samples.append(time.thread_time() - a)
    return float(np.median(samples))


def tick_stats_ms(tick_s: np.ndarray, budget_s: float = TICK_BUDGET_S) -> dict[str, float]:
    """Statistics of per-tick times ``tick_s`` (n,) (s; NaN entries ignored).

    Returns:
        median, p99, p999, max (ms); over_1ms: how many ticks took more than ``budget_s``
        (the key keeps the 1 kHz budget's name); over_1ms_frac: their share of the ticks
        (NaN for no ticks, as are the others).
    """
    t = np.asarray(tick_s, dtype=float)
    t = t[np.isfinite(t)]
    if t.size == 0:
        nan = math.nan
        return {
            "median": nan,
            "p99": nan,
            "p999": nan,
            "max": nan,
            "over_1ms": 0,
            "over_1ms_frac": nan,
        }
    ms = t * 1e3
    over = int(np.count_nonzero(t > budget_s))
    return {
        "median": float(np.median(ms)),
        "p99": float(np.percentile(ms, 99)),
        "p999": float(np.percentile(ms, 99.9)),
        "max": float(ms.max()),
        "over_1ms": over,
        "over_1ms_frac": over / t.size,
    }


def median_p95_ms(values_s) -> dict[str, float | None]:
    """{"median", "p95"} (ms) of ``values_s`` (s), None for none, and ``n``."""
    v = np.asarray(list(values_s), dtype=float) * 1e3
    if v.size == 0:
        return {"median": None, "p95": None, "n": 0}
    return {"median": float(np.median(v)), "p95": float(np.percentile(v, 95)), "n": int(v.size)}


class GcWatch:
    """Counts the garbage collector's runs (by generation) and their longest pause while
    installed (``with GcWatch() as w``), in any thread of the process.

    Attributes:
        collections: runs per generation [gen0, gen1, gen2].
        max_pause_s: the longest run (s, wall).
        total_pause_s: all runs (s, wall).
    """

    def __init__(self) -> None:
        self.collections = [0, 0, 0]
        self.max_pause_s = 0.0
        self.total_pause_s = 0.0
        self._t0 = 0.0

    def _callback(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._t0 = time.perf_counter()
            return
        pause = time.perf_counter() - self._t0
        self.collections[info["generation"]] += 1
        self.total_pause_s += pause
        if pause > self.max_pause_s:
            self.max_pause_s = pause

    def __enter__(self) -> GcWatch:
        gc.callbacks.append(self._callback)
        return self

    def __exit__(self, *exc) -> None:
        gc.callbacks.remove(self._callback)

    def summary(self) -> dict[str, object]:
        """{"collections": [g0, g1, g2], "max_pause_ms", "total_pause_ms"}."""
        return {
            "collections": list(self.collections),
            "max_pause_ms": 1e3 * self.max_pause_s,
            "total_pause_ms": 1e3 * self.total_pause_s,
        }


def _disturbance_norms(disturbances, n: int, dt_s: float) -> np.ndarray:
    out = np.zeros(n)
    for d in disturbances:
        plan = d.schedule(dt_s)
        out[plan.first_step : min(plan.end_step, n)] += float(np.linalg.norm(plan.force_world_n))
    return out


def _check_args(name: str, seed: int, duration_s: float | None, mode: str, exp: Experiment):
    if mode not in MODES:
        raise UnknownNameError("mode", mode, MODES)
    if not (isinstance(seed, (int, np.integer)) and 0 <= int(seed) < 2**31):
        raise OutOfRangeError("seed", seed, "[0, 2**31) (int)")
    duration = exp.duration_s if duration_s is None else float(duration_s)
    if not (math.isfinite(duration) and 0.0 < duration <= MAX_DURATION_S):
        raise OutOfRangeError("duration_s", duration_s, f"(0, {MAX_DURATION_S:g}] s")
    return duration


#: Methods of :func:`run_experiment`: the executive (``mpg``) and the baselines.
METHODS = ("mpg", "fsm", "single")


def run_experiment(
    name: str | Experiment,
    seed: int = 0,
    duration_s: float | None = None,
    mode: str = "lockstep",
    out_dir: str | Path | None = None,
    *,
    config: ExecutiveConfig | None = None,
    latency_s: float = 0.02,
    faults: FaultInjection | None = None,
    progress: bool | None = None,
    pace: bool = False,
    method: str = "mpg",
    robot: RobotBundle | str | None = None,
    warm_up: bool = True,
    gc_control: bool = True,
) -> ExperimentResult:
    """Run experiment ``name`` with ``seed`` for ``duration_s`` (s; None: its default) with
    the planner ``mode`` ("async": worker process; "lockstep": in-process after
    ``latency_s``, deterministic).

    With ``out_dir``, write the per-tick log (log.npz), the events (events.jsonl), the
    summary (summary.json), the timeline figure (timeline.png) and, where offscreen
    rendering works, video.mp4 (30 fps, rendered between ticks: it lowers the real-time
    factor, not the tick times). ``pace``: hold the loop to real time (sleeping when
    ahead), so that an async planner's latency meets the robot as it would on hardware;
    otherwise the loop runs as fast as it can. ``progress``: a tqdm bar (default: on a
    terminal, for runs longer than 3 s). ``name`` may also be an :class:`Experiment` (the
    campaigns build theirs per trial). ``method``: ``mpg`` (the executive; its search is
    ``config.planner``), or a baseline on the same controllers, ``fsm`` (the recovery
    state machine) or ``single`` (the commanded primitive alone); the baselines never plan.
    ``robot``: the robot bundle or its name (:func:`loco.robots.resolve_bundle`; None: the
    A1); the experiment's command is its nominal one where the experiment names only the
    primitive.
    ``warm_up``: before the loop's clock starts, the planner builds the start's graph
    and solvers and runs a throwaway search and refinement from the start state (async:
    in the worker, waited for; lockstep: the graph and the refiner's transfer functions
    only, which leaves the run as it was), so that the first request is not a cold one.
    ``gc_control``: everything built before the loop is frozen out of the garbage
    collector's reach (``gc.freeze``), automatic collection is held back during the loop
    and the loop collects the young generation between ticks (every
    :data:`GC_COLLECT_TICKS` ticks, outside the executive's timing); the collector's
    settings are restored afterwards.

    Raises:
        UnknownNameError: unknown experiment, mode, method or robot.
        OutOfRangeError: seed or duration out of range.
    """
    from loco.robots import resolve_bundle
    from sim import PhysicsDivergedError

    exp = name if isinstance(name, Experiment) else get_experiment(name)
    bundle = resolve_bundle(robot)
    command = exp.command_for(bundle)
    if method not in METHODS:
        raise UnknownNameError("method", method, METHODS)
    duration = _check_args(exp.name, seed, duration_s, mode, exp)
    faults = faults or FaultInjection()
    config = config or ExecutiveConfig()
    rng = np.random.default_rng(int(seed))
    sim = bundle.make_sim(exp.arena, int(seed))
    start = exp.start(sim, rng)
    disturbances = exp.disturbances(rng)
    sim.reset(initial_state=start, disturbances=disturbances)
    if method == "mpg":
        planner = make_planner(
            mode, dt_s=sim.dt_s, latency_s=latency_s, faults=faults.planner, robot=bundle.robot()
        )
    else:
        planner = _NoPlanner()
    n = round(duration / sim.dt_s)
    log = TickLog(
        np.zeros(n),
        np.zeros((n, 19)),
        np.zeros((n, 18)),
        np.zeros((n, 12)),
        np.zeros((n, 4), dtype=bool),
        np.full(n, -1, dtype=np.int8),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n, dtype=bool),
        _disturbance_norms(disturbances, n, sim.dt_s),
        np.zeros(n, dtype=bool),
    )
    if method == "mpg":
        ex = Executive(
            command,
            planner,
            ground_z_m=spawn_ground_height_m(sim),
            seed=int(seed),
            config=config,
            robot=bundle.robot(),
        )
    else:
        from loco.baselines.policy import BaselinePolicy

        ex = BaselinePolicy(
            method,
            command,
            ground_z_m=spawn_ground_height_m(sim),
            config=config,
            robot=bundle.robot(),
            stand_up_xi=bundle.commands.stand_xi,
        )
    if method == "mpg" and warm_up:
        requests = _warm_up_requests(ex, sim, int(seed))
        for request in requests:
            _warm_up_predictions(ex, request)
        planner.start(warm_up=requests)
    else:
        planner.start()
    kills = sorted(round(t / sim.dt_s) for t in faults.kill_worker_at_s)
    nan_lo = nan_hi = -1
    if faults.nan_state_s is not None:
        nan_lo = round(faults.nan_state_s[0] / sim.dt_s)
        nan_hi = nan_lo + max(1, round(faults.nan_state_s[1] / sim.dt_s))
    q_bad = np.full(19, np.nan)
    bar = None
    if progress is None:
        progress = duration > PROGRESS_MIN_S and sys.stderr.isatty()
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, desc=f"{exp.name} seed {seed}", unit="tick", mininterval=0.5)
    renderer = writer = None
    if out_dir is not None:
        renderer, writer = _open_video(sim, Path(out_dir), ex)
    frame_ticks = round(1.0 / (VIDEO_FPS * sim.dt_s))
    perf = time.perf_counter
    cpu = time.thread_time
    cpu_overhead = _thread_time_overhead_s()
    dt_s = sim.dt_s
    done = n
    misses = late = 0
    gc_threshold = gc.get_threshold()
    if gc_control:
        gc.collect()
        gc.freeze()
        gc.set_threshold(LOOP_GC_THRESHOLD, gc_threshold[1], gc_threshold[2])
    watch = GcWatch().__enter__()
    wall0 = perf()
    try:
        for k in range(n):
            if kills and k == kills[0]:
                kills.pop(0)
                if planner.pid is not None:
                    os.kill(planner.pid, signal.SIGKILL)
                    ex.events.append({"t_s": sim.time_s, "type": "injected", "kind": "kill"})
            q, v, contacts, t = sim.q, sim.v, sim.foot_contacts, sim.time_s
            if pace:
                ahead = k * dt_s - (perf() - wall0)
                if ahead > PACE_SLACK_S:
                    time.sleep(ahead - 0.5 * PACE_SLACK_S)
                elif ahead < -dt_s:
                    late += 1
            q_in = q_bad if nan_lo <= k < nan_hi else q
            c0 = cpu()
            t0 = perf()
            tau = ex.tick(q_in, v, contacts, sim.foot_pos_world, t)
            tick_wall_s = perf() - t0
            log.tick_cpu_s[k] = cpu() - c0 - cpu_overhead
            log.tick_s[k] = tick_wall_s
            if tick_wall_s > dt_s:
                misses += 1
            log.t_s[k] = t
            log.q[k] = q
            log.v[k] = v
            log.tau_nm[k] = tau
            log.contacts[k] = contacts
            log.active[k] = ex.active_index
            log.ground_z_m[k] = ex.ground.z_m
            log.replan[k] = ex.replan_requested
            try:
                sim.step(tau)
            except PhysicsDivergedError as exc:
                ex.events.append({"t_s": t, "type": "fault", "kind": "physics", "detail": str(exc)})
                done = k + 1
                break
            log.fell[k] = sim.fell
            if writer is not None and k % frame_ticks == 0:
                writer.write(renderer.render(sim.data))
            if bar is not None and k % 500 == 499:
                bar.update(500)
            if gc_control and k % GC_COLLECT_TICKS == GC_COLLECT_TICKS - 1:
                gc.collect(0)
    finally:
        wall = perf() - wall0
        watch.__exit__(None, None, None)
        if gc_control:
            gc.set_threshold(*gc_threshold)
            gc.unfreeze()
        if bar is not None:
            bar.close()
        restarts = planner.restarts
        planner.close()
        if renderer is not None:
            renderer.close()
        if writer is not None:
            writer.close()
    if done < n:
        log = TickLog(*(a[:done] for a in log))
    loop = {
        "deadline_misses": misses,
        "paced_late_ticks": late if pace else None,
        "gc": watch.summary(),
        "plan_timings": list(getattr(planner, "timings", ())),
        "warm_up": getattr(planner, "warm_up_info", None),
    }
    result = _summarise(exp, int(seed), mode, duration, ex, log, wall, restarts, loop)
    if out_dir is not None:
        from loco.log import write_outputs

        write_outputs(result, Path(out_dir), sim=sim, disturbances=disturbances, command=command)
    return result


def _warm_up_requests(ex: Executive, sim, seed: int) -> tuple[PlanRequest, ...]:
    """The request the executive's first tick will make, as far as it can be known
    before it (request id 0: its replies are never the loop's): the start state, the
    command, the ground height the first tick's estimate will give; then the same at the
    arena's spawn height if that differs (a start whose feet are off or into the ground
    estimates another height first, and the robot's later requests use the arena's)."""
    ground = copy.deepcopy(ex.ground)
    ground.update(sim.foot_contacts, sim.foot_pos_world)
    cfg = ex.config
    first = PlanRequest(
        0,
        np.concatenate([sim.q, sim.v]),
        sim.time_s,
        (ex.command.primitive, tuple(ex.command.args)),
        float(ground.z_m),
        seed % (2**31),
        cfg.plan_time_limit_s,
        cfg.refine,
        planner=cfg.planner,
    )
    spawn = quantise_ground_m(spawn_ground_height_m(sim))
    if spawn == first.ground_z_m:
        return (first,)
    return first, first._replace(ground_z_m=spawn)


def _warm_up_predictions(ex: Executive, request: PlanRequest) -> None:
    """Let each primitive the first tick will use find out, before the loop, whether its
    setpoint runs on columns (its first batched call checks rows against single calls,
    too much for a tick when the rows are many and the setpoint does not batch)."""
    for p in ex.primitives_at(request.ground_z_m).values():
        xi = np.asarray(p.args.from_mapping({}, p.name), dtype=float)
        x0 = np.broadcast_to(request.x, (2, request.x.size))
        p.setpoint_batch(x0, np.broadcast_to(xi, (2, xi.size)), np.array([0.0, ex.config.dt_s]))


class _NoPlanner:
    """The planner slot of a baseline: nothing to start, poll or close."""

    pid = None
    restarts = 0
    timings = ()

    def start(self, warm_up=None) -> None:
        pass

    def close(self) -> None:
        pass


def _summarise(
    exp: Experiment,
    seed: int,
    mode: str,
    duration: float,
    ex: Executive,
    log: TickLog,
    wall_s: float,
    restarts: int,
    loop: dict,
) -> ExperimentResult:
    n = log.t_s.size
    events = ex.events
    cmd = ex.command
    # The baselines do not classify their switches: classify them from the log.
    classify_logged_switches(events, log.t_s, log.q, log.v, log.ground_z_m, ex.primitives_at)
    timeline = [
        {"t_s": e["t_s"], "primitive": e["primitive"], "args": e["args"]}
        for e in events
        if e["type"] == "switch"
    ]
    plan_ms, exact_ms = [], []
    for e in events:
        if e["type"] == "result" and e["stage"] == "feasible":
            plan_ms.append(e["compute_ms"])
            if e["status"] == "exact":
                exact_ms.append(e["compute_ms"])
    first = next(
        (e for e in events if e["type"] == "result" and e["stage"] in ("feasible", "error")),
        None,
    )
    first_reply = None
    if first is not None:
        cpu_s = next(
            (
                tm.get("search_cpu_s")
                for tm in loop["plan_timings"]
                if tm.get("request_id") == first["request_id"]
            ),
            None,
        )
        first_reply = {
            "request_id": first["request_id"],
            "status": first["status"],
            "compute_ms": first["compute_ms"],
            "search_cpu_ms": None if cpu_s is None else 1e3 * cpu_s,
            "latency_ms": first["latency_ms"],
        }
    warm = loop["warm_up"]
    converged = judge_converged(exp, ex, log, n)
    # recover: from the onset of the last disturbance (or the start) to the final entry
    # into the commanded primitive (0 if it was never left after the disturbance).
    onset = 0.0
    dist_ticks = np.flatnonzero(log.disturbance_n > 0)
    if dist_ticks.size:
        starts = dist_ticks[np.r_[True, np.diff(dist_ticks) > 1]]
        onset = float(log.t_s[starts[-1]])
    recover = None
    if converged["commanded_active"]:
        entry = ex.active_since_s
        recover = max(0.0, entry - onset) if entry > onset or onset == 0.0 else 0.0
    falls = int(np.count_nonzero(np.diff(log.fell.astype(np.int8)) == 1) + int(log.fell[0]))
    responses = []
    if dist_ticks.size:
        starts = dist_ticks[np.r_[True, np.diff(dist_ticks) > 1]]
        ends = [*(int(s) for s in starts[1:]), n]
        for s, end in zip(starts, ends, strict=True):
            t_lo = float(log.t_s[s])
            t_hi = float(log.t_s[end]) if end < n else math.inf
            seq = [e["primitive"] for e in timeline if t_lo <= e["t_s"] < t_hi]
            responses.append(
                {
                    "t_s": t_lo,
                    "force_n": float(log.disturbance_n[s]),
                    "primitives": seq,
                    "transition": any(p != cmd.primitive for p in seq),
                    "fell": bool(log.fell[s:end].any()),
                }
            )
    xy = log.q[:, :2]
    return ExperimentResult(
        experiment=exp.name,
        seed=seed,
        mode=mode,
        success=bool(converged["ok"]) and n == round(duration / ex.config.dt_s),
        timeline=timeline,
        replans=int(ex.requests),
        plan_ms={
            "median": float(np.median(plan_ms)) if plan_ms else None,
            "p95": float(np.percentile(plan_ms, 95)) if plan_ms else None,
        },
        plan_exact_ms={
            "median": float(np.median(exact_ms)) if exact_ms else None,
            "p95": float(np.percentile(exact_ms, 95)) if exact_ms else None,
        },
        plan_refined_ms=median_p95_ms(
            tm["refine_s"] for tm in loop["plan_timings"] if tm.get("refine_s") is not None
        ),
        first_reply=first_reply,
        warm_up_ms=None if not warm else 1e3 * warm["warm_up_s"],
        recover_s=recover,
        fell=bool(log.fell.any()),
        tick_ms=tick_stats_ms(log.tick_s),
        tick_cpu_ms=tick_stats_ms(log.tick_cpu_s),
        deadline_misses=int(loop["deadline_misses"]),
        paced_late_ticks=loop["paced_late_ticks"],
        gc=loop["gc"],
        real_time_factor=float(log.t_s[-1] + ex.config.dt_s) / wall_s if n and wall_s > 0 else 0.0,
        duration_s=duration,
        distance_m=float(np.linalg.norm(xy[-1] - xy[0])) if n else 0.0,
        falls=falls,
        converged=converged,
        responses=responses,
        faults=[e for e in events if e["type"] == "fault"],
        planner_restarts=int(restarts),
        uncertified=uncertified_moves(events),
        log=log,
        events=events,
    )


__all__ = [
    "DAMPING",
    "MODES",
    "PRIMITIVE_INDEX",
    "ExperimentResult",
    "FaultInjection",
    "GcWatch",
    "TickLog",
    "run_experiment",
    "tick_stats_ms",
]
