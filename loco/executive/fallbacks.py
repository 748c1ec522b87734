"""The fallback policy: what the executive does beyond the planned path, as ordered rules.

A :class:`FallbackPolicy` is data: an ordered tuple of rule settings (frozen dataclasses,
one class per rule). Each rule class names its switch kinds (:mod:`loco.switches`), and so
whether it is certified (every switch it makes starts a primitive inside its S). A user
drops, reorders, replaces or adds rules (:meth:`FallbackPolicy.without`,
:meth:`~FallbackPolicy.reordered`, :meth:`~FallbackPolicy.replaced`,
:meth:`~FallbackPolicy.inserted`) and passes the policy as
``ExecutiveConfig(fallbacks=...)``. Each executive builds its own rules from the settings
(:meth:`FallbackPolicy.build`): rules keep state (a drag's start, a reflex in progress),
the settings do not.

A rule may act in three places of the tick, in the policy's order within each:

1. :meth:`FallbackRule.reflex`, every tick before the path is followed, with or without a
   path (the step reflex: it drops the path);
2. :meth:`FallbackRule.drops_path`, after the path is followed: a reason to drop it
   (Roll: a robot at rest on its back, which no S holds);
3. :meth:`FallbackRule.decide`, with no path: the first rule that decides (switches, or
   keeps the running primitive) ends the chain; later rules are not asked this tick.

The default (:data:`DEFAULT_FALLBACKS`, what ``ExecutiveConfig()`` builds) with no path:
Roll a robot at rest on its back or side; lay an upright robot being dragged down with Lie
(and keep it down while the drag lasts); keep the running primitive while the state is
in its C; keep Land; Land if its S holds; Land outside its S for an upright robot; else
joint damping. Before all that, while Stand runs, the step reflex.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from loco import step_reflex, switches
from loco.executive.common import DAMPING, ROLL, slower_than
from loco.executive.protocols import ExecutiveHost
from loco.switches import SwitchKind
from mp_ompl.errors import DuplicateNameError, OutOfRangeError, UnknownNameError

#: A robot past Roll's tilt rolls over only once slower than these (m/s, rad/s): Roll's
#: profile starts at rest, and a robot still tumbling lands elsewhere.
ROLL_SETTLED_SPEED_MPS = 0.3
ROLL_SETTLED_OMEGA_RADPS = 1.0
#: The stepping reflex is checked every this many ticks.
REFLEX_CHECK_TICKS = 5
_NO_ARGS = np.zeros(0)


def _check(name: str, value: object, ok, allowed: str) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and ok(value)):
        raise OutOfRangeError(name, value, allowed)


# -- the rules' interface ----------------------------------------------------------------


class FallbackRule:
    """A rule at run time, for one executive (its state lives here; the settings say how
    it acts). Subclasses override the hooks they use; the others do nothing.

    Args:
        settings: the rule's settings.
        host: the executive the rule acts on.
    """

    def __init__(self, settings: RuleSettings, host: ExecutiveHost) -> None:
        self.settings = settings
        self._ex = host
        self._nq = host.robot.nq

    def reflex(self, x: np.ndarray, foot_pos_world: np.ndarray, t: float, prims) -> None:
        """Every tick before the path is followed, path or not (x: (nx,), foot_pos_world
        (4, 3) m, prims: the primitives over the ground estimate, by name)."""

    def drops_path(self, x: np.ndarray, t: float) -> str | None:
        """With a path, after it was followed: the reason to drop it, or None."""
        return None

    def decide(self, x: np.ndarray, t: float, prims) -> bool:
        """With no path: whether this rule decided this tick (switched, or keeps the
        running primitive); True ends the chain."""
        return False

    def on_path(self) -> None:
        """A tick ended with a path: the no-path chain was not asked."""

    def on_switch(self) -> None:
        """A primitive (not damping) was started, by any part."""


@dataclass(frozen=True)
class RuleSettings:
    """A rule's settings; a subclass per rule sets the class attributes.

    Class attributes:
        name: the rule's name in a policy (unique there).
        kinds: the switch kinds the rule makes (empty: it only keeps the running
            primitive).
        rule_class: the :class:`FallbackRule` subclass :meth:`build` makes.
    """

    name: ClassVar[str]
    kinds: ClassVar[tuple[SwitchKind, ...]]
    rule_class: ClassVar[type[FallbackRule]]

    @property
    def kind(self) -> SwitchKind | None:
        """The rule's switch kind (its first, for a rule with two), None for a rule that
        makes no switch."""
        return self.kinds[0] if self.kinds else None

    @property
    def certified(self) -> bool:
        """Whether every switch the rule makes is certified (its kinds require S); true of
        a rule that makes none."""
        return all(k.requires_s for k in self.kinds)

    def build(self, host: ExecutiveHost) -> FallbackRule:
        """The rule for one executive."""
        return self.rule_class(self, host)


# -- the rules -----------------------------------------------------------------------------


class StepReflexRule(FallbackRule):
    """Stand → Walk(h, 0, 0, 0) when the capture point leaves the feet; back to the
    command once Walk has stepped for ``min_step_s``, the capture point is inside and the
    command's S holds (see :mod:`loco.step_reflex`)."""

    settings: StepReflexSettings

    def __init__(self, settings: StepReflexSettings, host: ExecutiveHost) -> None:
        super().__init__(settings, host)
        self._reflex = False  # Walk in place was started by this reflex

    def on_switch(self) -> None:
        self._reflex = False

    def reflex(self, x: np.ndarray, foot_pos_world: np.ndarray, t: float, prims) -> None:
        ex, s = self._ex, self.settings
        if ex.tick_count % s.check_ticks:
            return
        nq = self._nq
        q, v = x[:nq], x[nq:]
        if ex.active == "stand" and step_reflex.tilt_rad(q) < s.max_tilt_rad:
            margin = step_reflex.capture_point_margin_m(q, v, foot_pos_world, ex.ground.z_m)
            if margin >= -s.margin_m:
                return
            ex.log(t, "step_reflex", margin_m=margin)
            ex.drop_path(t, "step_reflex")
            # The commanded height if the command has one (Stand's and Walk's ξ[0]), else
            # the middle of Walk's range.
            walk = prims["walk"].args
            lo, hi = walk.low[0], walk.high[0]
            h = ex.command.args[0] if ex.command.primitive in ("stand", "walk") else None
            h = float(np.clip(h, lo, hi)) if h is not None else 0.5 * (lo + hi)
            reason = f"step reflex: capture point {-margin:.3f} m outside the feet"
            ex.switch("walk", (h, 0.0, 0.0, 0.0), x, t, reason, switches.STEP_REFLEX)
            self._reflex = True
            ex.request_plan(t, "step_reflex", urgent=True)
        elif self._reflex and ex.active == "walk" and ex.path is None:
            if t - ex.active_since_s < s.min_step_s:
                return
            margin = step_reflex.capture_point_margin_m(q, v, foot_pos_world, ex.ground.z_m)
            cmd = ex.command
            if margin > 0.0 and prims[cmd.primitive].safe_roa.contains(x, np.asarray(cmd.args)):
                reason = "step reflex done: command's S holds"
                ex.switch(cmd.primitive, cmd.args, x, t, reason, switches.STEP_REFLEX_RETURN)


