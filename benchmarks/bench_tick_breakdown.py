"""Where the time goes, per tick and per plan (not a test; prints its figures).

Runs experiments closed loop with counters wrapped around the parts of the tick and of
the planner (the wrappers are installed on the classes and functions the loop calls, so
the run is the ordinary one plus the counters' own cost, four clock readings a call) and prints,
per part, the thread-CPU and wall time it took: in total, per tick, and in the slowest
ticks (those over the tick's p99.9 and over 1 ms), as exclusive times (a part's time
excludes the parts it calls). Garbage-collector pauses come from ``gc.callbacks``;
physics (``sim.step``) is outside the tick and is shown apart.

Per tick: controller (the active primitive's ``compute``: its QP), controller reset (a
switch), S membership (``safe_roa.contains``), C membership (``safe_set.contains``),
tube prediction (the batched setpoint rows of ``Executive._prediction``), tube check
(the rest of ``_check_tube``), primitive set construction (a new ground height),
logging (``Executive._log``), planner host (``poll``, ``submit``, ``check_health``: in
lockstep mode ``submit`` is the whole search and refinement, run inside the tick), gc,
and the rest of the executive.

Per plan (every request's ``compute_replies``: in lockstep mode in this process; in
async mode the worker's own stage timings come back over the pipe): graph (lookup or
build), search, NLP construction (``NlpRefiner`` builds, one per new primitive
sequence), NLP solve (IPOPT), verification (re-propagation of every candidate), pruning,
and, async only, the hand-off (worker's send to the loop's receiver thread, wall).

    PYTHONPATH=. python benchmarks/bench_tick_breakdown.py --experiments nominal ledge --seeds 1
    PYTHONPATH=. python benchmarks/bench_tick_breakdown.py --mode async --seeds 2
    PYTHONPATH=. python benchmarks/bench_tick_breakdown.py --no-gc-control

Wall figures depend on the machine's load (the 1-minute load average is printed).
"""

from __future__ import annotations

import argparse
import functools
import gc
import json
import sys
import threading
import time
from pathlib import Path

import numpy as np

TICK_PARTS = (
    "controller",
    "controller_reset",
    "S_contains",
    "C_contains",
    "tube_prediction",
    "tube_check",
    "primitive_sets",
    "logging",
    "planner_poll",
    "planner_submit",
    "planner_health",
    "gc",
    "executive_other",
)
PLAN_PARTS = (
    "graph",
    "search",
    "nlp_construction",
    "nlp_solve",
    "verification",
    "pruning",
    "refine_other",
    "plan_other",
)


class Counters:
    """Exclusive CPU/wall ns per part; per tick while a tick runs, per plan while a plan
    runs (a plan inside a lockstep tick counts as the tick's planner_submit)."""

    def __init__(self, parts: tuple[str, ...]) -> None:
        self.parts = parts
        self.index = {p: i for i, p in enumerate(parts)}
        self.cpu = np.zeros(len(parts), dtype=np.int64)
        self.wall = np.zeros(len(parts), dtype=np.int64)
        self.calls = np.zeros(len(parts), dtype=np.int64)
        self.stack: list[list[int]] = []  # [part index, cpu0, wall0, child cpu, child wall]

    def reset(self) -> None:
        self.cpu[:] = 0
        self.wall[:] = 0

    def push(self, part: str) -> None:
        self.stack.append([self.index[part], time.thread_time_ns(), time.perf_counter_ns(), 0, 0])

    def pop(self) -> None:
        c1, w1 = time.thread_time_ns(), time.perf_counter_ns()
        i, c0, w0, cc, cw = self.stack.pop()
        dc, dw = c1 - c0, w1 - w0
        self.cpu[i] += dc - cc
        self.wall[i] += dw - cw
        self.calls[i] += 1
        if self.stack:
            self.stack[-1][3] += dc
            self.stack[-1][4] += dw


