"""The executive's decisions, driven directly: a scripted planner, synthetic primitives whose
S and C are known intervals of the state, and synthetic measured states (no MuJoCo, no
identified data).

Each primitive's S is an interval of the base's x position (``S_COORD``, a coordinate the
executive itself never reads), its C an interval of the base's y position (``C_COORD``),
and its tracking deviation is read on one joint angle (``TUBE_COORD``), so a test puts the
state in or out of any set by moving one coordinate. The feet move with the base, so the
stepping reflex's capture point depends on the base velocity only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np
import pandas as pd
import pytest

from control.controllers.roll import RollController
from control.model import default_robot
from loco import switches
from loco.campaigns.report import certified_markdown, certified_rates
from loco.campaigns.trial import uncertified_kinds
from loco.executive import (
    DAMPING,
    DEFAULT_FALLBACKS,
    Command,
    Executive,
    ExecutiveConfig,
    FallbackPolicy,
    FallbackRule,
    LieWhenDraggedSettings,
    PlannerHost,
    Plant,
    RollSettings,
    RuleSettings,
)
from loco.planning_worker import LockstepPlanner, PlanReply, PlanRequest
from mp_ompl.errors import DuplicateNameError, OutOfRangeError, UnknownNameError
from mp_ompl.path import Step

NQ, NV = 19, 18
S_COORD, C_COORD, TUBE_COORD = 0, 1, 7
#: S of each primitive: an interval of x[S_COORD]. 0.5: Stand only; 1.5: Stand and Walk;
#: 2.5: Walk only; 3.5: none; 4.5: Land only; 6.5: Lie only.
S_ZONES = {"stand": (0.0, 2.0), "walk": (1.0, 3.0), "land": (4.0, 5.0), "lie": (6.0, 7.0)}
#: Every C: |x[C_COORD]| <= 1.
C_HALF_WIDTH = 1.0
OUT_OF_C = 2.0
DT_S = 0.001
#: Foot positions relative to the base (m): a 0.36 m × 0.26 m rectangle on the ground.
FEET_REL = np.array(
    [[0.18, -0.13, 0.02], [0.18, 0.13, 0.02], [-0.18, -0.13, 0.02], [-0.18, 0.13, 0.02]]
)
STAND_XI = (0.25, 0.0, 0.0, 0.0)
WALK_XI = (0.25, 0.2, 0.0, 0.0)


class _Interval:
    """{x : lo <= x[i] <= hi}, whatever ξ."""

    def __init__(self, i: int, lo: float, hi: float) -> None:
        self.i, self.lo, self.hi = i, lo, hi

    def contains(self, x: np.ndarray, xi: np.ndarray) -> bool:
        return self.lo <= float(x[self.i]) <= self.hi


class _Convergence(NamedTuple):
    m: float
    alpha_per_s: float
    epsilon: float


class _Args(NamedTuple):
    low: np.ndarray
    high: np.ndarray


class _Controller:
    """A controller that records its resets and returns zero torque (or fails on demand)."""

    tau_max = 33.5

    def __init__(self, name: str) -> None:
        self.name = name
        self.resets: list[float] = []
        self.fail_reset = self.fail_compute = self.nan_torque = False

    def reset(self, x, xi, t) -> None:
        if self.fail_reset:
            raise RuntimeError("reset failed")
        self.resets.append(float(t))

    def compute(self, q, v, contacts, t) -> np.ndarray:
        if self.fail_compute:
            raise RuntimeError("compute failed")
        return np.full(12, np.nan) if self.nan_torque else np.zeros(12)


class _Primitive:
    """What the executive reads from a primitive, with known sets and timing."""

    def __init__(
        self,
        name: str,
        *,
        dt_min_s: float = 0.0,
        d0: float = 0.0,
        m: float = 1.0,
        alpha_per_s: float = 0.0,
        epsilon: float = 0.1,
        dead_s: float = 0.0,
    ) -> None:
        self.name = name
        self.safe_roa = _Interval(S_COORD, *S_ZONES[name])
        self.safe_set = _Interval(C_COORD, -C_HALF_WIDTH, C_HALF_WIDTH)
        self.convergence = _Convergence(m, alpha_per_s, epsilon)
        self.deviation_weights = np.zeros(NQ + NV)
        self.deviation_weights[TUBE_COORD] = 1.0
        self.args = _Args(np.array([0.15, -0.5, -0.3, -1.0]), np.array([0.35, 0.5, 0.3, 1.0]))
        self.dt_min_s, self.d0, self.dead_s = dt_min_s, d0, dead_s

    def dt_min(self, x, xi, t0_s) -> float:
        return self.dt_min_s

    def deviation_sq(self, x, xi, t0_s) -> float:
        return self.d0**2

    def dead_time_s(self, x, xi, t0_s) -> float:
        return self.dead_s

    def setpoint_batch(self, x0, xi, t_s) -> np.ndarray:
        return np.array(x0)  # the prediction: the state the step started from

    def make_controller(self, **options) -> _Controller:
        return _Controller(self.name)


class ScriptedPlanner:
    """The planner host's interface; replies are what the test scripts, when it says."""

    lockstep = True
    pid = None
    restarts = 0

    def __init__(self) -> None:
        self.requests: list[PlanRequest] = []
        self._queue: list[PlanReply] = []
        self.fail_poll = False

    def submit(self, request: PlanRequest, tick: int) -> None:
        self.requests.append(request)

    def poll(self, tick: int) -> PlanReply | None:
        if self.fail_poll:
            raise RuntimeError("poll failed")
        return self._queue.pop(0) if self._queue else None

    def check_health(self, t_s: float) -> None:
        pass

    def events(self) -> list:
        return []

    def answer(self, request: PlanRequest, *steps: tuple, step_costs=()) -> None:
        """Reply to ``request`` with the path ``steps`` ((primitive, ξ, Δt) each) and the
        cost ``sum(step_costs)`` (NaN without them)."""
        path = tuple(Step(p, tuple(xi), 0.0, dt) for p, xi, dt in steps)
        costs = tuple(float(c) for c in step_costs)
        total = float(sum(costs)) if costs else math.nan
        self._queue.append(
            PlanReply(
                request.request_id,
                "feasible",
                "exact",
                path,
                total,
                0.0,
                request.x,
                request.t_s,
                "",
                costs,
            )
        )