@dataclass(frozen=True)
class StepReflexSettings(RuleSettings):
    """The stepping reflex (uncertified: Walk starts outside its S; its return to the
    command is certified).

    Attributes:
        margin_m: a capture point this far outside the feet (m) switches Stand to Walk.
        check_ticks: checked every this many ticks.
        min_step_s: Walk steps at least this long before handing back (s).
        max_tilt_rad: only below this trunk tilt (rad): past it the robot is falling.
    """

    name: ClassVar[str] = "step_reflex"
    kinds: ClassVar[tuple[SwitchKind, ...]] = (switches.STEP_REFLEX, switches.STEP_REFLEX_RETURN)
    rule_class: ClassVar[type[FallbackRule]] = StepReflexRule

    margin_m: float = 0.03
    check_ticks: int = REFLEX_CHECK_TICKS
    min_step_s: float = step_reflex.MIN_STEP_S
    max_tilt_rad: float = step_reflex.MAX_TILT_RAD

    def __post_init__(self) -> None:
        _check("margin_m", self.margin_m, lambda v: v >= 0.0, "[0, inf) m")
        if not (isinstance(self.check_ticks, int) and self.check_ticks >= 1):
            raise OutOfRangeError("check_ticks", self.check_ticks, "integers >= 1")
        _check("min_step_s", self.min_step_s, lambda v: v >= 0.0, "[0, inf) s")
        _check("max_tilt_rad", self.max_tilt_rad, lambda v: 0.0 <= v <= math.pi, "[0, pi] rad")