def _wrap(owner, name: str, counters: Counters, part: str, active=lambda: True) -> None:
    fn = getattr(owner, name)
    if getattr(fn, "_bench_wrapped", False):
        return

    @functools.wraps(fn)
    def wrapper(*a, **kw):
        if not active():
            return fn(*a, **kw)
        counters.push(part)
        try:
            return fn(*a, **kw)
        finally:
            counters.pop()

    wrapper._bench_wrapped = True
    setattr(owner, name, wrapper)


def install(tick: Counters, plan: Counters) -> dict:
    """Wrap the loop's and the planner's parts; returns the per-tick recorder state."""
    from importlib import import_module  # the modules, not same-named functions

    from loco.executive import Executive
    from sim import QuadrupedSim

    executive = import_module("loco.executive")
    pw = import_module("loco.planning_worker")
    rbase = import_module("mp_ompl.refine.base")
    rnlp = import_module("mp_ompl.refine.nlp")
    rpost = import_module("mp_ompl.refine.postprocess")
    rprune = import_module("mp_ompl.refine.prune")

    state = {"in_tick": False, "ticks": [], "ex": None, "physics_cpu": 0, "physics_wall": 0}

    def in_tick() -> bool:
        return state["in_tick"]

    def in_plan() -> bool:
        return bool(plan.stack)

    tick_fn = Executive.tick

    def tick_wrapper(self, *a, **kw):
        if state["ex"] is not self:
            state["ex"] = self
            _instrument_executive(self, tick, in_tick)
        tick.reset()
        state["in_tick"] = True
        tick.push("executive_other")
        try:
            return tick_fn(self, *a, **kw)
        finally:
            tick.pop()
            state["in_tick"] = False
            state["ticks"].append((tick.cpu.copy(), tick.wall.copy()))

    Executive.tick = tick_wrapper
    _wrap(Executive, "_log", tick, "logging", in_tick)
    _wrap(Executive, "_check_tube", tick, "tube_check", in_tick)
    _wrap(Executive, "_prediction", tick, "tube_prediction", in_tick)
    orig_prims = executive.quadruped_primitives

    @functools.wraps(orig_prims)
    def prims_wrapper(*a, **kw):
        if not in_tick():
            return orig_prims(*a, **kw)
        tick.push("primitive_sets")
        try:
            return orig_prims(*a, **kw)
        finally:
            tick.pop()

    executive.quadruped_primitives = prims_wrapper

    step_fn = QuadrupedSim.step

    def step_wrapper(self, tau):
        c0, w0 = time.thread_time_ns(), time.perf_counter_ns()
        try:
            return step_fn(self, tau)
        finally:
            state["physics_cpu"] += time.thread_time_ns() - c0
            state["physics_wall"] += time.perf_counter_ns() - w0

    QuadrupedSim.step = step_wrapper

    # the planner's parts (in this process: lockstep)
    cr = pw.compute_replies

    def compute_wrapper(*a, **kw):
        plan.reset()
        plan.push("plan_other")
        try:
            yield from cr(*a, **kw)
        finally:
            plan.pop()
            state.setdefault("plans", []).append((plan.cpu.copy(), plan.wall.copy()))

    pw.compute_replies = compute_wrapper
    _wrap(pw._GraphCache, "get", plan, "graph", in_plan)
    _wrap(pw, "_plan_with_stop", plan, "search", in_plan)
    _wrap(rbase, "verify_path", plan, "verification", in_plan)
    _wrap(rprune, "verify_path", plan, "verification", in_plan)
    _wrap(rpost, "require_feasible", plan, "verification", in_plan)
    _wrap(rpost, "prune_path", plan, "pruning", in_plan)
    _wrap(rbase.Refiner, "refine", plan, "refine_other", in_plan)
    _wrap(rnlp.NlpRefiner, "solve", plan, "nlp_solve", in_plan)
    for refiner in rpost.REFINERS.values():
        if isinstance(refiner, rnlp.NlpRefiner):
            _wrap(refiner.cache, "_build", plan, "nlp_construction", in_plan)
    for cls in (pw.AsyncPlanner, pw.LockstepPlanner):
        close_fn = cls.close

        def close_wrapper(self, _close=close_fn):
            state["timings"] = list(self.timings)
            return _close(self)

        cls.close = close_wrapper
    return state


