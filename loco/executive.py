"""The motion primitive executive: the paper's 1 kHz control framework (Section IV-C).

Each tick (:meth:`Executive.tick`) the executive

1. checks the measured state (a non-finite one sends joint damping, logged);
2. takes any planner reply without waiting (a path planned from an older state is used
   only if its first transfer applies from the current measured state);
3. follows the current path: it moves to step k+1 when step k's Δt has elapsed and the
   measured state lies in S of step k+1; if Δt has elapsed but it does not, it keeps step
   k's primitive and asks for a new plan; once that hand-over has been due for
   ``missed_handover_s``, the new plans may not start with step k's primitive, and if
   none has replaced it ``forced_handover_s`` later, with the robot at rest and in step
   k+1's C, step k+1 starts outside its S (uncertified, logged);
4. asks for a new plan when the command changes, when the state leaves the active
   primitive's safe set C (for ``c_debounce_s``; contact conditions against the highest
   recent foothold, :attr:`loco.ground.GroundEstimate.foothold_top_m`, so that uneven
   ground is not read as a lifted foot), when it leaves the tracking tube
   ``||W (x - x*(t))|| <= tube_scale (M e^{-α τ} d0 + ε) + tube_floor`` around the
   step's prediction (τ from the step's start plus the primitive's dead time, when the
   envelope begins), and every ``replan_period_s``. Leaving S is *not* a trigger: S is a
   set of starting states;
5. with no valid path: keeps the active primitive while the state is in its C; else Land
   if Land's S holds the state; else, if a primitive was running and the trunk is upright
   (``fallback_land_tilt_rad``), Land outside its S (uncertified, logged); else joint
   damping. An upright robot being dragged (fast and not slowing) lies down with Lie and
   stays down until it has been slow for a while (``fallback_lie_speed_mps``). A robot
   at rest on its back or side (``fallback_roll_tilt_rad``), where no primitive's S
   reaches, drops its path and rolls onto its belly with Roll
   (:mod:`control.controllers.roll`, not a graph primitive) and plans again from there;
6. while Stand runs, steps in place with Walk when the capture point leaves the feet
   (:mod:`loco.step_reflex`, ``step_reflex_m``): outside the certificate, logged as
   ``step_reflex``;
7. runs the active primitive's controller (an exception or a non-finite torque sends
   damping, logged). No exception leaves :meth:`tick`.

Every switch goes through :meth:`Executive._switch` (damping: ``_enter_damping``), which
logs it with its kind (the path that asked: a hand-over, a plan's first step, a fallback,
...) and ``certified``, whether S of the primitive it starts holds the measured state
(:mod:`loco.switches`); the classification only observes.

Where S, C, ε, M and α come from does not matter here: they are read from the primitives
(``safe_roa``, ``safe_set``, ``convergence``, ``setpoint``, ``deviation_weights``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from control.controllers.roll import RollController
from control.model import Robot, default_robot
from control.primitives import PRIMITIVES, a1_primitives
from loco import step_reflex, switches
from loco.ground import GroundEstimate
from loco.planning_worker import PlanReply, PlanRequest
from loco.switches import SwitchKind
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.path import Step

#: The self-righting fallback's controller name (no graph primitive: no S, no C).
ROLL = RollController.name
#: Index of each primitive (and of Roll, last) in the per-tick log (-1: joint damping).
PRIMITIVE_INDEX: dict[str, int] = {name: i for i, name in enumerate((*PRIMITIVES, ROLL))}
DAMPING = "damping"
#: A robot past ``fallback_roll_tilt_rad`` rolls over only once slower than these (m/s,
#: rad/s): Roll's profile starts at rest, and a robot still tumbling lands elsewhere.
ROLL_SETTLED_SPEED_MPS = 0.3
ROLL_SETTLED_OMEGA_RADPS = 1.0
#: A missed hand-over is made anyway (``forced_handover_s``) only with the robot slower
#: than these (m/s, rad/s): settled where the active primitive left it.
FORCED_HANDOVER_SPEED_MPS = 0.05
FORCED_HANDOVER_OMEGA_RADPS = 0.2


#: Arguments equal within this count as the same (they pass through OMPL's normalised
#: controls, which round them by ~1e-15).
ARGS_TOL = 1e-9
#: Tube checks predicted ahead in one batched setpoint call.
TUBE_HORIZON_CHECKS = 100
#: The stepping reflex is checked every this many ticks (5 ms).
REFLEX_CHECK_TICKS = 5


def same_args(a, b) -> bool:
    """Whether argument tuples a and b are equal within :data:`ARGS_TOL`."""
    return len(a) == len(b) and all(abs(x - y) <= ARGS_TOL for x, y in zip(a, b, strict=True))


class Command(NamedTuple):
    """The commanded primitive P_d(ξ_d): a name and its full argument tuple."""

    primitive: str
    args: tuple[float, ...] = ()


@dataclass(frozen=True)
class ExecutiveConfig:
    """Tuning of the executive (times in s of sim time).

    Attributes:
        dt_s: tick length.
        replan_period_s: periodic replanning.
        min_replan_interval_s: least time between two requests of the same non-urgent
            trigger (tube, next-not-in-S, stale result, periodic).
        no_path_retry_s: request period while there is no valid path.
        c_debounce_s: the state must stay outside C this long to count as having left it
            (contact margins flicker for a tick or two at touchdown).
        tube_check_ticks: the tube is checked every this many ticks.
        tube_scale, tube_floor: the tube is tube_scale (M e^{-α τ} d0 + ε) + tube_floor.
        health_check_ticks: the planner host's health is checked every this many ticks.
        plan_time_limit_s: the search's time limit per request.
        refine: post-processing of every feasible path ("nlp", "gradient", "none").
        damping_nms: joint damping of the damping fallback (N·m·s/rad).
        switch_gain: a periodic replan's path replaces a valid current one only if it
            costs less than (1 - switch_gain) times what remains of the current path.
        planner: the search: ``mpg`` (ours, Algorithm 1) or OMPL's ``rrt``, ``kpiece``,
            ``est`` on the same SimpleSetup.
        step_reflex_m: while Stand runs, a capture point this far outside the feet (m)
            switches to Walk in place (:mod:`loco.step_reflex`; uncertified); None: off.
        fallback_land_tilt_rad: with no path, outside C and outside Land's S, a running
            primitive hands over to Land (uncertified) while the tilt is below this (rad),
            else to joint damping; None: always damping. (Land rolls a robot resting
            tilted on the ground over, so it is not offered beyond a small tilt.)
        fallback_lie_speed_mps, fallback_lie_after_s: with no path, an upright robot (tilt
            below ``fallback_land_tilt_rad``) outside Land's S whose planar base speed
            stays above this (m/s) for ``fallback_lie_after_s`` (s) without slowing is
            being dragged: it lies down (uncertified), whatever runs, even inside that
            primitive's C. Belly friction ends the drag, and a plan gets the robot up once
            an S holds it; kept upright instead, it trips and rolls over when the pull
            lets go. Lie entered so is kept until the speed has stayed at or below this
            for ``fallback_lie_after_s`` (hysteresis: handing a robot still dragged on its
            belly back to Land stands it up into the pull, and the two alternate every
            0.03-0.25 s until it flips onto its back, where no primitive reaches). None:
            never.
        missed_handover_s: a hand-over due this long (s) with the state still outside the
            next step's S is missed: the replans from then on, until the active primitive
            changes, bar it from the path's first step. Planned again from where it left
            the robot, it gets the same path from the same prediction (on the stones, Land
            can settle the robot tilted on a stone, predict it level and hand it to Walk,
            whose S stops at 2.9°, for the rest of the trial). None: never bar.
        forced_handover_s: a missed hand-over that no replan has replaced this long (s)
            after it was found missed, with the robot at rest (slower than
            :data:`FORCED_HANDOVER_SPEED_MPS` / :data:`FORCED_HANDOVER_OMEGA_RADPS`) and in
            the next step's C, is made anyway: the next step starts outside its S
            (uncertified, logged ``forced_handover``). On the stones Land settles the robot
            up to 5° tilted on a stone, which no identified S holds (Walk's tilt face is
            2.9°, Stand's 4.2°), and the robot stood in Land to the end of the trial.
            None: never.
        fallback_roll_tilt_rad: a robot tilted at least this much (rad) and slower than
            :data:`ROLL_SETTLED_SPEED_MPS` / :data:`ROLL_SETTLED_OMEGA_RADPS` drops its
            path, if any, and rolls onto its belly with Roll (uncertified: no S is
            identified for it), which then holds Lie's folded pose until a plan takes
            over; if it is still past the tilt when its profile ends, it rolls again.
            60° (unitree_guide's passive tilt) is past every identified S (the widest,
            Land's resting box, admits 29°) and catches a robot that one roll left on its
            side (87° in 1 of 16 seeded starts, tests/loco/test_roll.py); Roll rights robots at
            rest from 45° to 180°. None: never (the robot stays in damping).
    """

    dt_s: float = 0.001
    replan_period_s: float = 1.0
    min_replan_interval_s: float = 0.2
    no_path_retry_s: float = 0.1
    c_debounce_s: float = 0.03
    tube_check_ticks: int = 10
    tube_scale: float = 3.0
    tube_floor: float = 0.1
    health_check_ticks: int = 20
    plan_time_limit_s: float = 0.2
    refine: str = "nlp"
    damping_nms: float = 2.0
    switch_gain: float = 0.1
    planner: str = "mpg"
    step_reflex_m: float | None = 0.03
    fallback_land_tilt_rad: float | None = math.radians(20.0)
    fallback_lie_speed_mps: float | None = 1.0
    fallback_lie_after_s: float = 0.2
    fallback_roll_tilt_rad: float | None = math.radians(60.0)
    missed_handover_s: float | None = 0.5
    forced_handover_s: float | None = 1.5

    def __post_init__(self) -> None:
        from mp_ompl.ompl import PLANNERS

        if self.planner not in PLANNERS:
            raise UnknownNameError("planner", self.planner, PLANNERS)
        for name in ("dt_s", "replan_period_s", "no_path_retry_s", "plan_time_limit_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise OutOfRangeError(name, value, "(0, inf) s")
        for name in (
            "min_replan_interval_s", "c_debounce_s", "tube_floor", "damping_nms",
        ):  # fmt: skip
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise OutOfRangeError(name, value, "[0, inf)")
        for name, ok, allowed in (
            ("fallback_land_tilt_rad", lambda v: 0.0 <= v <= math.pi, "[0, pi] rad or None"),
            ("fallback_lie_speed_mps", lambda v: v > 0.0, "(0, inf) m/s or None"),
            ("fallback_roll_tilt_rad", lambda v: 0.0 < v <= math.pi, "(0, pi] rad or None"),
            ("step_reflex_m", lambda v: v >= 0.0, "[0, inf) m or None"),
            ("missed_handover_s", lambda v: v >= 0.0, "[0, inf) s or None"),
            ("forced_handover_s", lambda v: v >= 0.0, "[0, inf) s or None"),
        ):
            value = getattr(self, name)
            if value is not None and not (
                isinstance(value, (int, float)) and math.isfinite(value) and ok(value)
            ):
                raise OutOfRangeError(name, value, allowed)
        if not (math.isfinite(self.fallback_lie_after_s) and self.fallback_lie_after_s >= 0.0):
            raise OutOfRangeError("fallback_lie_after_s", self.fallback_lie_after_s, "[0, inf) s")
        if not (math.isfinite(self.switch_gain) and 0.0 <= self.switch_gain < 1.0):
            raise OutOfRangeError("switch_gain", self.switch_gain, "[0, 1)")
        if not (math.isfinite(self.tube_scale) and self.tube_scale > 0.0):
            raise OutOfRangeError("tube_scale", self.tube_scale, "(0, inf)")
        for name in ("tube_check_ticks", "health_check_ticks"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 1):
                raise OutOfRangeError(name, getattr(self, name), "integers >= 1")


class _ActivePath:
    """The path being followed: its steps, the current index and the step's start."""

    __slots__ = (
        "d0", "dead_s", "k", "pred", "pred_prim", "pred_tick0", "request_id", "stage",
        "start_tick", "step_costs", "step_start_s", "steps", "x_step0",
    )  # fmt: skip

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


class Executive:
    """The 1 kHz loop's brain over a plant with the simulator's interface.

    Args:
        command: the commanded primitive.
        planner: an :class:`~loco.planning_worker.AsyncPlanner` or ``LockstepPlanner``
            (started by the caller).
        ground_z_m: initial ground height (m), see :mod:`loco.ground`.
        seed: base seed of the planner's per-request seeds.
        config: tuning.
        controller_options: per primitive name, options for ``make_controller``.
        robot: the robot (the A1 by default).
    """

    def __init__(
        self,
        command: Command,
        planner,
        *,
        ground_z_m: float = 0.0,
        seed: int = 0,
        config: ExecutiveConfig | None = None,
        controller_options: dict[str, dict] | None = None,
        robot: Robot | None = None,
    ) -> None:
        self.robot = robot or default_robot()
        self.config = config or ExecutiveConfig()
        self.planner = planner
        self.seed = int(seed)
        self.ground = GroundEstimate(ground_z_m, self.robot.foot_radius_m)
        self._prim_cache: dict[float, dict[str, object]] = {}
        prims = self._primitives(self.ground.z_m)
        options = controller_options or {}
        self.controllers = {
            name: p.make_controller(**options.get(name, {})) for name, p in prims.items()
        }
        self.controllers[ROLL] = RollController(robot=self.robot, **options.get(ROLL, {}))
        self.events: list[dict] = []
        self.command = Command(command[0], tuple(float(a) for a in command[1]))
        self._x = np.zeros(self.robot.nx)
        self._tau = np.zeros(12)
        self._v_good = np.zeros(self.robot.nv)
        self._nq = self.robot.nq
        self.tick_count = 0
        self.active = DAMPING
        self.active_xi: tuple[float, ...] = ()
        self.active_since_s = 0.0
        self._path: _ActivePath | None = None
        self._applied: set[tuple[int, str]] = set()
        self._next_id = 1
        self._last_request_s = -math.inf
        self._last_by_trigger: dict[str, float] = {}
        self._triggers: dict[int, str] = {}
        self._out_of_c_ticks = 0
        self._in_c = False
        # (t_s, speed_mps) at the start of the current no-path spell above the drag speed
        self._fast_since: tuple[float, float] | None = None
        # Lie entered for a drag, and since when the robot has been slow (None: fast).
        self._drag_lie: bool = False
        self._slow_since: float | None = None
        self._nonfinite = False
        self._waiting_next = False
        # Since when the current step's hand-over has been due (None: not due), and whether
        # it has been missed (replans bar the active primitive from the first step).
        self._due_since_s: float | None = None
        self._handover_missed = False
        self._reflex = False  # Walk in place was started by the stepping reflex
        self.replan_requested = False  # set on ticks that sent a request (for the log)
        self.requests = 0
        # The first request goes out on the first tick, with the first measured state.
        self._started = False

    # -- public --------------------------------------------------------------------------

    @property
    def commanded_active(self) -> bool:
        """Whether the commanded primitive with the commanded arguments is active."""
        return self.active == self.command.primitive and same_args(
            self.active_xi, self.command.args
        )

    @property
    def active_index(self) -> int:
        return PRIMITIVE_INDEX.get(self.active, -1)

    def set_command(self, command: Command, t_s: float) -> None:
        """Change the command; a new plan is requested at once."""
        self.command = Command(command[0], tuple(float(a) for a in command[1]))
        self._log(t_s, "command", primitive=self.command.primitive, args=list(self.command.args))
        if self._started:  # before the first tick, the start request carries the command
            self._request_new_plan(t_s, "command", urgent=True)

    def tick(
        self,
        q: np.ndarray,
        v: np.ndarray,
        contacts: np.ndarray,
        foot_pos_world: np.ndarray,
        t_s: float,
    ) -> np.ndarray:
        """Joint torques (12,) (N·m) for this tick. Never raises."""
        self.tick_count += 1
        self.replan_requested = False
        try:
            return self._tick(q, v, contacts, foot_pos_world, float(t_s))
        except Exception as exc:  # nothing may leave the loop
            self._fault(t_s, "executive_error", f"{type(exc).__name__}: {exc}")
            self._enter_damping(t_s, "executive_error", switches.EXECUTIVE_FAULT)
            return self._damping(self._v_good)

    # -- the tick ------------------------------------------------------------------------

    def _tick(self, q, v, contacts, foot_pos_world, t: float) -> np.ndarray:
        cfg = self.config
        if not math.isfinite(float(q @ q) + float(v @ v) + t):
            if not self._nonfinite:
                self._nonfinite = True
                self._fault(t, "nonfinite_state", "measured q or v not finite: damping")
            self._enter_damping(t, "nonfinite_state", switches.STATE_FAULT)
            return self._damping(self._v_good)
        if self._nonfinite:
            self._nonfinite = False
            self._log(t, "fault_cleared", kind="nonfinite_state")
            self._request_new_plan(t, "state_restored", urgent=True)
        x = self._x
        x[: self._nq] = q
        x[self._nq :] = v
        self._v_good[:] = v
        prims = self._primitives(self.ground.update(contacts, foot_pos_world))
        if not self._started:
            self._started = True
            self._request_new_plan(t, "start", urgent=True)

        if self.tick_count % cfg.health_check_ticks == 0:
            self.planner.check_health(t)
            for event in self.planner.events():
                if event.kind in ("worker_died", "worker_hung"):
                    self._fault(t, event.kind, event.detail)
                else:
                    self._log(t, "planner", kind=event.kind, detail=event.detail)
        reply = self.planner.poll(self.tick_count)
        while reply is not None:
            self._consider(reply, x, t, prims)
            reply = self.planner.poll(self.tick_count)

        if self.active not in (DAMPING, ROLL):
            # C's contact condition is checked against the highest recent foothold, not the
            # highest foot in contact now: on uneven ground a stance foot that slid off a
            # stone hangs a few cm above the feet still down for up to ~90 ms, and Walk
            # alone copes (pair clearance > 1 cm for >= 30 ms 0-5 times per 20 s on the
            # stones, every run successful); on flat ground the two are the same.
            p = self._primitives(self.ground.foothold_top_m)[self.active]
            if p.safe_set.contains(x, np.asarray(self.active_xi)):
                self._out_of_c_ticks = 0
                self._in_c = True
            else:
                self._out_of_c_ticks += 1
                if self._in_c and self._out_of_c_ticks * cfg.dt_s >= cfg.c_debounce_s:
                    self._in_c = False
                    self._log(t, "left_C", primitive=self.active)
                    if self._path is not None:
                        self._path = None
                        self._log(t, "path_dropped", reason="left_C")
                    self._request_new_plan(t, "left_C", urgent=True)

        if cfg.step_reflex_m is not None and self.tick_count % REFLEX_CHECK_TICKS == 0:
            self._step_reflex(x, foot_pos_world, t, prims)
        if self._path is not None:
            self._follow(x, t, prims)
        if self._path is not None and self.tick_count % cfg.tube_check_ticks == 0:
            self._check_tube(x, t, prims)

        if t - self._last_request_s >= (
            cfg.no_path_retry_s if self._path is None else cfg.replan_period_s
        ):
            if self._path is not None and self.commanded_active and self._in_c:
                # The commanded primitive runs inside its C: there is nothing to plan to.
                # (Its states need not be in its S, a set of *starting* states, so a plan
                # from here could lead away from a primitive that is doing its job.)
                self._last_request_s = t
            else:
                self._request_new_plan(t, "no_path" if self._path is None else "periodic")

        if self._path is not None and self._tipped_at_rest(x):
            # No S holds a robot on its back; a path kept waiting for its next step's S
            # (Land ran while the robot went over) would hold it there to the end.
            self._path = None
            self._log(t, "path_dropped", reason="upside down")
        if self._path is None:
            self._fallback(x, t, prims)
        else:
            self._fast_since = None
        return self._control(q, v, contacts, t)

    def _control(self, q, v, contacts, t: float) -> np.ndarray:
        if self.active == DAMPING:
            return self._damping(v)
        try:
            tau = self.controllers[self.active].compute(q, v, contacts, t)
        except Exception as exc:
            self._fault(t, "controller_error", f"{self.active}: {type(exc).__name__}: {exc}")
            self._enter_damping(t, "controller_error", switches.CONTROLLER_FAULT)
            return self._damping(v)
        if not math.isfinite(float(tau @ tau)):
            self._fault(t, "nonfinite_torque", f"{self.active} returned a non-finite torque")
            self._enter_damping(t, "nonfinite_torque", switches.CONTROLLER_FAULT)
            return self._damping(v)
        return tau

    def _damping(self, v: np.ndarray) -> np.ndarray:
        ctrl = self.controllers["lie"]
        np.multiply(v[6:], -self.config.damping_nms, out=self._tau)
        np.clip(self._tau, -ctrl.tau_max, ctrl.tau_max, out=self._tau)
        return self._tau.copy()

    # -- planner replies -----------------------------------------------------------------

    def _consider(self, reply: PlanReply, x: np.ndarray, t: float, prims) -> None:
        key = (reply.request_id, reply.stage)
        if key in self._applied:
            return  # never swap in the same policy twice
        self._applied.add(key)
        self._log(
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
            self._fault(t, "planner_error", reply.error)
            return
        if reply.status != "exact" or not reply.steps:
            return
        if self._path is not None and reply.request_id < self._path.request_id:
            self._log(t, "result_ignored", request_id=reply.request_id, reason="older")
            return
        if self._keeps_current(reply):
            self._log(t, "result_ignored", request_id=reply.request_id, reason="not cheaper")
            return
        first = reply.steps[0]
        p = prims[first.primitive]
        xi = np.asarray(first.args)
        # The path was planned from the request's state; it is used only if its first
        # transfer applies from the state measured now: x in S(ξ), with Δt stretched to
        # this state's Δt_min if that is longer (Proposition 1 from the new start).
        if not p.safe_roa.contains(x, xi):
            self._log(
                t, "result_rejected", request_id=reply.request_id, stage=reply.stage,
                reason="first transfer does not apply from the current state",
            )  # fmt: skip
            self._request_new_plan(t, "stale_result", urgent=True)
            return
        steps = reply.steps
        dt_min = float(p.dt_min(x, xi, first.t0_s))
        if dt_min > first.dt_s:
            steps = (first._replace(dt_s=dt_min), *steps[1:])
            self._log(t, "first_step_stretched", request_id=reply.request_id, dt_s=dt_min)
        path = _ActivePath(steps, reply.request_id, reply.stage, self.robot.nx, reply.step_costs)
        self._path = path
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
        the robot dither between them (Land, Lie, Land, ... for 5 s after a 2 N·s kick).
        """
        cur = self._path
        if cur is None or reply.request_id == cur.request_id:
            return False  # no path, or the refined form of the one being followed
        if self._triggers.get(reply.request_id) != "periodic":
            return False  # the current path failed (tube, next S, C) or the command changed
        if not (reply.step_costs and cur.step_costs):
            return False
        return reply.cost >= (1.0 - self.config.switch_gain) * sum(cur.step_costs[cur.k :])

    def _start_step(
        self, k: int, x: np.ndarray, t: float, prims, reason: str, kind: SwitchKind
    ) -> None:
        path = self._path
        step = path.steps[k]
        path.k = k
        path.step_start_s = t
        path.start_tick = self.tick_count
        path.pred = None
        path.x_step0[:] = x
        p = prims[step.primitive]
        xi = np.asarray(step.args)
        path.d0 = math.sqrt(max(0.0, p.deviation_sq(x, xi, step.t0_s)))
        path.dead_s = float(p.dead_time_s(x, xi, step.t0_s))
        same = self.active == step.primitive and same_args(self.active_xi, step.args)
        if not same:
            self._switch(step.primitive, tuple(step.args), x, t, reason, kind)

    def _switch(
        self, name: str, xi: tuple[float, ...], x: np.ndarray, t: float, reason: str,
        kind: SwitchKind,
    ) -> None:  # fmt: skip
        """Start primitive ``name`` (ξ ``xi``) from the measured state x, for ``reason``.

        The one way into a primitive (damping: :meth:`_enter_damping`). The switch event
        carries ``kind`` (the path that asked) and ``certified``: whether x lies in S of
        ``name`` for ξ, tested here whatever the path tested (:mod:`loco.switches`).
        """
        try:
            self.controllers[name].reset(x, xi, t)
        except Exception as exc:
            self._fault(t, "controller_reset_error", f"{name}: {type(exc).__name__}: {exc}")
            self._enter_damping(t, "controller_reset_error", switches.CONTROLLER_FAULT)
            return
        certified = switches.in_safe_roa(self._primitives(self.ground.z_m), name, xi, x)
        self._log(
            t, "switch", primitive=name, args=list(xi), previous=self.active, reason=reason,
            certified=certified, kind=kind.name,
        )  # fmt: skip
        if kind.requires_s and not certified:
            # A path that tests S before it switches started a primitive outside it.
            self._fault(t, "uncertified_switch", f"{kind.name}: {name} started outside its S")
        self.active = name
        self.active_xi = xi
        self.active_since_s = t
        self._due_since_s, self._handover_missed = None, False
        self._reflex = False
        self._out_of_c_ticks = 0
        self._in_c = True
        self._drag_lie, self._slow_since = False, None

    def _enter_damping(self, t: float, reason: str, kind: SwitchKind) -> None:
        """Joint damping (no primitive, no S: an uncertified switch of ``kind``); the path,
        if any, is dropped."""
        if self.active != DAMPING:
            self._log(
                t, "switch", primitive=DAMPING, args=[], previous=self.active, reason=reason,
                certified=False, kind=kind.name,
            )  # fmt: skip
            self.active = DAMPING
            self.active_xi = ()
            self.active_since_s = t
        if self._path is not None:
            self._path = None
            self._log(t, "path_dropped", reason=reason)

    # -- path following and triggers -------------------------------------------------------

    def _follow(self, x: np.ndarray, t: float, prims) -> None:
        path = self._path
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
        if self._due_since_s is None:
            self._due_since_s = t  # kept across replans that start with the same step
        if not self._waiting_next:
            self._waiting_next = True
            self._log(t, "next_not_in_S", primitive=nxt.primitive, k=path.k + 1)
        if self._forced_handover_due(x, t, nxt):
            self._log(
                t, "forced_handover", primitive=self.active, next=nxt.primitive,
                due_s=t - self._due_since_s,
            )  # fmt: skip
            reason = f"fallback: hand-over missed, at rest: {nxt.primitive} outside S"
            self._next_step(x, t, prims, reason, switches.FORCED_HANDOVER)
            return
        if not self._check_missed(t, nxt.primitive):
            self._request_new_plan(t, "next_not_in_S")

    def _next_step(self, x: np.ndarray, t: float, prims, reason: str, kind: SwitchKind) -> None:
        """Start the path's next step; the hand-over it ends is no longer awaited."""
        self._waiting_next = False
        self._due_since_s, self._handover_missed = None, False
        self._start_step(self._path.k + 1, x, t, prims, reason, kind)

    def _forced_handover_due(self, x: np.ndarray, t: float, nxt) -> bool:
        """Whether the missed hand-over to step ``nxt`` is to be made anyway
        (``ExecutiveConfig.forced_handover_s``)."""
        cfg = self.config
        if not self._handover_missed or cfg.forced_handover_s is None:
            return False
        if t - self._due_since_s < cfg.missed_handover_s + cfg.forced_handover_s:
            return False
        if not self._slower_than(x, FORCED_HANDOVER_SPEED_MPS, FORCED_HANDOVER_OMEGA_RADPS):
            return False
        p = self._primitives(self.ground.foothold_top_m)[nxt.primitive]
        return bool(p.safe_set.contains(x, np.asarray(nxt.args)))

    def _check_missed(self, t: float, next_primitive: str) -> bool:
        """Whether the hand-over due since ``_due_since_s`` has just been found missed
        (logged, and an urgent replan barring the active primitive sent)."""
        limit = self.config.missed_handover_s
        if self._handover_missed or limit is None or t - self._due_since_s < limit:
            return False
        self._handover_missed = True
        self._log(
            t, "missed_handover", primitive=self.active, next=next_primitive,
            due_s=t - self._due_since_s,
        )  # fmt: skip
        self._request_new_plan(t, "missed_handover", urgent=True)
        return True

    def _check_tube(self, x: np.ndarray, t: float, prims) -> None:
        path = self._path
        step = path.steps[path.k]
        p = prims[step.primitive]
        tau = t - path.step_start_s
        pred = self._prediction(path, p, np.asarray(step.args), step.t0_s)
        e = x - pred
        e *= p.deviation_weights
        dev = math.sqrt(float(e @ e))
        conv = p.convergence
        decay = math.exp(-conv.alpha_per_s * max(tau - path.dead_s, 0.0))
        bound = (
            self.config.tube_scale * (conv.m * decay * path.d0 + conv.epsilon)
            + self.config.tube_floor
        )
        if dev > bound:
            self._request_new_plan(t, "tube", deviation=dev, bound=bound)

    def _prediction(self, path: _ActivePath, p, xi: np.ndarray, t0_s: float) -> np.ndarray:
        """x*(x_step0, ξ, t0 + τ) (nx,) at this tick, τ = ticks since the step began × dt.

        One batched setpoint call gives the next TUBE_HORIZON_CHECKS tube checks' rows: a
        setpoint can cost ~1 ms (Stand's: inverse kinematics on rolling feet), too much for
        every tenth tick (it was the tick's p99), and 100 rows cost ~3 ms once a second."""
        cfg = self.config
        d = self.tick_count - path.start_tick
        i, r = divmod(d - path.pred_tick0, cfg.tube_check_ticks)
        if path.pred is None or path.pred_prim is not p or r or not 0 <= i < len(path.pred):
            if not self._batches(p):
                # Its setpoint does not run on columns (Land's): B rows cost B calls, a
                # 100-row batch was the tick's longest, so only this check's row.
                row = p.setpoint(path.x_step0, xi, t0_s + d * cfg.dt_s)
                path.pred = np.asarray(row, dtype=float).reshape(1, -1)
                path.pred_prim, path.pred_tick0 = p, d
                return path.pred[0]
            ticks = d + cfg.tube_check_ticks * np.arange(TUBE_HORIZON_CHECKS)
            n = ticks.size
            path.pred = p.setpoint_batch(
                np.broadcast_to(path.x_step0, (n, path.x_step0.size)),
                np.broadcast_to(xi, (n, xi.size)),
                t0_s + ticks * cfg.dt_s,
            )
            path.pred_prim, path.pred_tick0, i = p, d, 0
        return path.pred[i]

    def _batches(self, p) -> bool:
        """False once an instance of primitive ``p`` (at any ground height) found that its
        setpoint does not run on columns (a primitive learns it on its first batched
        call, which also computes rows one by one to check)."""
        return all(
            getattr(ps[p.name], "_batch_ok", None) is not False
            for ps in self._prim_cache.values()
            if p.name in ps
        )

    def _step_reflex(self, x: np.ndarray, foot_pos_world: np.ndarray, t: float, prims) -> None:
        """Stand → Walk(h, 0, 0, 0) when the capture point leaves the feet; back to the
        command once Walk has stepped for a trot period, the capture point is inside and
        the command's S holds (see :mod:`loco.step_reflex`)."""
        nq = self._nq
        q, v = x[:nq], x[nq:]
        if self.active == "stand" and step_reflex.tilt_rad(q) < step_reflex.MAX_TILT_RAD:
            margin = step_reflex.capture_point_margin_m(q, v, foot_pos_world, self.ground.z_m)
            if margin >= -self.config.step_reflex_m:
                return
            self._log(t, "step_reflex", margin_m=margin)
            if self._path is not None:
                self._path = None
                self._log(t, "path_dropped", reason="step_reflex")
            # The commanded height if the command has one (Stand's and Walk's ξ[0]), else
            # the middle of Walk's range.
            walk = prims["walk"].args
            lo, hi = walk.low[0], walk.high[0]
            h = self.command.args[0] if self.command.primitive in ("stand", "walk") else None
            h = float(np.clip(h, lo, hi)) if h is not None else 0.5 * (lo + hi)
            reason = f"step reflex: capture point {-margin:.3f} m outside the feet"
            self._switch("walk", (h, 0.0, 0.0, 0.0), x, t, reason, switches.STEP_REFLEX)
            self._reflex = True
            self._request_new_plan(t, "step_reflex", urgent=True)
        elif self._reflex and self.active == "walk" and self._path is None:
            if t - self.active_since_s < step_reflex.MIN_STEP_S:
                return
            margin = step_reflex.capture_point_margin_m(q, v, foot_pos_world, self.ground.z_m)
            cmd = self.command
            if margin > 0.0 and prims[cmd.primitive].safe_roa.contains(x, np.asarray(cmd.args)):
                reason = "step reflex done: command's S holds"
                self._switch(cmd.primitive, cmd.args, x, t, reason, switches.STEP_REFLEX_RETURN)

    def _fallback(self, x: np.ndarray, t: float, prims) -> None:
        if self._roll_over(x, t):
            return
        if self._dragged(x, t) and not prims["land"].safe_roa.contains(x, np.zeros(0)):
            reason = "fallback: no path, dragged: Lie outside S"
            self._switch("lie", (), x, t, reason, switches.LIE_DRAGGED)
            self._drag_lie = True
            return
        if self._drag_lie and self.active == "lie" and not self._drag_over(x, t):
            return  # still dragged on its belly: standing up now would stand into the pull
        if self.active != DAMPING and self._in_c:
            return  # keep the active primitive while the state is in its C
        if self.active == "land":
            return
        if prims["land"].safe_roa.contains(x, np.zeros(0)):
            reason = "fallback: no path, Land's S holds"
            self._switch("land", (), x, t, reason, switches.LAND_IN_S)
        elif self.active != DAMPING and self._upright_for_land(x):
            # Uncertified: no S holds the state, but an upright robot whose primitive just
            # lost its footing is caught better by Land (feet under the hips, compliant)
            # than dropped by damping, which also fails Land's C moments later.
            reason = "fallback: no path, upright: Land outside S"
            self._switch("land", (), x, t, reason, switches.LAND_OUTSIDE_S)
        elif self.active != DAMPING:
            self._enter_damping(t, "fallback: no path, outside C and Land's S", switches.DAMPING)

    def _roll_over(self, x: np.ndarray, t: float) -> bool:
        """Roll a robot at rest on its back or side onto its belly; True while Roll holds
        the robot (rolling, or keeping Lie's pose until a plan takes over)."""
        if self.active == ROLL:
            if t >= self.controllers[ROLL].done_s and self._tipped_at_rest(x):
                reason = "fallback: rolled, still upside down: again"
                self._switch(ROLL, (), x, t, reason, switches.ROLL_OVER)
            return True
        if self._tipped_at_rest(x):
            self._switch(ROLL, (), x, t, "fallback: no path, upside down: Roll", switches.ROLL_OVER)
            return True
        return False

    def _tipped_at_rest(self, x: np.ndarray) -> bool:
        """Whether the robot is past ``fallback_roll_tilt_rad`` and (nearly) at rest."""
        limit = self.config.fallback_roll_tilt_rad
        nq = self._nq
        if limit is None or step_reflex.tilt_rad(x[:nq]) < limit:
            return False
        return self._slower_than(x, ROLL_SETTLED_SPEED_MPS, ROLL_SETTLED_OMEGA_RADPS)

    def _slower_than(self, x: np.ndarray, speed_mps: float, omega_radps: float) -> bool:
        """Whether the base moves slower than ``speed_mps`` and turns slower than
        ``omega_radps``."""
        nq = self._nq
        v, w = x[nq : nq + 3], x[nq + 3 : nq + 6]
        return float(v @ v) < speed_mps**2 and float(w @ w) < omega_radps**2

    def _dragged(self, x: np.ndarray, t: float) -> bool:
        """Whether an upright robot is being dragged: with no path, its planar base speed
        has stayed above ``fallback_lie_speed_mps`` for ``fallback_lie_after_s`` and is no
        lower than when that spell began (a kick's or a landing's speed decays, a pull's
        does not)."""
        cfg = self.config
        lim = cfg.fallback_lie_speed_mps
        speed_mps = math.hypot(x[self._nq], x[self._nq + 1])
        if (
            lim is None
            or self.active in ("lie", DAMPING)
            or speed_mps <= lim
            or not self._upright_for_land(x)
        ):
            self._fast_since = None
            return False
        if self._fast_since is None:
            self._fast_since = (t, speed_mps)
        t0, speed0 = self._fast_since
        return t - t0 >= cfg.fallback_lie_after_s and speed_mps >= speed0

    def _drag_over(self, x: np.ndarray, t: float) -> bool:
        """Whether the planar base speed has stayed at or below ``fallback_lie_speed_mps``
        for ``fallback_lie_after_s`` (the drag that laid the robot down has ended)."""
        cfg = self.config
        if math.hypot(x[self._nq], x[self._nq + 1]) > cfg.fallback_lie_speed_mps:
            self._slow_since = None
            return False
        if self._slow_since is None:
            self._slow_since = t
        return t - self._slow_since >= cfg.fallback_lie_after_s

    def _upright_for_land(self, x: np.ndarray) -> bool:
        limit = self.config.fallback_land_tilt_rad
        return limit is not None and step_reflex.tilt_rad(x[: self._nq]) < limit

    def _request_new_plan(self, t: float, trigger: str, urgent: bool = False, **info) -> None:
        cfg = self.config
        if not urgent:
            last = self._last_by_trigger.get(trigger, -math.inf)
            if t - last < cfg.min_replan_interval_s:
                return
        self._last_by_trigger[trigger] = t
        self._last_request_s = t
        rid = self._next_id
        self._next_id += 1
        barred = (self.active,) if self._handover_missed else ()
        if barred:
            info["barred"] = list(barred)
        request = PlanRequest(
            rid,
            self._x.copy(),
            t,
            (self.command.primitive, self.command.args),
            self.ground.z_m,
            (self.seed * 1_000_003 + rid) % (2**31),
            cfg.plan_time_limit_s,
            cfg.refine,
            planner=cfg.planner,
            exclude_first=barred,
        )
        self.requests += 1
        self.replan_requested = True
        self._triggers[rid] = trigger
        self._log(t, "replan_request", request_id=rid, trigger=trigger, **info)
        try:
            self.planner.submit(request, self.tick_count)
        except Exception as exc:
            self._fault(t, "planner_submit_error", f"{type(exc).__name__}: {exc}")

    # -- helpers ---------------------------------------------------------------------------

    def _primitives(self, ground_z_m: float) -> dict[str, object]:
        prims = self._prim_cache.get(ground_z_m)
        if prims is None:
            prims = {p.name: p for p in a1_primitives(ground_z_m, self.robot)}
            self._prim_cache[ground_z_m] = prims
        return prims

    def primitives_at(self, ground_z_m: float) -> dict[str, object]:
        """The primitives over flat ground at ``ground_z_m`` (cached)."""
        return self._primitives(ground_z_m)

    def _log(self, t: float, event_type: str, /, **data) -> None:
        self.events.append({"t_s": round(float(t), 6), "type": event_type, **data})

    def _fault(self, t: float, kind: str, detail: str) -> None:
        self._log(t, "fault", kind=kind, detail=str(detail)[:300])