@pytest.fixture(scope="module")
def robot():
    return default_robot()


class Rig:
    """An executive over synthetic primitives, fed the state ``x`` every tick."""

    def __init__(self, robot, command=("walk", WALK_XI), prims=None, **config) -> None:
        self.prims = prims or {n: _Primitive(n) for n in S_ZONES}
        prims = self.prims

        class _Executive(Executive):
            def _primitives(self, ground_z_m: float) -> dict[str, object]:
                return prims

        self.planner = ScriptedPlanner()
        self.ex = _Executive(
            Command(*command), self.planner, config=ExecutiveConfig(**config), robot=robot
        )
        self.x = np.zeros(NQ + NV)
        self.x[2] = 0.3  # base height (m): the capture point's pendulum length
        self.x[6] = 1.0  # quaternion xyzw: level
        self.k = 0  # ticks so far

    @property
    def t(self) -> float:
        """The time of the next tick (s)."""
        return self.k * DT_S

    def put(self, s=None, c=None, v=None, tilt_rad=None) -> None:
        """Move the state: S coordinate, C coordinate, base velocity (3,), trunk roll."""
        if s is not None:
            self.x[S_COORD] = s
        if c is not None:
            self.x[C_COORD] = c
        if v is not None:
            self.x[NQ : NQ + 3] = v
        if tilt_rad is not None:
            self.x[3:7] = (math.sin(tilt_rad / 2), 0.0, 0.0, math.cos(tilt_rad / 2))

    def tick(self, n: int = 1, q_override: np.ndarray | None = None) -> None:
        for _ in range(n):
            q, v = self.x[:NQ].copy(), self.x[NQ:].copy()
            feet = FEET_REL + np.array([q[0], q[1], 0.0])
            self.ex.tick(q if q_override is None else q_override, v, np.ones(4, bool), feet, self.t)
            self.k += 1

    def run_until(self, t_s: float) -> None:
        """Tick until the next tick's time reaches t_s."""
        while self.t < t_s - 1e-9:
            self.tick()

    def events(self, kind: str) -> list[dict]:
        return [e for e in self.ex.events if e["type"] == kind]

    def switches(self) -> list[dict]:
        """The switch events; each must carry a known kind and a certified flag."""
        out = self.events("switch")
        for e in out:
            assert e["kind"] in switches.SWITCH_KINDS, e
            assert isinstance(e["certified"], bool), e
        return out

    def last_request(self, trigger: str | None = None) -> PlanRequest:
        ids = {e["request_id"]: e["trigger"] for e in self.events("replan_request")}
        picks = [r for r in self.planner.requests if trigger in (None, ids[r.request_id])]
        return picks[-1]

    def start_path(self, *steps, step_costs=()) -> dict:
        """First tick (the start request), the path as its reply; the switch it made."""
        self.tick()
        self.planner.answer(self.last_request("start"), *steps, step_costs=step_costs)
        self.tick()
        return self.switches()[-1]


def _no_broken_certificate(rig: Rig) -> None:
    faults = [e for e in rig.events("fault") if e["kind"] == "uncertified_switch"]
    assert not faults, faults


# -- hand-over, stale plans, the first step ------------------------------------------------


def test_the_hand_over_waits_for_the_state_to_enter_the_next_steps_s(robot):
    rig = Rig(robot, missed_handover_s=None)
    rig.put(s=0.5)  # Stand's S only
    first = rig.start_path(("stand", STAND_XI, 0.1), ("walk", WALK_XI, 1.0))
    assert (first["primitive"], first["kind"], first["certified"]) == (
        "stand",
        "plan_first_step",
        True,
    )
    step_start = first["t_s"]
    rig.run_until(0.5)  # Δt elapsed 0.4 s ago, Walk's S never held the state
    assert [e["primitive"] for e in rig.switches()] == ["stand"]
    (waiting,) = rig.events("next_not_in_S")
    assert waiting["primitive"] == "walk" and waiting["t_s"] == pytest.approx(step_start + 0.1)
    rig.put(s=1.5)  # now in Walk's S: the hand-over is made on this very tick
    t_in = rig.t
    rig.tick()
    last = rig.switches()[-1]
    assert (last["primitive"], last["kind"], last["certified"]) == ("walk", "handover", True)
    assert last["t_s"] == pytest.approx(t_in)
    _no_broken_certificate(rig)