def _instrument_executive(ex, tick: Counters, in_tick) -> None:
    for ctrl in ex.controllers.values():
        _wrap(ctrl, "compute", tick, "controller", in_tick)
        _wrap(ctrl, "reset", tick, "controller_reset", in_tick)
    for name, part in (("poll", "planner_poll"), ("submit", "planner_submit")):
        _wrap(ex.planner, name, tick, part, in_tick)
    _wrap(ex.planner, "check_health", tick, "planner_health", in_tick)
    prims = ex.primitives_at(ex.ground.z_m)
    seen = set()
    for p in prims.values():
        for attr, part in (("safe_roa", "S_contains"), ("safe_set", "C_contains")):
            cls = type(getattr(p, attr))
            if (cls, attr) in seen:
                continue
            seen.add((cls, attr))
            _wrap(cls, "contains", tick, part, in_tick)


def _gc_to_tick(tick: Counters, state) -> None:
    """Collections that run in the loop's thread during a tick count as the tick's gc
    (one the receiver thread runs stalls the loop too, but shows as the loop's wall)."""
    loop_thread = threading.get_ident()
    open_ = [False]

    def cb(phase, info):
        if threading.get_ident() != loop_thread:
            return
        if phase == "start" and state["in_tick"]:
            tick.push("gc")
            open_[0] = True
        elif phase == "stop" and open_[0]:
            tick.pop()
            open_[0] = False

    gc.callbacks.append(cb)


def _table(title: str, parts, cpu: np.ndarray, wall: np.ndarray, count: int, unit: str):
    """cpu, wall: (n, parts) ns."""
    print(f"\n{title} ({count} {unit}; exclusive ms: total, mean per {unit[:-1]}, p99, max)")
    print(
        f"  {'part':18s} {'cpu total':>10s} {'cpu mean':>9s} {'cpu p99':>8s} {'cpu max':>8s}"
        f" {'wall total':>10s} {'wall max':>9s}"
    )
    for j, p in enumerate(parts):
        c, w = cpu[:, j] * 1e-6, wall[:, j] * 1e-6
        if not c.any() and not w.any():
            continue
        print(
            f"  {p:18s} {c.sum():10.1f} {c.mean():9.4f} {np.percentile(c, 99):8.4f} "
            f"{c.max():8.3f} {w.sum():10.1f} {w.max():9.3f}"
        )