class RollRule(FallbackRule):
    """Roll a robot at rest on its back or side onto its belly (Roll has no S); it then
    holds Lie's folded pose until a plan takes over, and rolls again if still tipped when
    its profile ends. A path being followed is dropped for it: no S holds a robot on its
    back, and a path kept waiting for its next step's S would hold it there to the end."""

    settings: RollSettings

    def _tipped_at_rest(self, x: np.ndarray) -> bool:
        s = self.settings
        if step_reflex.tilt_rad(x[: self._nq]) < s.tilt_rad:
            return False
        return slower_than(x, self._nq, s.settled_speed_mps, s.settled_omega_radps)

    def drops_path(self, x: np.ndarray, t: float) -> str | None:
        return "upside down" if self._tipped_at_rest(x) else None

    def decide(self, x: np.ndarray, t: float, prims) -> bool:
        ex = self._ex
        if ex.active == ROLL:
            if t >= ex.controllers[ROLL].done_s and self._tipped_at_rest(x):
                reason = "fallback: rolled, still upside down: again"
                ex.switch(ROLL, (), x, t, reason, switches.ROLL_OVER)
            return True
        if self._tipped_at_rest(x):
            ex.switch(ROLL, (), x, t, "fallback: no path, upside down: Roll", switches.ROLL_OVER)
            return True
        return False


@dataclass(frozen=True)
class RollSettings(RuleSettings):
    """Self-righting with Roll (:mod:`control.controllers.roll`, uncertified).

    Attributes:
        tilt_rad: a robot tilted at least this much (rad) and at rest rolls. 60°
            (unitree_guide's passive tilt) is past every identified S and catches a robot
            that one roll left on its side.
        settled_speed_mps, settled_omega_radps: "at rest" (m/s, rad/s).
    """

    name: ClassVar[str] = "roll"
    kinds: ClassVar[tuple[SwitchKind, ...]] = (switches.ROLL_OVER,)
    rule_class: ClassVar[type[FallbackRule]] = RollRule

    tilt_rad: float = math.radians(60.0)
    settled_speed_mps: float = ROLL_SETTLED_SPEED_MPS
    settled_omega_radps: float = ROLL_SETTLED_OMEGA_RADPS

    def __post_init__(self) -> None:
        _check("tilt_rad", self.tilt_rad, lambda v: 0.0 < v <= math.pi, "(0, pi] rad")
        _check("settled_speed_mps", self.settled_speed_mps, lambda v: v > 0.0, "(0, inf) m/s")
        _check("settled_omega_radps", self.settled_omega_radps, lambda v: v > 0.0, "(0, inf) rad/s")


class LieWhenDraggedRule(FallbackRule):
    """An upright robot outside Land's S whose planar base speed stays above
    ``speed_mps`` for ``after_s`` without slowing is being dragged: it lies down, whatever
    runs (even inside that primitive's C); Lie entered so is kept until the speed has
    stayed at or below ``speed_mps`` for ``after_s``."""

    settings: LieWhenDraggedSettings

    def __init__(self, settings: LieWhenDraggedSettings, host: ExecutiveHost) -> None:
        super().__init__(settings, host)
        # (t_s, speed_mps) at the start of the current no-path spell above the drag speed
        self._fast_since: tuple[float, float] | None = None
        # Lie entered for a drag, and since when the robot has been slow (None: fast).
        self._drag_lie = False
        self._slow_since: float | None = None

    def on_path(self) -> None:
        self._fast_since = None

    def on_switch(self) -> None:
        self._drag_lie, self._slow_since = False, None

    def decide(self, x: np.ndarray, t: float, prims) -> bool:
        ex = self._ex
        if self._dragged(x, t) and not prims["land"].safe_roa.contains(x, _NO_ARGS):
            reason = "fallback: no path, dragged: Lie outside S"
            ex.switch("lie", (), x, t, reason, switches.LIE_DRAGGED)
            self._drag_lie = True
            return True
        # still dragged on its belly: standing up now would stand into the pull
        return self._drag_lie and ex.active == "lie" and not self._drag_over(x, t)

    def _dragged(self, x: np.ndarray, t: float) -> bool:
        """Whether the planar base speed has stayed above ``speed_mps`` for ``after_s`` and
        is no lower than when that spell began (a kick's or a landing's speed decays, a
        pull's does not), the robot upright and not lying or damped."""
        s = self.settings
        nq = self._nq
        speed_mps = math.hypot(x[nq], x[nq + 1])
        if (
            self._ex.active in ("lie", DAMPING)
            or speed_mps <= s.speed_mps
            or step_reflex.tilt_rad(x[:nq]) >= s.upright_tilt_rad
        ):
            self._fast_since = None
            return False
        if self._fast_since is None:
            self._fast_since = (t, speed_mps)
        t0, speed0 = self._fast_since
        return t - t0 >= s.after_s and speed_mps >= speed0

    def _drag_over(self, x: np.ndarray, t: float) -> bool:
        s = self.settings
        if math.hypot(x[self._nq], x[self._nq + 1]) > s.speed_mps:
            self._slow_since = None
            return False
        if self._slow_since is None:
            self._slow_since = t
        return t - self._slow_since >= s.after_s