def test_a_hand_over_into_s_is_made_when_the_steps_dt_has_elapsed_not_before(robot):
    rig = Rig(robot)
    rig.put(s=1.5)  # in Stand's and Walk's S throughout
    first = rig.start_path(("stand", STAND_XI, 0.25), ("walk", WALK_XI, 1.0))
    rig.run_until(0.6)
    hand = rig.switches()[-1]
    assert hand["kind"] == "handover" and hand["certified"]
    assert hand["t_s"] == pytest.approx(first["t_s"] + 0.25, abs=0.5 * DT_S)


def test_a_plan_whose_first_step_does_not_hold_the_current_state_is_rejected(robot):
    rig = Rig(robot)
    rig.put(s=0.5)  # outside Walk's S
    rig.tick()
    rig.planner.answer(rig.last_request("start"), ("walk", WALK_XI, 1.0))
    rig.tick()
    assert rig.switches() == []  # nothing started: the executive stays in damping
    (rejected,) = rig.events("result_rejected")
    assert rejected["request_id"] == 1
    stale = rig.last_request("stale_result")  # asked again at once, from the current state
    assert stale.x[S_COORD] == 0.5
    rig.put(s=2.5)  # the same path from a state in Walk's S is taken
    rig.planner.answer(stale, ("walk", WALK_XI, 1.0))
    rig.tick()
    (sw,) = rig.switches()
    assert (sw["primitive"], sw["kind"], sw["certified"]) == ("walk", "plan_first_step", True)


def test_an_older_plan_does_not_replace_a_newer_one(robot):
    rig = Rig(robot, missed_handover_s=None)
    rig.put(s=1.5)
    rig.start_path(("stand", STAND_XI, 5.0), ("walk", WALK_XI, 1.0))
    rig.ex.set_command(Command("walk", (0.3, 0.2, 0.0, 0.0)), rig.t)  # request 2
    rig.ex.set_command(Command("walk", WALK_XI), rig.t)  # request 3
    r2, r3 = rig.planner.requests[1:3]
    rig.planner.answer(r3, ("walk", WALK_XI, 1.0))
    rig.planner.answer(r2, ("stand", (0.3, 0.0, 0.0, 0.0), 1.0))
    rig.tick()
    assert rig.switches()[-1]["primitive"] == "walk"
    assert [e["reason"] for e in rig.events("result_ignored")] == ["older"]


@pytest.mark.parametrize(("dt_min_s", "handover_after_s"), [(0.3, 0.3), (0.05, 0.1)])
def test_the_first_step_is_stretched_to_the_current_states_dt_min(
    robot, dt_min_s, handover_after_s
):
    prims = {n: _Primitive(n) for n in S_ZONES}
    prims["stand"] = _Primitive("stand", dt_min_s=dt_min_s)
    rig = Rig(robot, prims=prims)
    rig.put(s=1.5)
    first = rig.start_path(("stand", STAND_XI, 0.1), ("walk", WALK_XI, 1.0))
    stretched = rig.events("first_step_stretched")
    if dt_min_s > 0.1:
        assert [e["dt_s"] for e in stretched] == [dt_min_s]
    else:
        assert stretched == []
    rig.run_until(0.6)
    hand = rig.switches()[-1]
    assert hand["primitive"] == "walk"
    assert hand["t_s"] - first["t_s"] == pytest.approx(handover_after_s, abs=0.5 * DT_S)


# -- replanning triggers -------------------------------------------------------------------


def test_the_tube_trigger_fires_just_past_its_bound_and_not_before(robot):
    m, alpha, eps, d0, dead = 2.0, 5.0, 0.05, 0.2, 0.1
    prims = {n: _Primitive(n) for n in S_ZONES}
    prims["stand"] = _Primitive("stand", m=m, alpha_per_s=alpha, epsilon=eps, d0=d0, dead_s=dead)
    rig = Rig(robot, command=("stand", STAND_XI), prims=prims)
    rig.put(s=0.5)
    first = rig.start_path(("stand", STAND_XI, 5.0), ("walk", WALK_XI, 1.0))
    cfg = rig.ex.config

    def bound(tau: float) -> float:  # tube_scale (M e^{-α (τ - dead)} d0 + ε) + tube_floor
        return cfg.tube_scale * (m * math.exp(-alpha * max(tau - dead, 0.0)) * d0 + eps) + (
            cfg.tube_floor
        )

    # The deviation (on the tube coordinate) rides 1 % under the bound, then 1 % over it.
    for factor, until in ((0.99, 0.6), (1.01, 0.7)):
        while rig.t < until - 1e-9:
            rig.x[TUBE_COORD] = factor * bound(rig.t - first["t_s"])
            rig.tick()
        if factor < 1.0:
            assert [e for e in rig.events("replan_request") if e["trigger"] == "tube"] == []
    tube = [e for e in rig.events("replan_request") if e["trigger"] == "tube"]
    assert tube, "the deviation past the bound asked for a plan"
    e = tube[0]
    assert 0.6 <= e["t_s"] < 0.6 + cfg.tube_check_ticks * DT_S + 1e-9  # the first check
    assert e["bound"] == pytest.approx(bound(e["t_s"] - first["t_s"]), rel=1e-9)
    assert e["deviation"] == pytest.approx(1.01 * e["bound"], rel=1e-9)


