"""Run a named experiment closed loop: the executive, a planner host and the simulated A1."""

from __future__ import annotations

import math
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from control.kinematics import rpy_rows, world_velocity_rows
from loco.executive import DAMPING, PRIMITIVE_INDEX, Command, Executive, ExecutiveConfig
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
from loco.ground import spawn_ground_height_m
from loco.planning_worker import PlannerFaults, make_planner
from mp_ompl.errors import OutOfRangeError, UnknownNameError

MODES: tuple[str, ...] = ("async", "lockstep")
MAX_DURATION_S = 600.0
#: Video frame rate (1/s) and size (pixels) of --out's video.mp4.
VIDEO_FPS = 30.0
VIDEO_SIZE = (480, 360)
#: A paced loop sleeps when it is this far ahead of real time (s).
PACE_SLACK_S = 0.002
#: Runs longer than this (s of sim time) show a progress bar on a terminal.
PROGRESS_MIN_S = 3.0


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
    same over the replies that carried a path. tick_ms: the executive's wall time per
    tick (controller + executive, physics excluded); tick_cpu_ms: the same in the loop
    thread's CPU time. recover_s: from the onset of the last disturbance (the start if
    none) to the final entry into the commanded primitive (0 if the disturbance never
    took it out), None if it does not end there. responses: per disturbance, the
    primitives entered until the next one.
    """

    experiment: str
    seed: int
    mode: str
    success: bool
    timeline: list[dict]
    replans: int
    plan_ms: dict[str, float | None]
    plan_exact_ms: dict[str, float | None]
    recover_s: float | None
    fell: bool
    tick_ms: dict[str, float]
    tick_cpu_ms: dict[str, float]
    real_time_factor: float
    duration_s: float
    distance_m: float
    falls: int
    converged: dict[str, object]
    responses: list[dict]
    faults: list[dict]
    planner_restarts: int
    log: TickLog
    events: list[dict]

    def summary(self) -> dict[str, object]:
        """The JSON-able summary (no log, no events)."""
        out = self._asdict()
        del out["log"], out["events"]
        return out


def tilt_rad(q: np.ndarray) -> np.ndarray:
    """Angle (n,) between the trunk's z axis and the world's (rad)."""
    return np.arccos(np.clip(1.0 - 2.0 * (q[:, 3] ** 2 + q[:, 4] ** 2), -1.0, 1.0))


def heading_speed_mps(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Forward speed (n,) in the heading frame (m/s), from base-frame v."""
    v_world = world_velocity_rows(q, v)
    yaw = rpy_rows(q)[:, 2]
    return np.cos(yaw) * v_world[:, 0] + np.sin(yaw) * v_world[:, 1]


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
    tilt = float(np.mean(tilt_rad(q)))
    out["tilt_rad"] = tilt
    if cmd.primitive == "walk":
        speed = float(np.mean(heading_speed_mps(q, v)))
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

    Raises:
        UnknownNameError: unknown experiment, mode or method.
        OutOfRangeError: seed or duration out of range.
    """
    from sim import A1Sim, PhysicsDivergedError

    exp = name if isinstance(name, Experiment) else get_experiment(name)
    if method not in METHODS:
        raise UnknownNameError("method", method, METHODS)
    duration = _check_args(exp.name, seed, duration_s, mode, exp)
    faults = faults or FaultInjection()
    config = config or ExecutiveConfig()
    rng = np.random.default_rng(int(seed))
    sim = A1Sim(exp.arena, int(seed))
    start = exp.start(sim, rng)
    disturbances = exp.disturbances(rng)
    sim.reset(initial_state=start, disturbances=disturbances)
    if method == "mpg":
        planner = make_planner(mode, dt_s=sim.dt_s, latency_s=latency_s, faults=faults.planner)
    else:
        planner = _NoPlanner()
    planner.start()
    n = round(duration / sim.dt_s)
    log = TickLog(
        np.zeros(n), np.zeros((n, 19)), np.zeros((n, 18)), np.zeros((n, 12)),
        np.zeros((n, 4), dtype=bool), np.full(n, -1, dtype=np.int8), np.zeros(n),
        np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool),
        _disturbance_norms(disturbances, n, sim.dt_s), np.zeros(n, dtype=bool),
    )  # fmt: skip
    if method == "mpg":
        ex = Executive(
            Command(*exp.command),
            planner,
            ground_z_m=spawn_ground_height_m(sim),
            seed=int(seed),
            config=config,
        )
    else:
        from loco.baselines.policy import BaselinePolicy

        ex = BaselinePolicy(
            method, Command(*exp.command), ground_z_m=spawn_ground_height_m(sim), config=config
        )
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
    done = n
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
                ahead = k * sim.dt_s - (perf() - wall0)
                if ahead > PACE_SLACK_S:
                    time.sleep(ahead - 0.5 * PACE_SLACK_S)
            q_in = q_bad if nan_lo <= k < nan_hi else q
            c0 = cpu()
            t0 = perf()
            tau = ex.tick(q_in, v, contacts, sim.foot_pos_world, t)
            log.tick_s[k] = perf() - t0
            log.tick_cpu_s[k] = cpu() - c0 - cpu_overhead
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
    finally:
        wall = perf() - wall0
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
    result = _summarise(exp, int(seed), mode, duration, ex, log, wall, restarts)
    if out_dir is not None:
        from loco.log import write_outputs

        write_outputs(
            result, Path(out_dir), sim=sim, disturbances=disturbances, command=exp.command
        )
    return result


class _NoPlanner:
    """The planner slot of a baseline: nothing to start, poll or close."""

    pid = None
    restarts = 0

    def start(self) -> None:
        pass

    def close(self) -> None:
        pass


def _summarise(
    exp: Experiment, seed: int, mode: str, duration: float, ex: Executive, log: TickLog,
    wall_s: float, restarts: int,
) -> ExperimentResult:  # fmt: skip
    n = log.t_s.size
    events = ex.events
    cmd = ex.command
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
    ticks_ms = log.tick_s * 1e3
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
        recover_s=recover,
        fell=bool(log.fell.any()),
        tick_ms={
            "median": float(np.median(ticks_ms)) if n else math.nan,
            "p99": float(np.percentile(ticks_ms, 99)) if n else math.nan,
        },
        tick_cpu_ms={
            "median": float(np.nanmedian(log.tick_cpu_s * 1e3)) if n else math.nan,
            "p99": float(np.nanpercentile(log.tick_cpu_s * 1e3, 99)) if n else math.nan,
        },
        real_time_factor=float(log.t_s[-1] + ex.config.dt_s) / wall_s if n and wall_s > 0 else 0.0,
        duration_s=duration,
        distance_m=float(np.linalg.norm(xy[-1] - xy[0])) if n else 0.0,
        falls=falls,
        converged=converged,
        responses=responses,
        faults=[e for e in events if e["type"] == "fault"],
        planner_restarts=int(restarts),
        log=log,
        events=events,
    )


__all__ = [
    "DAMPING",
    "MODES",
    "PRIMITIVE_INDEX",
    "ExperimentResult",
    "FaultInjection",
    "TickLog",
    "run_experiment",
]