@dataclass(frozen=True)
class LieWhenDraggedSettings(RuleSettings):
    """Lie for a dragged robot (uncertified). Belly friction ends the drag, and a plan
    gets the robot up once an S holds it; kept upright instead, it trips and rolls over
    when the pull lets go. The hysteresis: handing a robot still dragged on its belly back
    to Land stands it up into the pull, and the two alternate until it flips onto its
    back, where no primitive reaches.

    Attributes:
        speed_mps: the drag speed (planar base speed, m/s).
        after_s: how long above it (without slowing) counts as a drag, and how long at or
            below it ends one (s).
        upright_tilt_rad: only a robot tilted less than this (rad) counts as dragged.
    """

    name: ClassVar[str] = "lie_dragged"
    kinds: ClassVar[tuple[SwitchKind, ...]] = (switches.LIE_DRAGGED,)
    rule_class: ClassVar[type[FallbackRule]] = LieWhenDraggedRule

    speed_mps: float = 1.0
    after_s: float = 0.2
    upright_tilt_rad: float = math.radians(20.0)

    def __post_init__(self) -> None:
        _check("speed_mps", self.speed_mps, lambda v: v > 0.0, "(0, inf) m/s")
        _check("after_s", self.after_s, lambda v: v >= 0.0, "[0, inf) s")
        _check(
            "upright_tilt_rad",
            self.upright_tilt_rad,
            lambda v: 0.0 <= v <= math.pi,
            "[0, pi] rad",
        )


class KeepInCRule(FallbackRule):
    """Keep the running primitive while the state is in its C."""

    def decide(self, x: np.ndarray, t: float, prims) -> bool:
        return self._ex.active != DAMPING and self._ex.in_c


@dataclass(frozen=True)
class KeepInCSettings(RuleSettings):
    """Keep the running primitive while the state is in its C (makes no switch)."""

    name: ClassVar[str] = "keep_in_c"
    kinds: ClassVar[tuple[SwitchKind, ...]] = ()
    rule_class: ClassVar[type[FallbackRule]] = KeepInCRule


class KeepLandRule(FallbackRule):
    """Keep Land running, in its C or not: it is the catch-all that the later rules
    would start anyway."""

    def decide(self, x: np.ndarray, t: float, prims) -> bool:
        return self._ex.active == "land"


@dataclass(frozen=True)
class KeepLandSettings(RuleSettings):
    """Keep Land once it runs (makes no switch)."""

    name: ClassVar[str] = "keep_land"
    kinds: ClassVar[tuple[SwitchKind, ...]] = ()
    rule_class: ClassVar[type[FallbackRule]] = KeepLandRule


class LandInSRule(FallbackRule):
    """Land when its S holds the state."""

    def decide(self, x: np.ndarray, t: float, prims) -> bool:
        ex = self._ex
        if ex.active == "land" or not prims["land"].safe_roa.contains(x, _NO_ARGS):
            return False
        ex.switch("land", (), x, t, "fallback: no path, Land's S holds", switches.LAND_IN_S)
        return True


@dataclass(frozen=True)
class LandInSSettings(RuleSettings):
    """Land, its S holding the state (certified)."""

    name: ClassVar[str] = "land_in_s"
    kinds: ClassVar[tuple[SwitchKind, ...]] = (switches.LAND_IN_S,)
    rule_class: ClassVar[type[FallbackRule]] = LandInSRule