def test_leaving_c_counts_only_after_the_debounce(robot):
    rig = Rig(robot, command=("stand", STAND_XI))
    rig.put(s=0.5)
    rig.start_path(("stand", STAND_XI, 5.0), ("walk", WALK_XI, 1.0))
    debounce_ticks = round(rig.ex.config.c_debounce_s / DT_S)
    rig.put(c=OUT_OF_C)
    rig.tick(debounce_ticks - 1)  # one tick short: a touchdown's flicker
    rig.put(c=0.0)
    rig.tick(5)
    assert rig.events("left_C") == [] and rig.ex.path is not None
    rig.put(c=OUT_OF_C)
    t_out = rig.t
    rig.tick(debounce_ticks)
    (left,) = rig.events("left_C")
    assert left["t_s"] == pytest.approx(t_out + (debounce_ticks - 1) * DT_S)
    assert any(e["reason"] == "left_C" for e in rig.events("path_dropped"))
    assert rig.last_request("left_C").t_s == left["t_s"]


def test_a_periodic_plan_replaces_the_current_path_only_if_cheaper_by_switch_gain(robot):
    rig = Rig(robot)  # Walk commanded, Stand running: periodic requests every second
    rig.put(s=1.5)
    rig.start_path(("stand", STAND_XI, 10.0), ("walk", WALK_XI, 1.0), step_costs=(10.0, 10.0))
    gain = rig.ex.config.switch_gain
    remaining = 20.0
    rig.run_until(1.1)
    periodic = rig.last_request("periodic")
    # not cheaper than (1 - gain) × what remains: kept
    dearer = (1.0 - gain) * remaining + 0.5
    rig.planner.answer(periodic, ("walk", WALK_XI, 1.0), step_costs=(dearer,))
    rig.tick()
    assert [e["reason"] for e in rig.events("result_ignored")] == ["not cheaper"]
    assert rig.ex.active == "stand"
    rig.run_until(2.1)
    periodic = rig.last_request("periodic")
    cheaper = (1.0 - gain) * remaining - 0.5
    rig.planner.answer(periodic, ("walk", WALK_XI, 1.0), step_costs=(cheaper,))
    rig.tick()
    assert rig.ex.active == "walk" and rig.switches()[-1]["kind"] == "plan_first_step"


def test_a_plan_asked_for_because_the_path_failed_replaces_it_even_if_dearer(robot):
    rig = Rig(robot)
    rig.put(s=1.5)
    rig.start_path(("stand", STAND_XI, 10.0), ("walk", WALK_XI, 1.0), step_costs=(10.0, 10.0))
    rig.ex.set_command(Command("walk", WALK_XI), rig.t)  # a command: not periodic
    rig.planner.answer(rig.last_request("command"), ("walk", WALK_XI, 1.0), step_costs=(50.0,))
    rig.tick()
    assert rig.ex.active == "walk" and rig.events("result_ignored") == []


# -- missed and forced hand-overs ----------------------------------------------------------


def _landed_rig(robot, v=(0.0, 0.0, 0.0), c=0.0) -> tuple[Rig, float]:
    rig = Rig(robot)
    rig.put(s=4.5, v=v, c=0.0)  # Land's S only: Walk's never holds
    first = rig.start_path(("land", (), 0.1), ("walk", WALK_XI, 1.0))
    assert first["primitive"] == "land"
    rig.put(c=c)
    return rig, first["t_s"] + 0.1  # when the hand-over is due


def test_a_hand_over_missed_is_barred_then_forced_at_rest_on_time(robot):
    rig, due = _landed_rig(robot)
    cfg = rig.ex.config
    rig.run_until(due + cfg.missed_handover_s + cfg.forced_handover_s + 0.2)
    (missed,) = rig.events("missed_handover")
    assert missed["t_s"] == pytest.approx(due + cfg.missed_handover_s, abs=1.5 * DT_S)
    barred = rig.last_request("missed_handover")
    assert barred.exclude_first == ("land",) and barred.t_s == missed["t_s"]
    (forced,) = rig.events("forced_handover")
    assert forced["t_s"] == pytest.approx(
        due + cfg.missed_handover_s + cfg.forced_handover_s, abs=1.5 * DT_S
    )
    sw = rig.switches()[-1]
    assert (sw["primitive"], sw["kind"], sw["certified"]) == ("walk", "forced_handover", False)
    assert sw["t_s"] == forced["t_s"]