def _worst(title: str, parts, cpu, wall, sel) -> None:
    if not sel.any():
        print(f"\n{title}: none")
        return
    print(f"\n{title}: {int(sel.sum())} ticks; mean exclusive ms per part (cpu / wall)")
    c, w = cpu[sel].mean(axis=0) * 1e-6, wall[sel].mean(axis=0) * 1e-6
    order = np.argsort(-np.maximum(c, w))
    for j in order:
        if c[j] > 1e-4 or w[j] > 1e-4:
            print(f"  {parts[j]:18s} {c[j]:8.3f} / {w[j]:8.3f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiments", nargs="*", default=["nominal", "ledge"])
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--mode", default="lockstep")
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument("--pace", action="store_true")
    parser.add_argument("--no-gc-control", dest="gc_control", action="store_false")
    parser.add_argument("--no-warm-up", dest="warm_up", action="store_false")
    parser.add_argument("--json", default=None, help="write the per-part totals here")
    args = parser.parse_args(argv)

    from loco.run import run_experiment

    tick, plan = Counters(TICK_PARTS), Counters(PLAN_PARTS)
    state = install(tick, plan)
    _gc_to_tick(tick, state)
    out = {}
    for name in args.experiments:
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            state["ticks"].clear()
            state["plans"] = []
            state["physics_cpu"] = state["physics_wall"] = 0
            load = Path("/proc/loadavg").read_text().strip()
            r = run_experiment(
                name,
                seed,
                args.duration,
                args.mode,
                progress=False,
                pace=args.pace,
                warm_up=args.warm_up,
                gc_control=args.gc_control,
            )
            cpu = np.array([t[0] for t in state["ticks"]])
            wall = np.array([t[1] for t in state["ticks"]])
            n = len(cpu)
            tot_cpu, tot_wall = cpu.sum(axis=1) * 1e-6, wall.sum(axis=1) * 1e-6
            print(
                f"\n=== {name} seed {seed} ({args.mode}{', paced' if args.pace else ''}; "
                f"gc_control={args.gc_control}) loadavg before: {load}"
            )
            print(
                f"tick (instrumented) cpu ms median/p99/p999/max "
                f"{np.median(tot_cpu):.3f}/{np.percentile(tot_cpu, 99):.3f}/"
                f"{np.percentile(tot_cpu, 99.9):.3f}/{tot_cpu.max():.2f}, wall "
                f"{np.median(tot_wall):.3f}/{np.percentile(tot_wall, 99):.3f}/"
                f"{np.percentile(tot_wall, 99.9):.3f}/{tot_wall.max():.2f}; ticks over 1 ms "
                f"cpu {int((tot_cpu > 1).sum())} wall {int((tot_wall > 1).sum())} of {n}"
            )
            print(f"run's own tick_ms {json.dumps(r.tick_ms)}")
            print(f"run's own tick_cpu_ms {json.dumps(r.tick_cpu_ms)}")
            print(
                f"physics (sim.step, outside the tick): cpu {state['physics_cpu'] * 1e-6:.1f} ms "
                f"({state['physics_cpu'] * 1e-3 / max(n, 1):.1f} µs/tick), wall "
                f"{state['physics_wall'] * 1e-6:.1f} ms; gc during the run {r.gc}"
            )
            _table("per tick", TICK_PARTS, cpu, wall, n, "ticks")
            _worst(
                "ticks over the cpu p99.9",
                TICK_PARTS,
                cpu,
                wall,
                tot_cpu >= np.percentile(tot_cpu, 99.9),
            )
            _worst("ticks over 1 ms (wall)", TICK_PARTS, cpu, wall, tot_wall > 1.0)
            plans = state["plans"]
            if plans:
                pc = np.array([p[0] for p in plans])
                pwl = np.array([p[1] for p in plans])
                _table("per plan (in this process)", PLAN_PARTS, pc, pwl, len(plans), "plans")
            _stage_table(state.get("timings", []), args.mode)
            print(f"first reply {r.first_reply}; warm-up {r.warm_up_ms} ms")
            out[f"{name}-s{seed}"] = {
                "tick_cpu_ms_total": dict(
                    zip(TICK_PARTS, (cpu.sum(0) * 1e-6).tolist(), strict=True)
                ),
                "physics_cpu_ms": state["physics_cpu"] * 1e-6,
            }
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


def _stage_table(timings: list[dict], mode: str) -> None:
    """The planner host's per-request stage timings (the worker's own, in async mode)."""
    if not timings:
        return
    print(
        f"\nper plan, the planner's stage timings ({mode}, {len(timings)} requests; "
        "wall ms median / p95 / max, n)"
    )
    for key in (
        "graph_s",
        "search_s",
        "search_cpu_s",
        "feasible_s",
        "refine_s",
        "refine_cpu_s",
        "prune_s",
        "nlp_s",
        "handoff_s",
    ):
        v = np.array([t[key] for t in timings if t.get(key) is not None], dtype=float)
        v = v[np.isfinite(v)] * 1e3
        if v.size:
            print(
                f"  {key:14s} {np.median(v):9.3f} {np.percentile(v, 95):9.3f} "
                f"{v.max():9.3f}  {v.size}"
            )
    gains = [t["cost_before"] - t["cost_after"] for t in timings if "cost_after" in t]
    if gains:
        print(
            f"  refinement's cost decrease: max {max(gains):.3g}, "
            f"{sum(g > 1e-9 for g in gains)} of {len(gains)} lowered the cost"
        )


if __name__ == "__main__":
    sys.exit(main())