class LandOutsideSRule(FallbackRule):
    """A running primitive hands an upright robot to Land outside Land's S: no S holds
    the state, but an upright robot whose primitive just lost its footing is caught
    better by Land (feet under the hips, compliant) than dropped by damping, which also
    fails Land's C moments later."""

    settings: LandOutsideSSettings

    def decide(self, x: np.ndarray, t: float, prims) -> bool:
        ex = self._ex
        if ex.active in (DAMPING, "land"):
            return False
        if step_reflex.tilt_rad(x[: self._nq]) >= self.settings.max_tilt_rad:
            return False
        reason = "fallback: no path, upright: Land outside S"
        ex.switch("land", (), x, t, reason, switches.LAND_OUTSIDE_S)
        return True


@dataclass(frozen=True)
class LandOutsideSSettings(RuleSettings):
    """Land outside its S for an upright robot (uncertified).

    Attributes:
        max_tilt_rad: only below this trunk tilt (rad). Land rolls a robot resting
            tilted on the ground over, so it is not offered beyond a small tilt.
    """

    name: ClassVar[str] = "land_outside_s"
    kinds: ClassVar[tuple[SwitchKind, ...]] = (switches.LAND_OUTSIDE_S,)
    rule_class: ClassVar[type[FallbackRule]] = LandOutsideSRule

    max_tilt_rad: float = math.radians(20.0)

    def __post_init__(self) -> None:
        _check("max_tilt_rad", self.max_tilt_rad, lambda v: 0.0 <= v <= math.pi, "[0, pi] rad")


class DampingRule(FallbackRule):
    """Joint damping for a running primitive (the path's end of the line)."""

    def decide(self, x: np.ndarray, t: float, prims) -> bool:
        ex = self._ex
        if ex.active == DAMPING:
            return False
        ex.enter_damping(t, "fallback: no path, outside C and Land's S", switches.DAMPING)
        return True


@dataclass(frozen=True)
class DampingSettings(RuleSettings):
    """Joint damping (uncertified: no primitive); its gain is
    ``ExecutiveConfig.damping_nms``."""

    name: ClassVar[str] = "damping"
    kinds: ClassVar[tuple[SwitchKind, ...]] = (switches.DAMPING,)
    rule_class: ClassVar[type[FallbackRule]] = DampingRule


#: Every rule's settings class, by rule name.
RULES: dict[str, type[RuleSettings]] = {
    c.name: c
    for c in (
        StepReflexSettings,
        RollSettings,
        LieWhenDraggedSettings,
        KeepInCSettings,
        KeepLandSettings,
        LandInSSettings,
        LandOutsideSSettings,
        DampingSettings,
    )
}


# -- the policy ------------------------------------------------------------------------------


