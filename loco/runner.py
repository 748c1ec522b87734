"""Run one primitive closed loop in the simulation and measure it (the CLI's engine)."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from control.kinematics import world_velocity_rows
from control.primitives import PRIMITIVES
from mp_ompl.errors import OutOfRangeError, UnknownNameError

if TYPE_CHECKING:
    from loco.robots.bundle import RobotBundle

#: Starts the runner accepts (names of sim.initial_states.INITIAL_STATES).
STARTS: tuple[str, ...] = ("lying", "standing", "airborne")
#: Longest run accepted (s of sim time).
MAX_DURATION_S = 600.0
#: Body speed under which Land counts as stopped (m/s).
LAND_STOP_SPEED_MPS = 0.1


class RunLog(NamedTuple):
    """Per-tick records (n ticks): time (s), q (n, 19), v (n, 18), torques (n, 12) (N·m),
    contacts (n, 4), controller time (s)."""

    t_s: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau_nm: np.ndarray
    contacts: np.ndarray
    controller_s: np.ndarray


class RunResult(NamedTuple):
    """Summary of a closed-loop run (see :func:`run_primitive`).

    Attributes:
        primitive, args, start, duration_s, seed: what was run.
        fell: the trunk, a hip or a thigh touched the ground at some tick.
        fall_time_s: when it first did (None if never).
        tracking: RMS error over the final half of the run of each commanded quantity
            (argument name → error in its unit); Lie adds ``joints`` (rad, to the lying
            pose), Land ``speed`` (m/s, the body's).
        controller_ms: {"median", "p99"} controller time per tick (ms).
        real_time_factor: sim time / wall time of the whole loop (controller + physics).
        qp_failures: ticks whose QP failed (each sent the damping fallback).
        saturated_ticks: ticks whose PD torques were clipped to the limits.
        max_abs_torque_nm: largest |τ| sent (N·m); torque_limit_nm: the limit.
        touchdown_s: first tick with a foot in contact after an airborne start (or None).
        stopped_after_touchdown_s: Land: time from touchdown until the body's speed first
            fell below 0.1 m/s (None if it never did or there was no touchdown).
        final_base_height_m: base height above the start's ground at the end (m).
        log: the per-tick records.
    """

    primitive: str
    args: dict[str, float]
    start: str
    duration_s: float
    seed: int
    fell: bool
    fall_time_s: float | None
    tracking: dict[str, float]
    controller_ms: dict[str, float]
    real_time_factor: float
    qp_failures: int
    saturated_ticks: int
    max_abs_torque_nm: float
    torque_limit_nm: float
    touchdown_s: float | None
    stopped_after_touchdown_s: float | None
    final_base_height_m: float
    log: RunLog

    def summary(self) -> dict[str, object]:
        """The JSON-able summary (everything but the log)."""
        out = self._asdict()
        del out["log"]
        return out


def run_primitive(
    name: str,
    args: Mapping[str, float] | None = None,
    *,
    start: str | tuple[np.ndarray, np.ndarray] = "standing",
    duration_s: float = 5.0,
    seed: int = 0,
    disturbances: Sequence[object] = (),
    solver: str = "daqp",
    arena: str = "flat",
    robot: RobotBundle | str | None = None,
) -> RunResult:
    """Run primitive ``name`` with arguments ``args`` (missing ones take Ξ's centre) in
    ``arena`` (a sim arena name; the controllers assume flat ground) from ``start`` (a name
    of STARTS or a (q, v) pair) for ``duration_s`` of sim time at 1 kHz, with the sim's
    scheduled ``disturbances``, on ``robot`` (a bundle or its name; None: the A1).

    Raises:
        UnknownNameError: unknown primitive, start or robot name, or an argument name not
            in Ξ.
        ArgumentOutOfRangeError: an argument outside Ξ (gives the range).
        OutOfRangeError: duration not in (0, 600] s or seed not an int in [0, 2**32).
    """
    from loco.robots import resolve_bundle

    bundle = resolve_bundle(robot)
    if name not in PRIMITIVES:
        raise UnknownNameError("primitive", name, PRIMITIVES)
    if isinstance(start, str) and start not in STARTS:
        raise UnknownNameError("start", start, STARTS)
    if not (isinstance(duration_s, (int, float)) and 0.0 < duration_s <= MAX_DURATION_S):
        raise OutOfRangeError("duration_s", duration_s, f"(0, {MAX_DURATION_S:g}] s")
    if not (isinstance(seed, (int, np.integer)) and 0 <= int(seed) < 2**32):
        raise OutOfRangeError("seed", seed, "[0, 2**32) (int)")
    # a controller run: S plays no part
    primitive = PRIMITIVES[name](robot=bundle.robot(), identified=False)
    xi = primitive.args.from_mapping(dict(args or {}), name)
    options = {"solver": solver} if "solver" in primitive.controller_options else {}
    controller = primitive.make_controller(**options)
    sim = bundle.make_sim(arena, int(seed), initial_state=start, disturbances=tuple(disturbances))
    ground_z = float(sim.arena.spawn_height_m)
    n = round(duration_s / sim.dt_s)
    robot = primitive.robot
    log = RunLog(
        np.zeros(n),
        np.zeros((n, robot.nq)),
        np.zeros((n, robot.nv)),
        np.zeros((n, robot.nj)),
        np.zeros((n, 4), dtype=bool),
        np.zeros(n),
    )
    controller.reset(np.concatenate([sim.q, sim.v]), xi, sim.time_s)
    perf = time.perf_counter
    wall0 = perf()
    for k in range(n):
        q, v, contacts, t = sim.q, sim.v, sim.foot_contacts, sim.time_s
        t0 = perf()
        tau = controller.compute(q, v, contacts, t)
        log.controller_s[k] = perf() - t0
        log.t_s[k] = t
        log.q[k] = q
        log.v[k] = v
        log.contacts[k] = contacts
        log.tau_nm[k] = tau
        sim.step(tau)
    wall = perf() - wall0
    diag = controller.diagnostics
    touchdown = stopped = None
    start_name = start if isinstance(start, str) else "custom"
    if start_name == "airborne" or (not isinstance(start, str) and not log.contacts[0].any()):
        hits = np.flatnonzero(log.contacts.any(axis=1))
        if hits.size:
            k_td = int(hits[0])
            touchdown = float(log.t_s[k_td])
            speed = np.linalg.norm(world_velocity_rows(log.q, log.v), axis=1)
            slow = np.flatnonzero(speed[k_td:] < LAND_STOP_SPEED_MPS)
            if slow.size:
                stopped = float(log.t_s[k_td + int(slow[0])] - touchdown)
    ctrl_ms = log.controller_s * 1e3
    return RunResult(
        primitive=name,
        args=dict(zip(primitive.args.names, (float(a) for a in xi), strict=True)),
        start=start_name,
        duration_s=float(duration_s),
        seed=int(seed),
        fell=bool(sim.has_fallen),
        fall_time_s=sim.fall_time_s,
        tracking=primitive.tracking_errors(
            xi, controller, log.t_s[n // 2 :], log.q[n // 2 :], log.v[n // 2 :]
        ),
        controller_ms={
            "median": float(np.median(ctrl_ms)),
            "p99": float(np.percentile(ctrl_ms, 99)),
        },
        real_time_factor=float(n * sim.dt_s / wall) if wall > 0 else math.inf,
        qp_failures=int(diag.qp_failures),
        saturated_ticks=int(diag.saturated_ticks),
        max_abs_torque_nm=float(np.abs(log.tau_nm).max()),
        torque_limit_nm=float(np.min(controller.tau_max)),
        touchdown_s=touchdown,
        stopped_after_touchdown_s=stopped,
        final_base_height_m=float(log.q[-1, 2] - ground_z),
        log=log,
    )


def write_run(result: RunResult, out_dir: Path) -> list[Path]:
    """Write ``summary.json`` and ``log.npz`` (t_s, q, v, tau_nm, contacts, controller_s)
    under ``out_dir`` (created); returns the paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = out_dir / "summary.json"
    summary.write_text(json.dumps(result.summary(), indent=2) + "\n")
    log = out_dir / "log.npz"
    np.savez_compressed(log, **result.log._asdict())
    return [summary, log]
