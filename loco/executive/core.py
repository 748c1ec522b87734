"""The executive's facade: :class:`Executive`, the 1 kHz tick over its parts, and
:class:`TickPolicy`, what an experiment loop reads from it (or from a baseline)."""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from control.controllers.roll import RollController
from control.model import Robot, default_robot
from control.primitives import quadruped_primitives
from loco import switches
from loco.executive.common import DAMPING, PRIMITIVE_INDEX, ROLL, Command, same_args
from loco.executive.config import ExecutiveConfig
from loco.executive.fallbacks import FallbackChain, FallbackPolicy
from loco.executive.follower import ActivePath, PathFollower
from loco.executive.protocols import PlannerHost, Plant, Primitive
from loco.executive.triggers import ReplanTriggers
from loco.ground import GroundEstimate
from loco.switches import SwitchKind


class TickPolicy(Protocol):
    """What an experiment loop reads from the policy it runs (:class:`loco.executive.Executive`,
    :class:`loco.baselines.policy.BaselinePolicy`)."""

    command: Command
    ground: GroundEstimate
    events: list[dict]
    active_since_s: float

    @property
    def config(self) -> ExecutiveConfig: ...

    @property
    def requests(self) -> int:
        """Plan requests sent so far (0 for a policy that never plans)."""
        ...

    @property
    def replan_requested(self) -> bool:
        """Whether the last tick sent a plan request."""
        ...

    @property
    def active_index(self) -> int: ...

    @property
    def commanded_active(self) -> bool: ...

    def tick(
        self,
        q: np.ndarray,
        v: np.ndarray,
        contacts: np.ndarray,
        foot_pos_world: np.ndarray,
        t_s: float,
    ) -> np.ndarray: ...

    def primitives_at(self, ground_z_m: float) -> dict[str, Primitive]: ...


