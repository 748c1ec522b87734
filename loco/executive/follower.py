"""The path follower: takes the planner's paths and runs them step by step.

A reply becomes the path only if its first transfer applies from the state measured now
(x in S(ξ) of its first step, Δt stretched to this state's Δt_min if that is longer:
Proposition 1 from the new start); an older reply never replaces a newer path, and a
periodic replan's path replaces a valid one only if it costs less than ``(1 -
switch_gain)`` times what remains of it. The follower moves to step k+1 when step k's Δt
has elapsed and the measured state lies in S of step k+1; if Δt has elapsed but it does
not, it keeps step k's primitive and asks for a new plan; once that hand-over has been due
for ``missed_handover_s``, the new plans may not start with step k's primitive, and if
none has replaced it ``forced_handover_s`` later, with the robot at rest and in step k+1's
C, step k+1 starts outside its S (uncertified, logged ``forced_handover``). Every
``tube_check_ticks`` it checks the tracking tube
``||W (x - x*(t))|| <= tube_scale (M e^{-α τ} d0 + ε) + tube_floor`` around the step's
prediction (τ from the step's start, the decay from the primitive's dead time on) and
asks for a plan outside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from loco import switches
from loco.executive.common import same_args, slower_than
from loco.executive.protocols import ExecutiveHost, Primitive
from loco.executive.triggers import ReplanTriggers
from loco.planning_worker import PlanReply
from loco.switches import SwitchKind
from mp_ompl.path import Step

#: A missed hand-over is made anyway (``forced_handover_s``) only with the robot slower
#: than these (m/s, rad/s): settled where the active primitive left it.
FORCED_HANDOVER_SPEED_MPS = 0.05
FORCED_HANDOVER_OMEGA_RADPS = 0.2
#: Tube checks predicted ahead in one batched setpoint call.
TUBE_HORIZON_CHECKS = 100


@dataclass(frozen=True)
class FollowerSettings:
    """How paths are taken and followed (times in s of sim time; checked by
    :class:`loco.executive.ExecutiveConfig`, which builds them).

    Attributes:
        dt_s: tick length.
        tube_check_ticks: the tube is checked every this many ticks.
        tube_scale, tube_floor: the tube is tube_scale (M e^{-α τ} d0 + ε) + tube_floor.
        switch_gain: a periodic replan's path replaces a valid current one only if it
            costs less than (1 - switch_gain) times what remains of the current path.
        missed_handover_s: a hand-over due this long with the state still outside the next
            step's S is missed: the replans from then on, until the active primitive
            changes, bar it from the path's first step. None: never bar.
        forced_handover_s: a missed hand-over that no replan has replaced this long after
            it was found missed, with the robot slower than ``forced_speed_mps`` /
            ``forced_omega_radps`` and in the next step's C, is made anyway (uncertified).
            None: never.
        forced_speed_mps, forced_omega_radps: "at rest" for the forced hand-over.
    """

    dt_s: float = 0.001
    tube_check_ticks: int = 10
    tube_scale: float = 3.0
    tube_floor: float = 0.1
    switch_gain: float = 0.1
    missed_handover_s: float | None = 0.5
    forced_handover_s: float | None = 1.5
    forced_speed_mps: float = FORCED_HANDOVER_SPEED_MPS
    forced_omega_radps: float = FORCED_HANDOVER_OMEGA_RADPS


class ActivePath:
    """The path being followed: its steps, the current index and the step's start."""

    __slots__ = (
        "d0",
        "dead_s",
        "k",
        "pred",
        "pred_prim",
        "pred_tick0",
        "request_id",
        "stage",
        "start_tick",
        "step_costs",
        "step_start_s",
        "steps",
        "x_step0",
    )

    def __init__(
        self,
        steps: tuple[Step, ...],
        request_id: int,
        stage: str,
        nx: int,
        step_costs: tuple[float, ...] = (),
    ) -> None:
        self.steps = steps
        self.step_costs = step_costs
        self.request_id = request_id
        self.stage = stage
        self.k = 0
        self.step_start_s = 0.0
        self.x_step0 = np.zeros(nx)
        self.d0 = 0.0
        self.dead_s = 0.0
        self.start_tick = 0
        # The step's predictions at the next TUBE_HORIZON_CHECKS tube checks (rows), from
        # tick offset pred_tick0 on, by primitive pred_prim (None: not computed yet).
        self.pred: np.ndarray | None = None
        self.pred_prim: object | None = None
        self.pred_tick0 = 0