@pytest.mark.parametrize(
    ("v", "c"), [((0.1, 0.0, 0.0), 0.0), ((0.0, 0.0, 0.0), OUT_OF_C)], ids=["moving", "out-of-C"]
)
def test_no_forced_hand_over_while_moving_or_outside_the_next_steps_c(robot, v, c):
    rig, due = _landed_rig(robot, v=v, c=c if c == 0.0 else 0.0)
    if c:
        # outside C only of the next step, not of Land (which would drop the path)
        rig.prims["walk"].safe_set = _Interval(C_COORD, 5.0, 6.0)
    cfg = rig.ex.config
    rig.run_until(due + cfg.missed_handover_s + cfg.forced_handover_s + 0.5)
    assert len(rig.events("missed_handover")) == 1
    assert rig.events("forced_handover") == [] and rig.ex.active == "land"


# -- every switch classified -----------------------------------------------------------------


def _standing_rig(robot, s=0.5, **config) -> Rig:
    rig = Rig(robot, command=("stand", STAND_XI), **config)
    rig.put(s=s)
    rig.start_path(("stand", STAND_XI, 10.0))
    return rig


@pytest.mark.parametrize(("s", "certified"), [(0.5, False), (1.5, True)])
def test_the_step_reflex_and_its_return_are_classified_by_s(robot, s, certified):
    rig = _standing_rig(robot, s=s)
    # sideways at 1.5 m/s: capture point 0.26 m out, past the feet's 0.13 m
    rig.put(v=(0.0, 1.5, 0.0))
    rig.tick(5)
    rig.put(v=(0.0, 0.0, 0.0))
    reflex = rig.switches()[-1]
    assert (reflex["primitive"], reflex["kind"], reflex["certified"]) == (
        "walk",
        "step_reflex",
        certified,
    )
    rig.put(s=2.5)  # Walk's S only: no return while the command's S does not hold
    rig.run_until(reflex["t_s"] + 0.6)
    assert rig.switches()[-1] is reflex and rig.ex.active == "walk"
    rig.put(s=0.5)  # the command's S holds: back to it
    t_in = rig.t
    rig.run_until(t_in + 0.1)
    back = rig.switches()[-1]
    assert back["t_s"] == pytest.approx(t_in, abs=5.5 * DT_S)  # the reflex's 5-tick check
    assert (back["primitive"], back["kind"], back["certified"]) == (
        "stand",
        "step_reflex_return",
        True,
    )
    _no_broken_certificate(rig)


@pytest.mark.parametrize(
    ("s", "kind", "certified"),
    [(0.5, "land_outside_s", False), (4.5, "land_in_s", True)],
)
def test_land_after_leaving_c_is_classified_by_lands_s(robot, s, kind, certified):
    rig = _standing_rig(robot)
    rig.put(s=s, c=OUT_OF_C)
    rig.tick(40)  # past the debounce: the path is dropped, the fallback runs
    sw = rig.switches()[-1]
    assert (sw["primitive"], sw["kind"], sw["certified"]) == ("land", kind, certified)
    assert rig.ex.path is None


def test_a_tilted_robot_outside_c_and_every_s_is_damped(robot):
    rig = _standing_rig(robot)
    rig.put(c=OUT_OF_C, tilt_rad=math.radians(30.0))  # past Land's fallback tilt (20°)
    rig.tick(40)
    sw = rig.switches()[-1]
    assert (sw["primitive"], sw["kind"], sw["certified"]) == (DAMPING, "damping", False)


@pytest.mark.parametrize(("s", "certified"), [(0.5, False), (6.5, True)])
def test_a_dragged_robot_is_laid_down_with_lie_classified_by_lies_s(robot, s, certified):
    rig = _standing_rig(robot, step_reflex_m=None)
    rig.put(s=s, c=OUT_OF_C, v=(1.5, 0.0, 0.0))  # 1.5 m/s and not slowing: dragged
    rig.tick(300)
    kinds = [(e["primitive"], e["kind"], e["certified"]) for e in rig.switches()[1:]]
    assert kinds == [("land", "land_outside_s", False), ("lie", "lie_dragged", certified)]


def test_a_robot_at_rest_on_its_side_rolls_uncertified(robot):
    rig = Rig(robot)
    rig.put(s=0.5, tilt_rad=math.radians(90.0))
    rig.tick(3)
    (sw,) = rig.switches()
    assert (sw["primitive"], sw["kind"], sw["certified"]) == (RollController.name, "roll", False)