class Executive:
    """The 1 kHz loop's brain over a plant with the simulator's interface.

    Its parts: :attr:`follower` (:class:`~loco.executive.follower.PathFollower`),
    :attr:`triggers` (:class:`~loco.executive.triggers.ReplanTriggers`) and
    :attr:`fallbacks` (the rules of ``config.fallback_policy()``,
    :mod:`loco.executive.fallbacks`). The methods :meth:`switch`, :meth:`enter_damping`,
    :meth:`drop_path`, :meth:`request_plan`, :meth:`log` and :meth:`fault` are what the
    parts call (:class:`~loco.executive.protocols.ExecutiveHost`).

    Args:
        command: the commanded primitive.
        planner: the planner host (:class:`~loco.planning_worker.AsyncPlanner` or
            ``LockstepPlanner``, started by the caller).
        ground_z_m: initial ground height (m), see :mod:`loco.ground`.
        seed: base seed of the planner's per-request seeds.
        config: tuning (its fallback policy included).
        controller_options: per primitive name, options for ``make_controller``.
        robot: the robot (the A1 by default).
    """

    def __init__(
        self,
        command: Command,
        planner: PlannerHost,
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
        self._nonfinite = False
        # The first request goes out on the first tick, with the first measured state.
        self._started = False
        cfg = self.config
        self.triggers = ReplanTriggers(
            cfg.trigger_settings(), self, self._x, self.seed, self._barred
        )
        self.follower = PathFollower(cfg.follower_settings(), self, self.triggers)
        self.fallback_policy: FallbackPolicy = cfg.fallback_policy()
        self.fallbacks: FallbackChain = self.fallback_policy.build(self)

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

    @property
    def path(self) -> ActivePath | None:
        """The path being followed (None: none)."""
        return self.follower.path

    @property
    def in_c(self) -> bool:
        """Whether the measured state is in the active primitive's C (debounced)."""
        return self.triggers.in_c

    @property
    def requests(self) -> int:
        """Plan requests sent so far."""
        return self.triggers.requests

    @property
    def replan_requested(self) -> bool:
        """Whether this tick sent a plan request (for the log)."""
        return self.triggers.replan_requested

    def set_command(self, command: Command, t_s: float) -> None:
        """Change the command; a new plan is requested at once."""
        self.command = Command(command[0], tuple(float(a) for a in command[1]))
        self.log(t_s, "command", primitive=self.command.primitive, args=list(self.command.args))
        if self._started:  # before the first tick, the start request carries the command
            self.triggers.request(t_s, "command", urgent=True)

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
        self.triggers.replan_requested = False
        try:
            return self._tick(q, v, contacts, foot_pos_world, float(t_s))
        except Exception as exc:  # nothing may leave the loop
            self.fault(t_s, "executive_error", f"{type(exc).__name__}: {exc}")
            self.enter_damping(t_s, "executive_error", switches.EXECUTIVE_FAULT)
            return self._damping(self._v_good)

    def tick_plant(self, plant: Plant) -> np.ndarray:
        """:meth:`tick` on the plant's measured state; the torques are returned, not
        applied (the caller steps the plant)."""
        return self.tick(plant.q, plant.v, plant.foot_contacts, plant.foot_pos_world, plant.time_s)

    def primitives_at(self, ground_z_m: float) -> dict[str, object]:
        """The primitives over flat ground at ``ground_z_m`` (cached)."""
        return self._primitives(ground_z_m)

    def batches(self, p) -> bool:
        """False once an instance of primitive ``p`` (at any ground height) found that its
        setpoint does not run on columns (a primitive learns it on its first batched
        call, which also computes rows one by one to check)."""
        return all(
            getattr(ps[p.name], "setpoint_batches", True)
            for ps in self._prim_cache.values()
            if p.name in ps
        )

    # -- the tick ------------------------------------------------------------------------

    def _tick(self, q, v, contacts, foot_pos_world, t: float) -> np.ndarray:
        cfg = self.config
        if not math.isfinite(float(q @ q) + float(v @ v) + t):
            if not self._nonfinite:
                self._nonfinite = True
                self.fault(t, "nonfinite_state", "measured q or v not finite: damping")
            self.enter_damping(t, "nonfinite_state", switches.STATE_FAULT)
            return self._damping(self._v_good)
        triggers, follower, fallbacks = self.triggers, self.follower, self.fallbacks
        if self._nonfinite:
            self._nonfinite = False
            self.log(t, "fault_cleared", kind="nonfinite_state")
            triggers.request(t, "state_restored", urgent=True)
        x = self._x
        x[: self._nq] = q
        x[self._nq :] = v
        self._v_good[:] = v
        prims = self._primitives(self.ground.update(contacts, foot_pos_world))
        if not self._started:
            self._started = True
            triggers.request(t, "start", urgent=True)

        if self.tick_count % cfg.health_check_ticks == 0:
            self.planner.check_health(t)
            for event in self.planner.events():
                if event.kind in ("worker_died", "worker_hung"):
                    self.fault(t, event.kind, event.detail)
                else:
                    self.log(t, "planner", kind=event.kind, detail=event.detail)
        reply = self.planner.poll(self.tick_count)
        while reply is not None:
            follower.consider(reply, x, t, prims)
            reply = self.planner.poll(self.tick_count)

        triggers.watch_c(x, t)
        fallbacks.reflex(x, foot_pos_world, t, prims)
        follower.follow(x, t, prims)
        triggers.periodic(t)
        if follower.path is not None:
            reason = fallbacks.drops_path(x, t)
            if reason is not None:
                follower.drop(t, reason)
        if follower.path is None:
            fallbacks.decide(x, t, prims)
        else:
            fallbacks.on_path()
        return self._control(q, v, contacts, t)

    def _control(self, q, v, contacts, t: float) -> np.ndarray:
        if self.active == DAMPING:
            return self._damping(v)
        try:
            tau = self.controllers[self.active].compute(q, v, contacts, t)
        except Exception as exc:
            self.fault(t, "controller_error", f"{self.active}: {type(exc).__name__}: {exc}")
            self.enter_damping(t, "controller_error", switches.CONTROLLER_FAULT)
            return self._damping(v)
        if not math.isfinite(float(tau @ tau)):
            self.fault(t, "nonfinite_torque", f"{self.active} returned a non-finite torque")
            self.enter_damping(t, "nonfinite_torque", switches.CONTROLLER_FAULT)
            return self._damping(v)
        return tau

    def _damping(self, v: np.ndarray) -> np.ndarray:
        ctrl = self.controllers["lie"]
        np.multiply(v[6:], -self.config.damping_nms, out=self._tau)
        np.clip(self._tau, -ctrl.tau_max, ctrl.tau_max, out=self._tau)
        return self._tau.copy()

    def _barred(self) -> tuple[str, ...]:
        """The primitives a plan request bars from its first step: the active one while
        its hand-over is missed."""
        return (self.active,) if self.follower.handover_missed else ()

    # -- what the parts call -------------------------------------------------------------

    def switch(
        self,
        name: str,
        xi: tuple[float, ...],
        x: np.ndarray,
        t: float,
        reason: str,
        kind: SwitchKind,
    ) -> None:
        """Start primitive ``name`` (ξ ``xi``) from the measured state x, for ``reason``.

        The one way into a primitive (damping: :meth:`enter_damping`). The switch event
        carries ``kind`` (the part that asked) and ``certified``: whether x lies in S of
        ``name`` for ξ, tested here whatever the part tested (:mod:`loco.switches`). A
        controller whose reset raises sends damping instead.
        """
        try:
            self.controllers[name].reset(x, xi, t)
        except Exception as exc:
            self.fault(t, "controller_reset_error", f"{name}: {type(exc).__name__}: {exc}")
            self.enter_damping(t, "controller_reset_error", switches.CONTROLLER_FAULT)
            return
        certified = switches.in_safe_roa(self._primitives(self.ground.z_m), name, xi, x)
        self.log(
            t,
            "switch",
            primitive=name,
            args=list(xi),
            previous=self.active,
            reason=reason,
            certified=certified,
            kind=kind.name,
        )
        if kind.requires_s and not certified:
            # A path that tests S before it switches started a primitive outside it.
            self.fault(t, "uncertified_switch", f"{kind.name}: {name} started outside its S")
        self.active = name
        self.active_xi = xi
        self.active_since_s = t
        self.follower.on_switch()
        self.triggers.on_switch()
        self.fallbacks.on_switch()

    def enter_damping(self, t: float, reason: str, kind: SwitchKind) -> None:
        """Joint damping (no primitive, no S: an uncertified switch of ``kind``); the path,
        if any, is dropped."""
        if self.active != DAMPING:
            self.log(
                t,
                "switch",
                primitive=DAMPING,
                args=[],
                previous=self.active,
                reason=reason,
                certified=False,
                kind=kind.name,
            )
            self.active = DAMPING
            self.active_xi = ()
            self.active_since_s = t
        self.follower.drop(t, reason)

    def drop_path(self, t: float, reason: str) -> None:
        """Drop the path being followed, if any (logged ``path_dropped``)."""
        self.follower.drop(t, reason)

    def request_plan(self, t: float, trigger: str, urgent: bool = False, **info) -> None:
        """Ask the planner host for a plan from the measured state (see
        :meth:`~loco.executive.triggers.ReplanTriggers.request`)."""
        self.triggers.request(t, trigger, urgent, **info)

    def log(self, t: float, event_type: str, /, **data) -> None:
        """Append an event ``{t_s, type, **data}``."""
        self.events.append({"t_s": round(float(t), 6), "type": event_type, **data})

    def fault(self, t: float, kind: str, detail: str) -> None:
        """Log a fault event (the detail cut to 300 characters)."""
        self.log(t, "fault", kind=kind, detail=str(detail)[:300])

    # -- helpers ---------------------------------------------------------------------------

    def _primitives(self, ground_z_m: float) -> dict[str, object]:
        prims = self._prim_cache.get(ground_z_m)
        if prims is None:
            prims = {p.name: p for p in quadruped_primitives(ground_z_m, self.robot)}
            self._prim_cache[ground_z_m] = prims
        return prims
