"""Replanning triggers: when the executive asks the planner host for a new plan.

A request goes out when the command changes, on the first tick, when the measured state
leaves the active primitive's safe set C (for ``c_debounce_s``; contact conditions against
the highest recent foothold, :attr:`loco.ground.GroundEstimate.foothold_top_m`, so that
uneven ground is not read as a lifted foot), when the path follower asks (the tracking
tube left, the next step's S not holding, a hand-over missed, a stale result), when a
reflex drops the path, every ``replan_period_s`` with a path and every
``no_path_retry_s`` without one. Leaving S is *not* a trigger: S is a set of starting
states. Non-urgent triggers are rate-limited per trigger (``min_replan_interval_s``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from loco.executive.common import DAMPING, ROLL
from loco.executive.protocols import ExecutiveHost
from loco.planning_worker import PlanRequest


@dataclass(frozen=True)
class TriggerSettings:
    """When to ask for plans and what to ask (times in s of sim time; checked by
    :class:`loco.executive.ExecutiveConfig`, which builds them).

    Attributes:
        dt_s: tick length.
        replan_period_s: periodic replanning with a path.
        min_replan_interval_s: least time between two requests of the same non-urgent
            trigger.
        no_path_retry_s: request period while there is no path.
        c_debounce_s: the state must stay outside C this long to count as having left it
            (contact margins flicker for a tick or two at touchdown).
        plan_time_limit_s: the search's time limit per request.
        refine: post-processing of every feasible path ("nlp", "gradient", "none").
        planner: the search (a name of :data:`mp_ompl.ompl.PLANNERS`).
    """

    dt_s: float = 0.001
    replan_period_s: float = 1.0
    min_replan_interval_s: float = 0.2
    no_path_retry_s: float = 0.1
    c_debounce_s: float = 0.03
    plan_time_limit_s: float = 0.2
    refine: str = "nlp"
    planner: str = "mpg"


class ReplanTriggers:
    """Sends the plan requests and watches the triggers it owns (C, periodic, no path).

    Args:
        settings: the triggers' settings.
        host: the executive (its planner host is ``host.planner``).
        state: the executive's measured state buffer (nx,), filled in place every tick:
            each request carries a copy.
        seed: base of the per-request seeds (request id r gets ``(seed·1000003 + r) mod 2³¹``).
        barred: the primitives the next request's first step may not be (a missed
            hand-over's active primitive), asked at each request.
    """

    def __init__(
        self,
        settings: TriggerSettings,
        host: ExecutiveHost,
        state: np.ndarray,
        seed: int,
        barred: Callable[[], tuple[str, ...]],
    ) -> None:
        self.settings = settings
        self._ex = host
        self._x = state
        self._seed = int(seed)
        self._barred = barred
        self._next_id = 1
        self._last_request_s = -math.inf
        self._last_by_trigger: dict[str, float] = {}
        self._triggers: dict[int, str] = {}
        self._out_of_c_ticks = 0
        self.in_c = False
        self.requests = 0
        self.replan_requested = False  # set on ticks that sent a request (for the log)

    def trigger_of(self, request_id: int) -> str | None:
        """The trigger that sent request ``request_id`` (None: not sent here)."""
        return self._triggers.get(request_id)

    def on_switch(self) -> None:
        """A new primitive started: it begins inside its C."""
        self._out_of_c_ticks = 0
        self.in_c = True

    def request(self, t: float, trigger: str, urgent: bool = False, **info) -> None:
        """Ask for a plan from the current measured state, for ``trigger`` (logged
        ``replan_request`` with ``info``); a non-urgent trigger at most every
        ``min_replan_interval_s``. A host that raises on submit is logged as a fault."""
        s = self.settings
        if not urgent:
            last = self._last_by_trigger.get(trigger, -math.inf)
            if t - last < s.min_replan_interval_s:
                return
        ex = self._ex
        self._last_by_trigger[trigger] = t
        self._last_request_s = t
        rid = self._next_id
        self._next_id += 1
        barred = self._barred()
        if barred:
            info["barred"] = list(barred)
        request = PlanRequest(
            rid,
            self._x.copy(),
            t,
            (ex.command.primitive, ex.command.args),
            ex.ground.z_m,
            (self._seed * 1_000_003 + rid) % (2**31),
            s.plan_time_limit_s,
            s.refine,
            planner=s.planner,
            exclude_first=barred,
        )
        self.requests += 1
        self.replan_requested = True
        self._triggers[rid] = trigger
        ex.log(t, "replan_request", request_id=rid, trigger=trigger, **info)
        try:
            ex.planner.submit(request, ex.tick_count)
        except Exception as exc:
            ex.fault(t, "planner_submit_error", f"{type(exc).__name__}: {exc}")

    def watch_c(self, x: np.ndarray, t: float) -> None:
        """The C trigger: the state outside the active primitive's C for ``c_debounce_s``
        drops the path and asks for a plan at once (damping and Roll have no C)."""
        ex = self._ex
        if ex.active in (DAMPING, ROLL):
            return
        # C's contact condition is checked against the highest recent foothold, not the
        # highest foot in contact now: on uneven ground a stance foot that slid off a
        # stone hangs a few cm above the feet still down for tens of ms, and Walk
        # alone copes; on flat ground the two are the same.
        p = ex.primitives_at(ex.ground.foothold_top_m)[ex.active]
        if p.safe_set.contains(x, np.asarray(ex.active_xi)):
            self._out_of_c_ticks = 0
            self.in_c = True
        else:
            self._out_of_c_ticks += 1
            s = self.settings
            if self.in_c and self._out_of_c_ticks * s.dt_s >= s.c_debounce_s:
                self.in_c = False
                ex.log(t, "left_C", primitive=ex.active)
                ex.drop_path(t, "left_C")
                self.request(t, "left_C", urgent=True)

    def periodic(self, t: float) -> None:
        """The periodic trigger (``replan_period_s`` with a path, ``no_path_retry_s``
        without); none while the commanded primitive runs inside its C."""
        ex = self._ex
        s = self.settings
        no_path = ex.path is None
        if t - self._last_request_s >= (s.no_path_retry_s if no_path else s.replan_period_s):
            if not no_path and ex.commanded_active and self.in_c:
                # The commanded primitive runs inside its C: there is nothing to plan to.
                # (Its states need not be in its S, a set of *starting* states, so a plan
                # from here could lead away from a primitive that is doing its job.)
                self._last_request_s = t
            else:
                self.request(t, "no_path" if no_path else "periodic")