def test_faults_send_damping_classified_by_their_cause(robot):
    rig = _standing_rig(robot)
    rig.tick(1, q_override=np.full(NQ, np.nan))
    assert rig.switches()[-1]["kind"] == "state_fault"
    rig = _standing_rig(robot)
    rig.ex.controllers["stand"].fail_compute = True
    rig.tick()
    assert rig.switches()[-1]["kind"] == "controller_fault"
    rig = _standing_rig(robot)
    rig.ex.controllers["stand"].nan_torque = True
    rig.tick()
    assert rig.switches()[-1]["kind"] == "controller_fault"
    rig = _standing_rig(robot)
    rig.planner.fail_poll = True
    rig.tick()
    assert rig.switches()[-1]["kind"] == "executive_fault"
    # a reset that fails: the switch is not made, damping is
    rig = Rig(robot, command=("stand", STAND_XI))
    rig.put(s=0.5)
    rig.tick()
    rig.ex.controllers["stand"].fail_reset = True
    rig.planner.answer(rig.last_request("start"), ("stand", STAND_XI, 1.0))
    rig.ex.active = "walk"  # running something, so damping is a switch
    rig.tick()
    sw = rig.switches()[-1]
    assert (sw["primitive"], sw["kind"], sw["certified"]) == (DAMPING, "controller_fault", False)


def test_uncertified_moves_are_listed_and_counted_from_the_events(robot):
    rig = _standing_rig(robot)
    rig.put(c=OUT_OF_C)
    rig.tick(40)  # Land outside S
    rig.put(tilt_rad=math.radians(90.0))
    rig.tick(5)  # at rest on its side: Roll
    moves = switches.uncertified_moves(rig.ex.events)
    assert [(m["kind"], m["primitive"]) for m in moves] == [
        ("land_outside_s", "land"),
        ("roll", RollController.name),
    ]
    assert set(moves[0]) == {"t_s", "kind", "primitive"}
    assert uncertified_kinds(moves) == "land_outside_s,roll"
    assert uncertified_kinds([]) == ""


def test_a_baselines_switches_are_classified_from_the_log():
    prims = {n: _Primitive(n) for n in S_ZONES}
    t = np.arange(5) * DT_S
    q = np.zeros((5, NQ))
    q[:, S_COORD] = [0.5, 0.5, 2.5, 2.5, 2.5]
    v = np.zeros((5, NV))
    events = [
        {"t_s": 0.0, "type": "switch", "primitive": "stand", "args": list(STAND_XI)},
        {"t_s": 0.002, "type": "switch", "primitive": "stand", "args": list(STAND_XI)},
        {"t_s": 0.003, "type": "switch", "primitive": "walk", "args": list(WALK_XI)},
        {"t_s": 0.004, "type": "switch", "primitive": "roll", "args": [], "certified": True},
    ]
    switches.classify_logged_switches(events, t, q, v, np.zeros(5), lambda z: prims)
    assert [e["certified"] for e in events] == [True, False, True, True]  # the last: kept
    assert [e["kind"] for e in events[:3]] == ["baseline"] * 3


# -- the report's certified rate ---------------------------------------------------------------


def test_the_certified_success_rate_counts_successes_with_no_uncertified_move():
    rows = []
    for j in range(10):  # new table: 8 successes, 3 of them with uncertified moves
        rows.append(
            {
                "campaign": "ledge",
                "method": "mpg",
                "planner": "mpg",
                "speed_mps": 0.5,
                "success": j < 8,
                "error": None,
                "uncertified_moves": 1 if j < 3 else 0,
                "uncertified_kinds": "step_reflex" if j < 3 else "",
            }
        )
    for j in range(10):  # old table, without the columns
        rows.append(
            {
                "campaign": "ledge",
                "method": "fsm",
                "planner": "mpg",
                "speed_mps": 0.5,
                "success": j < 4,
                "error": None,
            }
        )
    table = pd.DataFrame(rows)
    cells = certified_rates(table, "ledge", "cell").set_index("variant")
    mpg, fsm = cells.loc["mpg/mpg"], cells.loc["fsm"]
    assert (mpg["successes"], mpg["certified_successes"]) == (8, 5)
    # Wilson 95 %: 5/10 -> [0.2366, 0.7634]
    assert (round(mpg["certified_lower95"], 4), round(mpg["certified_upper95"], 4)) == (
        0.2366,
        0.7634,
    )
    assert mpg["uncertified_kinds"] == "step_reflex"
    assert not fsm["certified_known"] and math.isnan(fsm["certified_rate"])
    md = "\n".join(certified_markdown(table, "ledge"))
    assert "| fsm | 10 | 0.400 [0.168, 0.687] | unknown" in md
    assert (
        "| mpg/mpg | 10 | 0.800 [0.490, 0.943] | 0.500 [0.237, 0.763] | 5/8 | step_reflex |" in md
    )


# -- the fallback policy as data ------------------------------------------------------------

#: Each default rule: (its switch kinds, certified).
RULE_KINDS = {
    "step_reflex": (("step_reflex", "step_reflex_return"), False),
    "roll": (("roll",), False),
    "lie_dragged": (("lie_dragged",), False),
    "keep_in_c": ((), True),
    "keep_land": ((), True),
    "land_in_s": (("land_in_s",), True),
    "land_outside_s": (("land_outside_s",), False),
    "damping": (("damping",), False),
}


