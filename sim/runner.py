"""Run a controller in a simulator for a while, timing it and logging the trajectory."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import OutOfRangeError
from sim.controllers.base import SimController
from sim.quadruped_sim import QuadrupedSim
from sim.state import qpos_to_q_batch, qvel_to_v_batch

#: Longest episode accepted, s of sim time.
MAX_DURATION_S = 600.0


class EpisodeResult(NamedTuple):
    """Summary of one run.

    Attributes:
        fell: the trunk, a hip or a thigh touched the environment at some step.
        fall_time_s: sim time of the first such contact, s, or None.
        final_base_height_m: base (trunk origin) height at the end, m.
        final_max_speed: largest |v| entry at the end (m/s or rad/s).
        sim_time_s: simulated time, s.
        wall_time_s: wall-clock time of the control and physics loop, s (frame
            callbacks excluded).
        real_time_factor: sim_time_s / wall_time_s.
        mujoco_warnings: MuJoCo warnings during the run.
        steps: physics steps taken.
        finite: every logged state entry is finite.
    """

    fell: bool
    fall_time_s: float | None
    final_base_height_m: float
    final_max_speed: float
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float
    mujoco_warnings: int
    steps: int
    finite: bool


class EpisodeLog(NamedTuple):
    """Trajectory of one run; row ``i`` of the states is after ``i`` steps.

    Attributes:
        time_s: (N + 1,) s.
        q: (N + 1, 19) pinocchio configuration.
        v: (N + 1, 18) pinocchio velocity.
        foot_contacts: (N + 1, 4) bool, LEG_NAMES order.
        fell: (N + 1,) bool, trunk/hip/thigh contact at that instant.
        tau_nm: (N, 12) motor torques applied during step ``i``, N·m.
    """

    time_s: np.ndarray
    q: np.ndarray
    v: np.ndarray
    foot_contacts: np.ndarray
    fell: np.ndarray
    tau_nm: np.ndarray

    def save_npz(self, path: str | Path) -> Path:
        """Write the arrays (names as the fields) to ``path`` (.npz); returns the path."""
        path = Path(path)
        np.savez_compressed(path, **self._asdict())
        return path


def run_episode(
    sim: QuadrupedSim,
    controller: SimController,
    duration_s: float,
    *,
    record: bool = True,
    on_frame: Callable[[QuadrupedSim], None] | None = None,
    frame_period_s: float = 1.0 / 30.0,
) -> tuple[EpisodeResult, EpisodeLog | None]:
    """Drive ``sim`` (from its current state) with ``controller`` for ``duration_s``.

    Args:
        sim: a simulator, normally freshly reset.
        controller: reset against ``sim`` first, then stepped once per physics step.
        duration_s: simulated time to run, s (rounded to whole physics steps).
        record: keep an :class:`EpisodeLog` (preallocated; costs ~1 µs a step).
        on_frame: called at the start and every ``frame_period_s`` of sim time (video
            frames); its wall time is not counted in ``wall_time_s``.
        frame_period_s: period of ``on_frame`` calls, s.

    Raises:
        OutOfRangeError: duration or frame period out of range.
        MpOmplError: whatever the simulator or controller raises (diverged physics, bad
            torques).
    """
    if not (np.isfinite(duration_s) and 0.0 < duration_s <= MAX_DURATION_S):
        raise OutOfRangeError("duration_s", duration_s, f"(0, {MAX_DURATION_S}] s")
    if not (np.isfinite(frame_period_s) and frame_period_s > 0.0):
        raise OutOfRangeError("frame_period_s", frame_period_s, "(0, inf) s")
    dt = sim.dt_s
    steps = max(1, round(duration_s / dt))
    frame_every = max(1, round(frame_period_s / dt))

    # Logging copies MuJoCo's raw rows (cheap) and converts to pinocchio's convention in
    # one batch at the end.
    if record:
        qpos_log = np.empty((steps + 1, sim.robot.nq))
        qvel_log = np.empty((steps + 1, sim.robot.nv))
        contacts_log = np.empty((steps + 1, 4), dtype=bool)
        fell_log = np.empty(steps + 1, dtype=bool)
        tau_log = np.empty((steps, 12))
        qpos, qvel = sim.mujoco_qpos, sim.mujoco_qvel

        def write_row(i: int) -> None:
            qpos_log[i] = qpos
            qvel_log[i] = qvel
            contacts_log[i] = sim.foot_contacts
            fell_log[i] = sim.fell

        write_row(0)

    steps_start = sim.step_count
    warnings_start = sim.mujoco_warnings
    controller.reset(sim)
    if on_frame is not None:
        on_frame(sim)
    frame_wall = 0.0
    start = time.perf_counter()
    for i in range(steps):
        controller.step(sim)
        if record:
            tau_log[i] = sim.tau_nm
            write_row(i + 1)
        if on_frame is not None and (i + 1) % frame_every == 0:
            tic = time.perf_counter()
            on_frame(sim)
            frame_wall += time.perf_counter() - tic
    wall = time.perf_counter() - start - frame_wall
    sim_time = (sim.step_count - steps_start) * dt  # exact, unlike the summed data.time
    finite = bool(np.all(np.isfinite(sim.q)) and np.all(np.isfinite(sim.v)))
    log = None
    if record:
        log = EpisodeLog(
            time_s=sim.time_s - sim_time + dt * np.arange(steps + 1),
            q=qpos_to_q_batch(qpos_log),
            v=qvel_to_v_batch(qpos_log, qvel_log),
            foot_contacts=contacts_log,
            fell=fell_log,
            tau_nm=tau_log,
        )
        finite = finite and bool(np.all(np.isfinite(log.q)) and np.all(np.isfinite(log.v)))
    result = EpisodeResult(
        fell=sim.has_fallen,
        fall_time_s=sim.fall_time_s,
        final_base_height_m=sim.base_height_m,
        final_max_speed=float(np.max(np.abs(sim.v))),
        sim_time_s=sim_time,
        wall_time_s=wall,
        real_time_factor=sim_time / wall if wall > 0.0 else float("inf"),
        mujoco_warnings=sim.mujoco_warnings - warnings_start,
        steps=steps,
        finite=finite,
    )
    return result, log