@dataclass(frozen=True)
class FallbackPolicy:
    """The ordered fallback rules (see the module text).

    Args:
        rules: the rules' settings, in order.

    Raises:
        OutOfRangeError: an entry that is not a :class:`RuleSettings`.
        DuplicateNameError: two rules of one name.
    """

    rules: tuple[RuleSettings, ...]

    def __post_init__(self) -> None:
        rules = tuple(self.rules)
        object.__setattr__(self, "rules", rules)
        seen: set[str] = set()
        for i, r in enumerate(rules):
            if not isinstance(r, RuleSettings):
                raise OutOfRangeError(f"rules[{i}]", r, "RuleSettings instances")
            if r.name in seen:
                raise DuplicateNameError("fallback rule", r.name)
            seen.add(r.name)

    @property
    def names(self) -> tuple[str, ...]:
        """The rules' names, in order."""
        return tuple(r.name for r in self.rules)

    def __getitem__(self, name: str) -> RuleSettings:
        """The settings of rule ``name``.

        Raises:
            UnknownNameError: no rule of that name in this policy.
        """
        for r in self.rules:
            if r.name == name:
                return r
        raise UnknownNameError("fallback rule", name, self.names)

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def without(self, *names: str) -> FallbackPolicy:
        """This policy without the named rules.

        Raises:
            UnknownNameError: a name not in this policy.
        """
        for n in names:
            self[n]
        return FallbackPolicy(tuple(r for r in self.rules if r.name not in names))

    def reordered(self, names: Iterable[str]) -> FallbackPolicy:
        """The same rules in the order ``names`` (every rule named once).

        Raises:
            UnknownNameError: a name not in this policy.
            DuplicateNameError: a name given twice.
            OutOfRangeError: a rule left out (``names`` must name them all).
        """
        names = tuple(names)
        rules = tuple(self[n] for n in names)
        missing = [n for n in self.names if n not in names]
        if missing:
            raise OutOfRangeError(
                "names", names, f"every rule of the policy once (missing: {', '.join(missing)})"
            )
        return FallbackPolicy(rules)

    def replaced(self, rule: RuleSettings) -> FallbackPolicy:
        """This policy with the rule of ``rule``'s name set to ``rule`` (same place).

        Raises:
            UnknownNameError: no rule of that name in this policy.
        """
        self[rule.name]
        return FallbackPolicy(tuple(rule if r.name == rule.name else r for r in self.rules))

    def inserted(
        self, rule: RuleSettings, *, before: str | None = None, after: str | None = None
    ) -> FallbackPolicy:
        """This policy with ``rule`` added before or after a named rule (neither: last).

        Raises:
            UnknownNameError: ``before``/``after`` not in this policy.
            OutOfRangeError: both given.
            DuplicateNameError: the policy has a rule of ``rule``'s name already.
        """
        if before is not None and after is not None:
            raise OutOfRangeError("before/after", (before, after), "at most one of them")
        rules = list(self.rules)
        if before is not None:
            rules.insert(self.rules.index(self[before]), rule)
        elif after is not None:
            rules.insert(self.rules.index(self[after]) + 1, rule)
        else:
            rules.append(rule)
        return FallbackPolicy(tuple(rules))

    def with_settings(self, name: str, **changes) -> FallbackPolicy:
        """This policy with fields of rule ``name`` changed (``dataclasses.replace``).

        Raises:
            UnknownNameError: no rule of that name in this policy.
            OutOfRangeError: a changed field out of its range.
            TypeError: a field the rule's settings do not have.
        """
        return self.replaced(replace(self[name], **changes))

    def build(self, host: ExecutiveHost) -> FallbackChain:
        """The rules for one executive, in order."""
        return FallbackChain(tuple(r.build(host) for r in self.rules))


def _overrides(rule: FallbackRule, hook: str) -> bool:
    return getattr(type(rule), hook) is not getattr(FallbackRule, hook)


class FallbackChain:
    """A policy's rules at run time; each hook asks only the rules that implement it.

    Args:
        rules: the built rules, in the policy's order.
    """

    def __init__(self, rules: tuple[FallbackRule, ...]) -> None:
        self.rules = rules
        self._reflexes = tuple(r for r in rules if _overrides(r, "reflex"))
        self._droppers = tuple(r for r in rules if _overrides(r, "drops_path"))
        self._deciders = tuple(r for r in rules if _overrides(r, "decide"))
        self._on_path = tuple(r for r in rules if _overrides(r, "on_path"))
        self._on_switch = tuple(r for r in rules if _overrides(r, "on_switch"))

    def reflex(self, x: np.ndarray, foot_pos_world: np.ndarray, t: float, prims) -> None:
        """Every rule's reflex, in order."""
        for r in self._reflexes:
            r.reflex(x, foot_pos_world, t, prims)

    def drops_path(self, x: np.ndarray, t: float) -> str | None:
        """The first rule's reason to drop the path being followed, or None."""
        for r in self._droppers:
            reason = r.drops_path(x, t)
            if reason is not None:
                return reason
        return None

    def decide(self, x: np.ndarray, t: float, prims) -> str | None:
        """With no path: the name of the first rule that decided, or None."""
        for r in self._deciders:
            if r.decide(x, t, prims):
                return r.settings.name
        return None

    def on_path(self) -> None:
        for r in self._on_path:
            r.on_path()

    def on_switch(self) -> None:
        for r in self._on_switch:
            r.on_switch()


#: The executive's fallbacks as ``ExecutiveConfig()`` builds them.
DEFAULT_FALLBACKS = FallbackPolicy(
    (
        StepReflexSettings(),
        RollSettings(),
        LieWhenDraggedSettings(),
        KeepInCSettings(),
        KeepLandSettings(),
        LandInSSettings(),
        LandOutsideSSettings(),
        DampingSettings(),
    )
)