def test_each_rule_reports_its_switch_kinds_and_whether_it_is_certified():
    assert DEFAULT_FALLBACKS.names == tuple(RULE_KINDS)
    for rule in DEFAULT_FALLBACKS.rules:
        kinds, certified = RULE_KINDS[rule.name]
        assert tuple(k.name for k in rule.kinds) == kinds, rule.name
        assert rule.certified is certified, rule.name
        assert rule.kind is (rule.kinds[0] if kinds else None)
        for k in rule.kinds:  # the kinds the switch events carry
            assert switches.SWITCH_KINDS[k.name] is k


def test_the_config_fields_build_the_policy_and_a_policy_replaces_them():
    assert ExecutiveConfig().fallback_policy() == DEFAULT_FALLBACKS
    assert "step_reflex" not in ExecutiveConfig(step_reflex_m=None).fallback_policy()
    no_roll = ExecutiveConfig(fallback_roll_tilt_rad=None).fallback_policy()
    assert no_roll.names == DEFAULT_FALLBACKS.without("roll").names
    no_tilt = ExecutiveConfig(fallback_land_tilt_rad=None).fallback_policy()
    assert no_tilt.names == DEFAULT_FALLBACKS.without("lie_dragged", "land_outside_s").names
    cfg = ExecutiveConfig(
        step_reflex_m=0.05,
        fallback_land_tilt_rad=0.3,
        fallback_lie_speed_mps=2.0,
        fallback_lie_after_s=0.4,
        fallback_roll_tilt_rad=1.2,
    )
    policy = cfg.fallback_policy()
    assert policy["step_reflex"].margin_m == 0.05
    assert policy["roll"].tilt_rad == 1.2
    assert (policy["lie_dragged"].speed_mps, policy["lie_dragged"].after_s) == (2.0, 0.4)
    assert policy["lie_dragged"].upright_tilt_rad == 0.3
    assert policy["land_outside_s"].max_tilt_rad == 0.3
    custom = DEFAULT_FALLBACKS.without("roll")
    assert ExecutiveConfig(fallbacks=custom).fallback_policy() is custom
    with pytest.raises(OutOfRangeError, match=r"^step_reflex_m=0\.05 not in its default 0\.03"):
        ExecutiveConfig(fallbacks=custom, step_reflex_m=0.05)


def test_a_policy_is_checked_where_it_is_built():
    with pytest.raises(DuplicateNameError, match="roll"):
        FallbackPolicy((RollSettings(), RollSettings()))
    with pytest.raises(UnknownNameError, match="'jump'"):
        DEFAULT_FALLBACKS.without("jump")
    with pytest.raises(OutOfRangeError, match="missing: damping"):
        DEFAULT_FALLBACKS.reordered(DEFAULT_FALLBACKS.names[:-1])
    with pytest.raises(OutOfRangeError, match=r"^tilt_rad=0\.0 not in \(0, pi\] rad$"):
        RollSettings(tilt_rad=0.0)
    with pytest.raises(OutOfRangeError, match=r"^speed_mps=-1\.0 not in \(0, inf\) m/s$"):
        LieWhenDraggedSettings(speed_mps=-1.0)
    with pytest.raises(OutOfRangeError, match=r"^rules\[0\]"):
        FallbackPolicy(("roll",))
    changed = DEFAULT_FALLBACKS.with_settings("roll", tilt_rad=1.0)
    assert changed.names == DEFAULT_FALLBACKS.names and changed["roll"].tilt_rad == 1.0


def _pushed_sideways(rig: Rig) -> None:
    rig.put(v=(0.0, 1.5, 0.0))  # capture point 0.26 m out, past the feet's 0.13 m
    rig.tick(50)


def _on_its_side_at_rest(rig: Rig) -> None:
    rig.put(tilt_rad=math.radians(90.0))
    rig.tick(50)


def _dragged(rig: Rig) -> None:
    rig.put(c=OUT_OF_C, v=(1.5, 0.0, 0.0))  # 1.5 m/s and not slowing
    rig.tick(300)


def _out_of_c(rig: Rig) -> None:
    rig.put(c=OUT_OF_C)
    rig.tick(40)


def _out_of_c_tilted(rig: Rig) -> None:
    rig.put(c=OUT_OF_C, tilt_rad=math.radians(30.0))  # past Land's fallback tilt (20°)
    rig.tick(40)


def _switch_kinds(rig: Rig) -> list[str]:
    return [e["kind"] for e in rig.switches()]


@pytest.mark.parametrize(
    ("rule", "scenario", "base", "with_rule", "without_rule"),
    [
        ("step_reflex", _pushed_sideways, (), ["step_reflex"], []),
        ("roll", _on_its_side_at_rest, (), ["roll"], []),
        (
            "lie_dragged",
            _dragged,
            ("step_reflex",),
            ["land_outside_s", "lie_dragged"],
            ["land_outside_s"],
        ),
        ("land_outside_s", _out_of_c, (), ["land_outside_s"], ["damping"]),
        ("damping", _out_of_c_tilted, (), ["damping"], []),
    ],
)
def test_a_rule_dropped_from_the_policy_is_not_used(
    robot, rule, scenario, base, with_rule, without_rule
):
    """A standing robot (Stand's path) in a scenario where the rule fires; without the
    rule, the next rule in the order acts (or nothing does)."""
    policy = DEFAULT_FALLBACKS.without(*base)
    for fallbacks, expected in ((policy, with_rule), (policy.without(rule), without_rule)):
        rig = _standing_rig(robot, fallbacks=fallbacks)
        scenario(rig)
        assert _switch_kinds(rig) == ["plan_first_step", *expected], fallbacks.names
    assert rule in policy and rule not in policy.without(rule)


