"""The motion primitive executive: the paper's 1 kHz control framework (Section IV-C).

:class:`Executive` is the facade users construct; it holds three parts, each with its own
settings (built from :class:`ExecutiveConfig`, their aggregate):

- :mod:`loco.executive.follower`: the path follower (:class:`PathFollower`): takes the
  planner's replies (a path planned from an older state only if its first transfer
  applies from the current one), follows the path step by step (a hand-over only into
  S of the next step, missed and forced hand-overs), and checks the tracking tube;
- :mod:`loco.executive.triggers`: the replanning triggers (:class:`ReplanTriggers`): the
  command, leaving C, the follower's requests, periodic and no-path retries;
- :mod:`loco.executive.fallbacks`: the fallback policy as data (:class:`FallbackPolicy`):
  ordered rules (the step reflex, Roll, Lie when dragged, keep the primitive in C, keep
  Land, Land in S, Land outside S, damping), each with its settings and its switch kinds,
  and so whether it is certified; a user drops, reorders or adds rules;
- :mod:`loco.executive.protocols`: what the executive talks to (:class:`PlannerHost`,
  :class:`Plant`, the primitives) and what its parts see of it (:class:`ExecutiveHost`).

Each tick (:meth:`Executive.tick`) the executive

1. checks the measured state (a non-finite one sends joint damping, logged);
2. takes any planner reply without waiting (the follower);
3. watches C (the triggers: outside it for ``c_debounce_s``, the path is dropped and a
   plan asked for at once);
4. runs the fallback rules' reflexes (the step reflex: while Stand runs, Walk in place
   when the capture point leaves the feet, :mod:`loco.step_reflex`; uncertified);
5. follows the path (hand-over, missed and forced hand-overs, the tube);
6. asks for a plan periodically, or while there is no path;
7. lets the rules drop the path (Roll: a robot at rest on its back or side), and with no
   path asks the rules in order until one decides;
8. runs the active primitive's controller (an exception or a non-finite torque sends
   damping, logged). No exception leaves :meth:`Executive.tick`.

Every switch goes through :meth:`Executive.switch` (damping: :meth:`Executive.enter_damping`),
which logs it with its kind (the part that asked: a hand-over, a plan's first step, a
fallback rule, ...) and ``certified``, whether S of the primitive it starts holds the
measured state (:mod:`loco.switches`); the classification only observes.

Where S, C, ε, M and α come from does not matter here: they are read from the primitives
(``safe_roa``, ``safe_set``, ``convergence``, ``setpoint``, ``deviation_weights``).
"""

from loco.executive.common import (
    ARGS_TOL,
    DAMPING,
    PRIMITIVE_INDEX,
    ROLL,
    Command,
    same_args,
    slower_than,
)
from loco.executive.config import FALLBACK_FIELDS, ExecutiveConfig
from loco.executive.core import Executive, TickPolicy
from loco.executive.fallbacks import (
    DEFAULT_FALLBACKS,
    REFLEX_CHECK_TICKS,
    ROLL_SETTLED_OMEGA_RADPS,
    ROLL_SETTLED_SPEED_MPS,
    RULES,
    DampingSettings,
    FallbackChain,
    FallbackPolicy,
    FallbackRule,
    KeepInCSettings,
    KeepLandSettings,
    LandInSSettings,
    LandOutsideSSettings,
    LieWhenDraggedSettings,
    RollSettings,
    RuleSettings,
    StepReflexSettings,
)
from loco.executive.follower import (
    FORCED_HANDOVER_OMEGA_RADPS,
    FORCED_HANDOVER_SPEED_MPS,
    TUBE_HORIZON_CHECKS,
    ActivePath,
    FollowerSettings,
    PathFollower,
)
from loco.executive.protocols import (
    ExecutiveHost,
    PlannerEvent,
    PlannerHost,
    Plant,
    Primitive,
)
from loco.executive.triggers import ReplanTriggers, TriggerSettings

__all__ = [
    "ARGS_TOL",
    "DAMPING",
    "DEFAULT_FALLBACKS",
    "FALLBACK_FIELDS",
    "FORCED_HANDOVER_OMEGA_RADPS",
    "FORCED_HANDOVER_SPEED_MPS",
    "PRIMITIVE_INDEX",
    "REFLEX_CHECK_TICKS",
    "ROLL",
    "ROLL_SETTLED_OMEGA_RADPS",
    "ROLL_SETTLED_SPEED_MPS",
    "RULES",
    "TUBE_HORIZON_CHECKS",
    "ActivePath",
    "Command",
    "DampingSettings",
    "Executive",
    "ExecutiveConfig",
    "ExecutiveHost",
    "FallbackChain",
    "FallbackPolicy",
    "FallbackRule",
    "FollowerSettings",
    "KeepInCSettings",
    "KeepLandSettings",
    "LandInSSettings",
    "LandOutsideSSettings",
    "LieWhenDraggedSettings",
    "PathFollower",
    "PlannerEvent",
    "PlannerHost",
    "Plant",
    "Primitive",
    "ReplanTriggers",
    "RollSettings",
    "RuleSettings",
    "StepReflexSettings",
    "TickPolicy",
    "TriggerSettings",
    "same_args",
    "slower_than",
]