class PathFollower:
    """Takes replies, follows the path, checks its tube (see the module text).

    Args:
        settings: the follower's settings.
        host: the executive (switches, the log, the primitives, the tick count).
        triggers: where the follower's plan requests go; also says which trigger sent a
            request (a periodic one's path must be cheaper to replace the current one).
    """

    def __init__(
        self, settings: FollowerSettings, host: ExecutiveHost, triggers: ReplanTriggers
    ) -> None:
        self.settings = settings
        self._ex = host
        self._triggers = triggers
        self._nx = host.robot.nx
        self._nq = host.robot.nq
        self.path: ActivePath | None = None
        self._applied: set[tuple[int, str]] = set()
        self._waiting_next = False
        # Since when the current step's hand-over has been due (None: not due), and whether
        # it has been missed (replans bar the active primitive from the first step).
        self._due_since_s: float | None = None
        self.handover_missed = False

    def on_switch(self) -> None:
        """A new primitive started: no hand-over of the old one is due any more."""
        self._due_since_s, self.handover_missed = None, False

    def drop(self, t: float, reason: str) -> None:
        """Drop the path, if any (logged ``path_dropped``)."""
        if self.path is not None:
            self.path = None
            self._ex.log(t, "path_dropped", reason=reason)

    # -- replies -----------------------------------------------------------------------

    def consider(self, reply: PlanReply, x: np.ndarray, t: float, prims) -> None:
        """Log a planner reply and take its path if it applies from x (nx,) now."""
        ex = self._ex
        key = (reply.request_id, reply.stage)
        if key in self._applied:
            return  # never swap in the same policy twice
        self._applied.add(key)
        ex.log(
            t,
            "result",
            request_id=reply.request_id,
            stage=reply.stage,
            status=reply.status,
            primitives=list(reply.primitives),
            args=[list(s.args) for s in reply.steps],
            dt_s=[s.dt_s for s in reply.steps],
            cost=None if math.isnan(reply.cost) else reply.cost,
            compute_ms=1e3 * reply.compute_s,
            latency_ms=1e3 * (t - reply.t_s),
            error=reply.error or None,
        )
        if reply.stage == "error":
            ex.fault(t, "planner_error", reply.error)
            return
        if reply.status != "exact" or not reply.steps:
            return
        if self.path is not None and reply.request_id < self.path.request_id:
            ex.log(t, "result_ignored", request_id=reply.request_id, reason="older")
            return
        if self._keeps_current(reply):
            ex.log(t, "result_ignored", request_id=reply.request_id, reason="not cheaper")
            return
        first = reply.steps[0]
        p = prims[first.primitive]
        xi = np.asarray(first.args)
        # The path was planned from the request's state; it is used only if its first
        # transfer applies from the state measured now: x in S(ξ), with Δt stretched to
        # this state's Δt_min if that is longer (Proposition 1 from the new start).
        if not p.safe_roa.contains(x, xi):
            ex.log(
                t,
                "result_rejected",
                request_id=reply.request_id,
                stage=reply.stage,
                reason="first transfer does not apply from the current state",
            )
            self._triggers.request(t, "stale_result", urgent=True)
            return
        steps = reply.steps
        dt_min = float(p.dt_min(x, xi, first.t0_s))
        if dt_min > first.dt_s:
            steps = (first._replace(dt_s=dt_min), *steps[1:])
            ex.log(t, "first_step_stretched", request_id=reply.request_id, dt_s=dt_min)
        self.path = ActivePath(steps, reply.request_id, reply.stage, self._nx, reply.step_costs)
        self._waiting_next = False
        self._start_step(
            0, x, t, prims, f"plan {reply.request_id} {reply.stage}", switches.PLAN_FIRST_STEP
        )

    def _keeps_current(self, reply: PlanReply) -> bool:
        """Whether a periodic replan's path loses to the valid path being followed.

        A periodic request asks whether there is a better way, not because the current
        path failed; its search returns the first feasible path, which from states that
        several primitives' S hold is as likely Land as Lie. Swapping it in unless it
        costs less than what remains of the current path (the current step in full) made
        the robot dither between them (Land, Lie, Land, ... after a small kick).
        """
        cur = self.path
        if cur is None or reply.request_id == cur.request_id:
            return False  # no path, or the refined form of the one being followed
        if self._triggers.trigger_of(reply.request_id) != "periodic":
            return False  # the current path failed (tube, next S, C) or the command changed
        if not (reply.step_costs and cur.step_costs):
            return False
        return reply.cost >= (1.0 - self.settings.switch_gain) * sum(cur.step_costs[cur.k :])

    # -- following -----------------------------------------------------------------------

    def follow(self, x: np.ndarray, t: float, prims) -> None:
        """This tick's hand-over decision, then (every ``tube_check_ticks``) the tube."""
        if self.path is not None:
            self._follow(x, t, prims)
        if self.path is not None and self._ex.tick_count % self.settings.tube_check_ticks == 0:
            self._check_tube(x, t, prims)

    def _follow(self, x: np.ndarray, t: float, prims) -> None:
        path = self.path
        step = path.steps[path.k]
        if path.k + 1 >= len(path.steps):
            return
        nxt = path.steps[path.k + 1]
        if t - path.step_start_s < step.dt_s:
            # A replan that starts with the active primitive again (its own Δt from the
            # state it settled in) does not restart the clock of the hand-over it missed.
            if self._due_since_s is not None:
                self._check_missed(t, nxt.primitive)
            return
        if prims[nxt.primitive].safe_roa.contains(x, np.asarray(nxt.args)):
            self._next_step(x, t, prims, "step done", switches.HANDOVER)
            return
        ex = self._ex
        if self._due_since_s is None:
            self._due_since_s = t  # kept across replans that start with the same step
        if not self._waiting_next:
            self._waiting_next = True
            ex.log(t, "next_not_in_S", primitive=nxt.primitive, k=path.k + 1)
        if self._forced_handover_due(x, t, nxt):
            ex.log(
                t,
                "forced_handover",
                primitive=ex.active,
                next=nxt.primitive,
                due_s=t - self._due_since_s,
            )
            reason = f"fallback: hand-over missed, at rest: {nxt.primitive} outside S"
            self._next_step(x, t, prims, reason, switches.FORCED_HANDOVER)
            return
        if not self._check_missed(t, nxt.primitive):
            self._triggers.request(t, "next_not_in_S")

    def _next_step(self, x: np.ndarray, t: float, prims, reason: str, kind: SwitchKind) -> None:
        """Start the path's next step; the hand-over it ends is no longer awaited."""
        self._waiting_next = False
        self._due_since_s, self.handover_missed = None, False
        self._start_step(self.path.k + 1, x, t, prims, reason, kind)

    def _forced_handover_due(self, x: np.ndarray, t: float, nxt: Step) -> bool:
        """Whether the missed hand-over to step ``nxt`` is to be made anyway
        (``forced_handover_s``)."""
        s = self.settings
        if not self.handover_missed or s.forced_handover_s is None:
            return False
        if t - self._due_since_s < s.missed_handover_s + s.forced_handover_s:
            return False
        if not slower_than(x, self._nq, s.forced_speed_mps, s.forced_omega_radps):
            return False
        ex = self._ex
        p = ex.primitives_at(ex.ground.foothold_top_m)[nxt.primitive]
        return bool(p.safe_set.contains(x, np.asarray(nxt.args)))

    def _check_missed(self, t: float, next_primitive: str) -> bool:
        """Whether the hand-over due since ``_due_since_s`` has just been found missed
        (logged, and an urgent replan barring the active primitive sent)."""
        limit = self.settings.missed_handover_s
        if self.handover_missed or limit is None or t - self._due_since_s < limit:
            return False
        self.handover_missed = True
        self._ex.log(
            t,
            "missed_handover",
            primitive=self._ex.active,
            next=next_primitive,
            due_s=t - self._due_since_s,
        )
        self._triggers.request(t, "missed_handover", urgent=True)
        return True

    def _start_step(
        self, k: int, x: np.ndarray, t: float, prims, reason: str, kind: SwitchKind
    ) -> None:
        ex = self._ex
        path = self.path
        step = path.steps[k]
        path.k = k
        path.step_start_s = t
        path.start_tick = ex.tick_count
        path.pred = None
        path.x_step0[:] = x
        p = prims[step.primitive]
        xi = np.asarray(step.args)
        path.d0 = math.sqrt(max(0.0, p.deviation_sq(x, xi, step.t0_s)))
        path.dead_s = float(p.dead_time_s(x, xi, step.t0_s))
        same = ex.active == step.primitive and same_args(ex.active_xi, step.args)
        if not same:
            ex.switch(step.primitive, tuple(step.args), x, t, reason, kind)

    # -- the tube ------------------------------------------------------------------------

    def _check_tube(self, x: np.ndarray, t: float, prims) -> None:
        s = self.settings
        path = self.path
        step = path.steps[path.k]
        p = prims[step.primitive]
        tau = t - path.step_start_s
        pred = self._prediction(path, p, np.asarray(step.args), step.t0_s)
        e = x - pred
        e *= p.deviation_weights
        dev = math.sqrt(float(e @ e))
        conv = p.convergence
        decay = math.exp(-conv.alpha_per_s * max(tau - path.dead_s, 0.0))
        bound = s.tube_scale * (conv.m * decay * path.d0 + conv.epsilon) + s.tube_floor
        if dev > bound:
            self._triggers.request(t, "tube", deviation=dev, bound=bound)

    def _prediction(self, path: ActivePath, p: Primitive, xi: np.ndarray, t0_s: float):
        """x*(x_step0, ξ, t0 + τ) (nx,) at this tick, τ = ticks since the step began × dt.

        One batched setpoint call gives the next TUBE_HORIZON_CHECKS tube checks' rows: a
        setpoint can cost about a millisecond (Stand's: inverse kinematics on rolling
        feet), too much for every tube check."""
        s = self.settings
        d = self._ex.tick_count - path.start_tick
        i, r = divmod(d - path.pred_tick0, s.tube_check_ticks)
        if path.pred is None or path.pred_prim is not p or r or not 0 <= i < len(path.pred):
            if not self._ex.batches(p):
                # Its setpoint does not run on columns (Land's): B rows cost B calls, a
                # 100-row batch was the tick's longest, so only this check's row.
                row = p.setpoint(path.x_step0, xi, t0_s + d * s.dt_s)
                path.pred = np.asarray(row, dtype=float).reshape(1, -1)
                path.pred_prim, path.pred_tick0 = p, d
                return path.pred[0]
            ticks = d + s.tube_check_ticks * np.arange(TUBE_HORIZON_CHECKS)
            n = ticks.size
            path.pred = p.setpoint_batch(
                np.broadcast_to(path.x_step0, (n, path.x_step0.size)),
                np.broadcast_to(xi, (n, xi.size)),
                t0_s + ticks * s.dt_s,
            )
            path.pred_prim, path.pred_tick0, i = p, d, 0
        return path.pred[i]