def _land_in_c_dragged(robot, order: tuple[str, ...]) -> Rig:
    """Land running inside its C with no path (it caught a robot that left Stand's C),
    then dragged at 1.5 m/s."""
    rig = _standing_rig(robot, fallbacks=DEFAULT_FALLBACKS.without("step_reflex").reordered(order))
    _out_of_c(rig)
    assert rig.ex.active == "land" and rig.ex.path is None
    rig.put(c=0.0, v=(1.5, 0.0, 0.0))
    rig.tick(300)
    return rig


def test_a_reordered_policy_changes_which_rule_fires(robot):
    names = DEFAULT_FALLBACKS.without("step_reflex").names
    assert names.index("lie_dragged") < names.index("keep_in_c")
    rig = _land_in_c_dragged(robot, names)  # the drag rule first: Lie, even inside C
    assert _switch_kinds(rig) == ["plan_first_step", "land_outside_s", "lie_dragged"]
    in_c_first = [n for n in names if n != "keep_in_c"]
    in_c_first.insert(in_c_first.index("lie_dragged"), "keep_in_c")
    rig = _land_in_c_dragged(robot, in_c_first)  # keeping C first: Land stays
    assert _switch_kinds(rig) == ["plan_first_step", "land_outside_s"]
    assert rig.ex.active == "land"
    # damping before Land outside S: an upright robot outside C and S is damped
    damping_first = [n for n in DEFAULT_FALLBACKS.names if n != "damping"]
    damping_first.insert(damping_first.index("land_outside_s"), "damping")
    rig = _standing_rig(robot, fallbacks=DEFAULT_FALLBACKS.reordered(damping_first))
    _out_of_c(rig)
    assert _switch_kinds(rig) == ["plan_first_step", "damping"]


#: A user's kind: Stand started because its S holds (tested before the switch).
STAND_IN_S = switches.SwitchKind("stand_in_s", True, "Stand, its S holding the state")


class _StandInSRule(FallbackRule):
    def decide(self, x, t, prims) -> bool:
        ex = self._ex
        if ex.active == "stand" or not prims["stand"].safe_roa.contains(x, np.asarray(STAND_XI)):
            return False
        ex.switch("stand", STAND_XI, x, t, "fallback: no path, Stand's S holds", STAND_IN_S)
        return True


@dataclass(frozen=True)
class _StandInS(RuleSettings):
    name: ClassVar[str] = "stand_in_s"
    kinds: ClassVar[tuple[switches.SwitchKind, ...]] = (STAND_IN_S,)
    rule_class: ClassVar[type[FallbackRule]] = _StandInSRule


def test_an_added_rule_acts_in_its_place(robot):
    def walking_out_of_c(policy) -> list[dict]:
        rig = Rig(robot, fallbacks=policy)
        rig.put(s=2.5)  # Walk's S only: the added rule does not start Stand before the path
        rig.start_path(("walk", WALK_XI, 10.0))
        rig.put(s=0.5, c=OUT_OF_C)  # Stand's S only, outside Walk's C
        rig.tick(31)  # the debounce: Walk's C left on the last tick
        return rig.events("switch")

    added = DEFAULT_FALLBACKS.inserted(_StandInS(), before="land_outside_s")
    assert added.names.index("stand_in_s") == DEFAULT_FALLBACKS.names.index("land_outside_s")
    assert _StandInS().certified
    sw = walking_out_of_c(added)[-1]
    assert (sw["primitive"], sw["kind"], sw["certified"]) == ("stand", "stand_in_s", True)
    sw = walking_out_of_c(DEFAULT_FALLBACKS.inserted(_StandInS()))[-1]  # last: too late
    assert (sw["primitive"], sw["kind"]) == ("land", "land_outside_s")


# -- the protocols ------------------------------------------------------------------------------


def test_the_planner_hosts_and_the_simulator_meet_the_executives_protocols(robot):
    from sim import QuadrupedSim

    assert isinstance(ScriptedPlanner(), PlannerHost)
    assert isinstance(LockstepPlanner(0.0), PlannerHost)
    assert not isinstance(object(), PlannerHost)
    sim = QuadrupedSim("flat", 0)
    assert isinstance(sim, Plant)
    rig = Rig(robot)
    rig.ex.tick_plant(sim)  # the first tick sends the start request from the plant's state
    (request,) = rig.planner.requests
    assert np.array_equal(request.x, np.concatenate([sim.q, sim.v]))
    assert request.t_s == sim.time_s
