"""The executive's settings in one place: :class:`ExecutiveConfig`, the aggregate from which
the parts' settings are built (:meth:`ExecutiveConfig.follower_settings`,
:meth:`~ExecutiveConfig.trigger_settings`, :meth:`~ExecutiveConfig.fallback_policy`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from loco.executive.fallbacks import (
    DampingSettings,
    FallbackPolicy,
    KeepInCSettings,
    KeepLandSettings,
    LandInSSettings,
    LandOutsideSSettings,
    LieWhenDraggedSettings,
    RollSettings,
    RuleSettings,
    StepReflexSettings,
)
from loco.executive.follower import FollowerSettings
from loco.executive.triggers import TriggerSettings
from mp_ompl.errors import OutOfRangeError, UnknownNameError

#: The fields that build the fallback policy when ``fallbacks`` is not given.
FALLBACK_FIELDS = (
    "step_reflex_m",
    "fallback_land_tilt_rad",
    "fallback_lie_speed_mps",
    "fallback_lie_after_s",
    "fallback_roll_tilt_rad",
)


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
            (:class:`~loco.executive.fallbacks.StepReflexSettings`.)
        fallback_land_tilt_rad: with no path, outside C and outside Land's S, a running
            primitive hands over to Land (uncertified) while the tilt is below this (rad),
            else to joint damping; None: always damping. (Land rolls a robot resting
            tilted on the ground over, so it is not offered beyond a small tilt.) Also
            the tilt below which a robot counts as dragged.
            (:class:`~loco.executive.fallbacks.LandOutsideSSettings`.)
        fallback_lie_speed_mps, fallback_lie_after_s: with no path, an upright robot (tilt
            below ``fallback_land_tilt_rad``) outside Land's S whose planar base speed
            stays above this (m/s) for ``fallback_lie_after_s`` (s) without slowing is
            being dragged: it lies down (uncertified), whatever runs, even inside that
            primitive's C; Lie entered so is kept until the speed has stayed at or below
            this for ``fallback_lie_after_s``. None (or ``fallback_land_tilt_rad`` None):
            never. (:class:`~loco.executive.fallbacks.LieWhenDraggedSettings`.)
        fallback_roll_tilt_rad: a robot tilted at least this much (rad) and at rest drops
            its path, if any, and rolls onto its belly with Roll (uncertified: no S is
            identified for it). None: never (the robot stays in damping).
            (:class:`~loco.executive.fallbacks.RollSettings`.)
        missed_handover_s: a hand-over due this long (s) with the state still outside the
            next step's S is missed: the replans from then on, until the active primitive
            changes, bar it from the path's first step. Planned again from where it left
            the robot, it gets the same path from the same prediction (on the stones, Land
            can settle the robot tilted on a stone, predict it level and hand it to Walk,
            whose S stops at a smaller tilt, for the rest of the trial). None: never bar.
        forced_handover_s: a missed hand-over that no replan has replaced this long (s)
            after it was found missed, with the robot at rest and in the next step's C, is
            made anyway: the next step starts outside its S (uncertified, logged
            ``forced_handover``). On the stones Land settles the robot tilted on a stone
            past every identified S. None: never.
        fallbacks: the fallback policy as data (:class:`~loco.executive.fallbacks.FallbackPolicy`:
            ordered rules, each with its settings); None: built from the fields above
            (:meth:`fallback_policy`), which must then keep their defaults.

    Raises:
        OutOfRangeError, UnknownNameError: a field out of range (named in the message).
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
    fallbacks: FallbackPolicy | None = None

    def __post_init__(self) -> None:
        from mp_ompl.ompl import PLANNERS

        if self.planner not in PLANNERS:
            raise UnknownNameError("planner", self.planner, PLANNERS)
        for name in ("dt_s", "replan_period_s", "no_path_retry_s", "plan_time_limit_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise OutOfRangeError(name, value, "(0, inf) s")
        for name in (
            "min_replan_interval_s",
            "c_debounce_s",
            "tube_floor",
            "damping_nms",
        ):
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
        if self.fallbacks is not None:
            if not isinstance(self.fallbacks, FallbackPolicy):
                raise OutOfRangeError("fallbacks", self.fallbacks, "a FallbackPolicy or None")
            defaults = {f.name: f.default for f in fields(self)}
            for name in FALLBACK_FIELDS:
                if getattr(self, name) != defaults[name]:
                    raise OutOfRangeError(
                        name,
                        getattr(self, name),
                        f"its default {defaults[name]!r} when fallbacks is given (set the "
                        "rule's settings in the policy)",
                    )

    def follower_settings(self) -> FollowerSettings:
        """The path follower's settings."""
        return FollowerSettings(
            dt_s=self.dt_s,
            tube_check_ticks=self.tube_check_ticks,
            tube_scale=self.tube_scale,
            tube_floor=self.tube_floor,
            switch_gain=self.switch_gain,
            missed_handover_s=self.missed_handover_s,
            forced_handover_s=self.forced_handover_s,
        )

    def trigger_settings(self) -> TriggerSettings:
        """The replanning triggers' settings."""
        return TriggerSettings(
            dt_s=self.dt_s,
            replan_period_s=self.replan_period_s,
            min_replan_interval_s=self.min_replan_interval_s,
            no_path_retry_s=self.no_path_retry_s,
            c_debounce_s=self.c_debounce_s,
            plan_time_limit_s=self.plan_time_limit_s,
            refine=self.refine,
            planner=self.planner,
        )

    def fallback_policy(self) -> FallbackPolicy:
        """``fallbacks`` if given, else the policy the fallback fields describe: the step
        reflex, Roll, Lie when dragged, keep in C, keep Land, Land in S, Land outside S,
        damping, each only where its field is not None."""
        if self.fallbacks is not None:
            return self.fallbacks
        rules: list[RuleSettings] = []
        if self.step_reflex_m is not None:
            rules.append(StepReflexSettings(margin_m=self.step_reflex_m))
        if self.fallback_roll_tilt_rad is not None:
            rules.append(RollSettings(tilt_rad=self.fallback_roll_tilt_rad))
        if self.fallback_lie_speed_mps is not None and self.fallback_land_tilt_rad is not None:
            rules.append(
                LieWhenDraggedSettings(
                    speed_mps=self.fallback_lie_speed_mps,
                    after_s=self.fallback_lie_after_s,
                    upright_tilt_rad=self.fallback_land_tilt_rad,
                )
            )
        rules += [KeepInCSettings(), KeepLandSettings(), LandInSSettings()]
        if self.fallback_land_tilt_rad is not None:
            rules.append(LandOutsideSSettings(max_tilt_rad=self.fallback_land_tilt_rad))
        rules.append(DampingSettings())
        return FallbackPolicy(tuple(rules))
