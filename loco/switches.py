"""What made each switch of the active primitive, and whether it was certified.

A switch is *certified* when the measured state lies in the safe region of attraction S of
the primitive it starts (for that switch's arguments ξ): the paper's guarantee then covers
what follows. Every other switch is *uncertified*: a primitive started outside its S, Roll
(no S is identified for it) and joint damping (no primitive at all).

The executive (:meth:`loco.executive.Executive.switch`) decides ``certified`` itself, by
testing the state against S of the primitive it starts, whatever path asked for the switch;
the path only names its :class:`SwitchKind`. A kind with ``requires_s`` switches only after
testing that S holds, so its switches are certified by construction: an uncertified switch
of such a kind is a fault of the executive (logged ``uncertified_switch``). A fallback rule
that carries its own "certified" flag is a rule whose kind requires S.

Switch events (``type == "switch"``) carry ``certified`` (bool) and ``kind``
(:attr:`SwitchKind.name`). :func:`uncertified_moves` lists the uncertified ones;
:func:`classify_logged_switches` classifies, after a run and from its per-tick log, the
switch events of a policy that does not classify its own (the baselines).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SwitchKind:
    """The path that made a switch.

    Attributes:
        name: the switch events' ``kind`` (snake case).
        requires_s: the path switches only once S of the started primitive holds the
            measured state (its switches are certified by construction).
        description: one line for reports.
    """

    name: str
    requires_s: bool
    description: str


#: A plan's first step, started once the executive has checked x in its S (a stale plan is
#: rejected, not started).
PLAN_FIRST_STEP = SwitchKind("plan_first_step", True, "a plan's first step")
#: The path's next step once Δt has elapsed and x lies in its S.
HANDOVER = SwitchKind("handover", True, "a planned hand-over")
#: With no path, Land because its S holds the state.
LAND_IN_S = SwitchKind("land_in_s", True, "Land, its S holding the state (no path)")
#: The stepping reflex hands back to the command once the command's S holds.
STEP_REFLEX_RETURN = SwitchKind(
    "step_reflex_return", True, "the step reflex's return to the command"
)
#: A missed hand-over made anyway with the robot at rest (``forced_handover_s``).
FORCED_HANDOVER = SwitchKind("forced_handover", False, "a forced hand-over (at rest, outside S)")
#: Stand → Walk in place when the capture point leaves the feet (:mod:`loco.step_reflex`).
STEP_REFLEX = SwitchKind("step_reflex", False, "the step reflex (Stand to Walk in place)")
#: With no path, an upright robot caught by Land outside Land's S.
LAND_OUTSIDE_S = SwitchKind("land_outside_s", False, "Land outside its S (no path, upright)")
#: With no path, a dragged robot laid down with Lie.
LIE_DRAGGED = SwitchKind("lie_dragged", False, "Lie for a dragged robot (no path)")
#: A robot at rest on its back or side rolled onto its belly (Roll has no S).
ROLL_OVER = SwitchKind("roll", False, "Roll (no S identified)")
#: With no path, outside C and every S it may use: joint damping.
DAMPING = SwitchKind("damping", False, "joint damping (no path, outside C and Land's S)")
#: A non-finite measured state: joint damping.
STATE_FAULT = SwitchKind("state_fault", False, "joint damping for a non-finite measured state")
#: A controller that raised (compute or reset) or returned a non-finite torque: damping.
CONTROLLER_FAULT = SwitchKind("controller_fault", False, "joint damping for a controller fault")
#: An exception inside the executive's tick: damping.
EXECUTIVE_FAULT = SwitchKind("executive_fault", False, "joint damping for an executive fault")
#: A switch of a baseline method (which never tests S), classified from the log after the run.
BASELINE = SwitchKind("baseline", False, "a baseline's switch")

#: Every kind, by name.
_ALL = (
    PLAN_FIRST_STEP,
    HANDOVER,
    LAND_IN_S,
    STEP_REFLEX_RETURN,
    FORCED_HANDOVER,
    STEP_REFLEX,
    LAND_OUTSIDE_S,
    LIE_DRAGGED,
    ROLL_OVER,
    DAMPING,
    STATE_FAULT,
    CONTROLLER_FAULT,
    EXECUTIVE_FAULT,
    BASELINE,
)
SWITCH_KINDS: dict[str, SwitchKind] = {k.name: k for k in _ALL}


def in_safe_roa(prims: Mapping[str, object], name: str, xi: Iterable[float], x: np.ndarray) -> bool:
    """Whether x (n,) lies in S of primitive ``name`` for ξ; False for a name that is not a
    primitive of ``prims`` (Roll, damping: no S)."""
    p = prims.get(name)
    return p is not None and bool(p.safe_roa.contains(x, np.asarray(tuple(xi), dtype=float)))


def uncertified_moves(events: Iterable[Mapping[str, object]]) -> list[dict[str, object]]:
    """The uncertified switches of ``events``: ``{t_s, kind, primitive}`` each, in order.

    A switch event without ``certified`` (not classified) counts as uncertified with kind
    ``None``: nothing showed that its state lay in S.
    """
    return [
        {"t_s": e["t_s"], "kind": e.get("kind"), "primitive": e["primitive"]}
        for e in events
        if e["type"] == "switch" and not e.get("certified", False)
    ]


def classify_logged_switches(
    events: list[dict],
    t_s: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    ground_z_m: np.ndarray,
    primitives_at: Callable[[float], Mapping[str, object]],
) -> None:
    """Give every switch event without ``certified`` its classification, in place, from
    the per-tick log: ``certified`` from the state measured at the switch's tick against S
    of the started primitive, ``kind`` :data:`BASELINE`.

    Args:
        events: the run's events (switch events: ``t_s``, ``primitive``, ``args``).
        t_s: tick times (n,) (s); q (n, nq), v (n, nv): the states measured at them;
            ground_z_m (n,): the ground height the primitives assumed (m).
        primitives_at: the primitives over flat ground at a height, by name.
    """
    for e in events:
        if e["type"] != "switch" or "certified" in e:
            continue
        k = int(np.searchsorted(t_s, float(e["t_s"]) - 5e-7))
        certified = False
        if k < t_s.size and abs(float(t_s[k]) - float(e["t_s"])) <= 5e-7:
            x = np.concatenate([q[k], v[k]])
            if np.all(np.isfinite(x)):
                prims = primitives_at(float(ground_z_m[k]))
                certified = in_safe_roa(prims, e["primitive"], e["args"], x)
        e["certified"] = certified
        e["kind"] = BASELINE.name


__all__ = [
    "BASELINE",
    "CONTROLLER_FAULT",
    "DAMPING",
    "EXECUTIVE_FAULT",
    "FORCED_HANDOVER",
    "HANDOVER",
    "LAND_IN_S",
    "LAND_OUTSIDE_S",
    "LIE_DRAGGED",
    "PLAN_FIRST_STEP",
    "ROLL_OVER",
    "STATE_FAULT",
    "STEP_REFLEX",
    "STEP_REFLEX_RETURN",
    "SWITCH_KINDS",
    "SwitchKind",
    "classify_logged_switches",
    "in_safe_roa",
    "uncertified_moves",
]
