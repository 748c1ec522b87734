"""Where a robot's primitives start in practice: seeded samplers of simulated situations.

A safe region of attraction is only as good as the starts it was estimated from. Each
sampler here builds a situation in the simulator — a kick while standing or walking, a
pull on a rear foot, a lying pose, a toss in the air, walking on stones — and the moment
the tested primitive takes over. The trial (:mod:`loco.roa.trial`) replays the situation
from its seed, so a start is fully described by ``(primitive, seed)``: no MuJoCo state
crosses a process boundary, and the same seed gives the same start on any worker.

Every draw comes from one ``np.random.Generator`` seeded by the trial's seed, in a fixed
order: the sampler first (uniformly over the primitive's), then its own draws. Adding a
sampler to a primitive therefore changes which situation each of its seeds gets (a new
estimate campaign, not a resumed one), and leaves the other primitives' draws as they were.

What is robot-specific in a sampler (the commands it leads with, the walking commands it
draws, the lying fold's clip to the joint range) comes from the robot bundle's
:class:`SamplerRanges` and description, through a :class:`SamplingContext`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from robots import A1, QuadrupedDescription


@dataclass(frozen=True)
class SamplerRanges:
    """A robot's ranges in the samplers (the defaults are the A1's).

    Attributes:
        stand_xi: the Stand command the samplers lead with (kicks, after-stand).
        walk_xi: the Walk command the samplers lead with (kicks, leg pulls).
        walking_xi_low, walking_xi_high: the box the ``walking`` sampler draws Walk's ξ
            from (h m, vx m/s, vy m/s, wz rad/s).
        lying_hip_noise_rad, lying_fold_noise_rad: the ``lying`` sampler's fold: hip
            uniform in ±hip noise, thigh in ±fold noise, calf unfolding by up to the fold
            noise, about the description's ``lying_rad``.
        lying_hip_clip_rad: (low, high) clip of the drawn hip angle (rad).
        lying_calf_clip_rad: (low, high) clip of the drawn calf angle (rad), inside the
            calf's joint range.
    """

    stand_xi: tuple[float, ...] = (0.25, 0.0, 0.0, 0.0)
    walk_xi: tuple[float, ...] = (0.25, 0.2, 0.0, 0.0)
    walking_xi_low: tuple[float, float, float, float] = (0.22, -0.3, -0.15, -0.4)
    walking_xi_high: tuple[float, float, float, float] = (0.28, 0.3, 0.15, 0.4)
    lying_hip_noise_rad: float = 0.3
    lying_fold_noise_rad: float = 0.25
    lying_hip_clip_rad: tuple[float, float] = (-0.8, 0.8)
    lying_calf_clip_rad: tuple[float, float] = (-2.69, -1.0)

    def lead_xi(self, primitive: str) -> tuple[float, ...]:
        """The ξ a sampler leads ``primitive`` with (``()`` without arguments)."""
        return {"stand": self.stand_xi, "walk": self.walk_xi}.get(primitive, ())


class SamplingContext(NamedTuple):
    """What the samplers know of the robot: its description and its ranges."""

    description: QuadrupedDescription
    ranges: SamplerRanges


#: The A1's context (the default of :func:`draw_situation`).
A1_CONTEXT = SamplingContext(A1, SamplerRanges())


@dataclass(frozen=True)
class Situation:
    """A simulated lead-up to a primitive switch.

    Attributes:
        kind: the sampler's name (``"kick-stand"``...).
        arena: sim arena (``"flat"``, ``"stones"``, ``"ledge"``).
        initial: ``"standing"``, ``"lying"``, ``"airborne"`` or ``"custom"``.
        initial_kw: keyword arguments of the named initial state (``sim.initial_state``).
        extra_v: added to the initial velocity v (18,) (base frame), or None.
        lead: the primitive that runs before the switch (None: unactuated) and its ξ.
        lead_xi: ξ of the lead primitive.
        relay: primitives that take over from the lead before the switch, in order:
            ``(name, ξ, start_s)`` with ``start_s`` in sim time (a planned chain such as
            Stand kicked, then Land, then the tested primitive).
        switch_s: sim time of the switch to the tested primitive (s).
        disturbances: ``("kick", impulse_ns (3,), start_s)`` or ``("pull", leg, force_n
            (3,), start_s, duration_s)`` tuples, in sim time.
        xi: ξ of the tested primitive.
    """

    kind: str
    arena: str
    initial: str
    initial_kw: dict[str, Any] = field(default_factory=dict)
    extra_v: tuple[float, ...] | None = None
    lead: str | None = None
    lead_xi: tuple[float, ...] = ()
    relay: tuple[tuple[str, tuple[float, ...], float], ...] = ()
    switch_s: float = 0.0
    disturbances: tuple[tuple, ...] = ()
    xi: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        last_s = 0.0
        for name, _, start_s in self.relay:
            if self.lead is None:
                raise OutOfRangeError("relay", self.relay, "() without a lead primitive")
            if not last_s <= start_s <= self.switch_s:
                raise OutOfRangeError(
                    f"relay {name!r} start_s", start_s, f"[{last_s:g}, {self.switch_s:g}] s"
                )
            last_s = start_s

    def describe(self) -> dict[str, object]:
        """Scalar columns for a results table (the disturbance's size, the lead...)."""
        kick = next((d for d in self.disturbances if d[0] == "kick"), None)
        pull = next((d for d in self.disturbances if d[0] == "pull"), None)
        return {
            "kind": self.kind,
            "arena": self.arena,
            "lead": ">".join([self.lead or "none", *(r[0] for r in self.relay)]),
            "switch_s": self.switch_s,
            "kick_ns": float(np.linalg.norm(kick[1])) if kick else 0.0,
            "pull_n": float(np.linalg.norm(pull[2])) if pull else 0.0,
        }


def _uniform_in(box_low: tuple, box_high: tuple, rng: np.random.Generator) -> tuple:
    return tuple(float(v) for v in rng.uniform(box_low, box_high)) if box_low else ()


def _unit_horizontal(rng: np.random.Generator) -> np.ndarray:
    heading = rng.uniform(-np.pi, np.pi)
    return np.array([np.cos(heading), np.sin(heading), 0.0])


def _velocity_kick(rng: np.random.Generator, speed_mps: float, omega_radps: float) -> tuple:
    v = np.zeros(18)
    v[0:3] = rng.uniform(0.0, speed_mps) * _unit_horizontal(rng)
    w = rng.normal(size=3)
    v[3:6] = rng.uniform(0.0, omega_radps) * w / np.linalg.norm(w)
    return tuple(float(c) for c in v)


# -- the samplers: (rng, Ξ low, Ξ high, context) -> Situation ----------------------------
Sampler = Callable[[np.random.Generator, tuple, tuple, SamplingContext], Situation]


def standing_perturbed(
    rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """Standing on flat ground with a random base velocity (≤ 0.6 m/s, ≤ 1.5 rad/s)."""
    return Situation(
        "standing-perturbed",
        "flat",
        "standing",
        extra_v=_velocity_kick(rng, 0.6, 1.5),
        xi=_uniform_in(low, high, rng),
    )


def _kicked(kind: str, lead: str, kick_window_s: tuple[float, float]) -> Sampler:
    """A sampler: ``lead`` (at the robot's lead command) kicked horizontally with 0–20 N·s
    in any direction at a time in ``kick_window_s``; the switch comes 0–0.3 s after the
    kick (the planner's reaction lands anywhere there)."""

    def sample(
        rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
    ) -> Situation:
        impulse = rng.uniform(0.0, 20.0) * _unit_horizontal(rng)
        kick_s = rng.uniform(*kick_window_s)
        return Situation(
            kind,
            "flat",
            "standing",
            lead=lead,
            lead_xi=ctx.ranges.lead_xi(lead),
            switch_s=kick_s + 0.01 + rng.uniform(0.0, 0.3),
            disturbances=(("kick", tuple(impulse), kick_s),),
            xi=_uniform_in(low, high, rng),
        )

    return sample


#: Stand (the robot's lead command; the A1's h = 0.25) kicked at 0.5–1 s.
kick_stand = _kicked("kick-stand", "stand", (0.5, 1.0))
#: Walk (the A1's (0.25, 0.2)) kicked at a random gait phase (1–2 s in).
kick_walk = _kicked("kick-walk", "walk", (1.0, 2.0))


def kick_stand_land(
    rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """Stand kicked as in :data:`kick_stand`, Land taking over 0.01–0.3 s after
    the kick and holding 1–3 s, then the switch: the executive's Stand → Land → Stand
    recovery. Land leaves the robot where its feet came down, settled at a tilt of up to
    about 3°, which the other starts (a level stance, a toss caught in the air) rarely
    reach."""
    kicked = kick_stand(rng, low, high, ctx)
    land_s = kicked.switch_s
    return replace(
        kicked,
        kind="kick-stand-land",
        relay=(("land", (), land_s),),
        switch_s=land_s + float(rng.uniform(1.0, 3.0)),
    )


def walking(
    rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """Walking at a random command (in the ranges' walking box) for 1–3 s (any gait
    phase), on flat ground or stones."""
    lo, hi = ctx.ranges.walking_xi_low, ctx.ranges.walking_xi_high
    lead_xi = tuple(float(rng.uniform(lo[i], hi[i])) for i in range(4))
    return Situation(
        "walking",
        "stones" if rng.random() < 0.5 else "flat",
        "standing",
        lead="walk",
        lead_xi=lead_xi,
        switch_s=float(rng.uniform(1.0, 3.0)),
        xi=_uniform_in(low, high, rng),
    )


def leg_pull(
    rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """Walk (the robot's lead command) with a rear foot pulled backward at 40–160 N for
    0.5–2 s; the switch comes during or after the pull."""
    force = float(rng.uniform(40.0, 160.0))
    start_s = float(rng.uniform(1.0, 1.5))
    duration_s = float(rng.uniform(0.5, 2.0))
    leg = "RL" if rng.random() < 0.5 else "RR"
    return Situation(
        "leg-pull",
        "flat",
        "standing",
        lead="walk",
        lead_xi=ctx.ranges.walk_xi,
        switch_s=start_s + float(rng.uniform(0.1, duration_s + 0.3)),
        disturbances=(("pull", leg, (-force, 0.0, 0.0), start_s, duration_s),),
        xi=_uniform_in(low, high, rng),
    )


def leg_pull_land(
    rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """A pull as in :func:`leg_pull`, met as the executive meets it: Land takes over from
    the dragged Walk during the pull or up to 1.5 s after it, half the time after Lie has
    been dragged from 0.1–0.5 s into the pull. A long, strong pull leaves the robot
    crouched and still sliding when it ends, which no other start reaches.

    The pull ends at the switch. S is a set of states (Definition 1): what Land does
    from the state the pull left, not how long the pull goes on, which no feature of the
    state shows. A pull that goes on is the executive's to meet, by replanning when the
    robot leaves the tube.
    """
    pulled = leg_pull(rng, low, high, ctx)
    pull_kind, leg, force_n, pull_start_s, pull_s = pulled.disturbances[0]
    relay_s = pull_start_s + float(rng.uniform(0.1, 0.5))
    lie_first = bool(rng.random() < 0.5)
    switch_s = relay_s + float(rng.uniform(0.1, pull_start_s + pull_s + 1.5 - relay_s))
    return replace(
        pulled,
        kind="leg-pull",
        relay=(("lie", (), relay_s),) if lie_first else (),
        switch_s=switch_s,
        disturbances=(
            (pull_kind, leg, force_n, pull_start_s, min(pull_s, switch_s - pull_start_s)),
        ),
    )


def lying(
    rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """Lying unactuated after a random fold of the legs about the description's lying
    pose (the A1's: hip ±0.3, thigh ±0.25, calf unfolding by up to 0.25 rad), settled
    0.3–1 s."""
    pose, r = ctx.description.lying_rad, ctx.ranges
    hip, fold = r.lying_hip_noise_rad, r.lying_fold_noise_rad
    folded = (
        float(np.clip(pose[0] + rng.uniform(-hip, hip), *r.lying_hip_clip_rad)),
        float(pose[1] + rng.uniform(-fold, fold)),
        float(np.clip(pose[2] + rng.uniform(0.0, fold), *r.lying_calf_clip_rad)),
    )
    return Situation(
        "lying",
        "flat",
        "lying",
        initial_kw={"folded_rad": folded, "yaw_rad": float(rng.uniform(-np.pi, np.pi))},
        switch_s=float(rng.uniform(0.3, 1.0)),
        xi=_uniform_in(low, high, rng),
    )


def collapsed(
    rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """Fallen: standing, then unactuated (the executive's damping fallback) with a
    horizontal kick of 0–20 N·s in the first 0.2 s; the robot crumples onto its trunk,
    legs and sides in whatever configuration the fall leaves, and the tested primitive
    takes over 0.8–2.5 s in (still settling, or at rest)."""
    impulse = rng.uniform(0.0, 20.0) * _unit_horizontal(rng)
    return Situation(
        "collapsed",
        "flat",
        "standing",
        switch_s=float(rng.uniform(0.8, 2.5)),
        disturbances=(("kick", tuple(float(c) for c in impulse), float(rng.uniform(0, 0.2))),),
        xi=_uniform_in(low, high, rng),
    )


#: A tilted toss whose drawn height would put a foot below the ground starts this far
#: clear of it instead (m).
TOSS_MIN_CLEARANCE_M = 0.01


def airborne(
    rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """Tossed: 0.3–0.6 m above the ground (a tilted pose whose feet would start below it
    is lifted to 1 cm clear), horizontal speed ≤ 2 m/s in any direction, vertical
    −0.5–1 m/s, tilted ≤ 0.3 rad, spinning ≤ 1 rad/s; Land takes over at once."""
    from sim import airborne_min_height_m

    speed = rng.uniform(0.0, 2.0) * _unit_horizontal(rng)
    speed[2] = rng.uniform(-0.5, 1.0)
    w = rng.normal(size=3)
    height_m = float(rng.uniform(0.3, 0.6))
    omega = rng.uniform(0.0, 1.0) * w / np.linalg.norm(w)
    rpy_rad = (*(float(c) for c in rng.uniform(-0.3, 0.3, size=2)), 0.0)
    # Lifting (rather than redrawing) keeps every other draw of the seed as it was.
    lowest = airborne_min_height_m(rpy_rad=rpy_rad, robot=ctx.description)
    height_m = max(height_m, lowest + TOSS_MIN_CLEARANCE_M)
    return Situation(
        "airborne",
        "flat",
        "airborne",
        initial_kw={
            "height_m": height_m,
            "velocity_world_mps": tuple(float(c) for c in speed),
            "angular_velocity_world_radps": tuple(float(c) for c in omega),
            "rpy_rad": rpy_rad,
        },
        xi=_uniform_in(low, high, rng),
    )


def after_primitive(lead: str, initial: str, kind: str, span_s: tuple) -> Sampler:
    """A sampler: ``lead`` (at the robot's lead command) runs from ``initial`` for a random
    time in ``span_s``, then the tested primitive takes over (a planned transition, e.g.
    Lie → Stand)."""

    def sample(
        rng: np.random.Generator, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
    ) -> Situation:
        return Situation(
            kind,
            "flat",
            initial,
            lead=lead,
            lead_xi=ctx.ranges.lead_xi(lead),
            switch_s=float(rng.uniform(*span_s)),
            xi=_uniform_in(low, high, rng),
        )

    sample.__doc__ = f"{lead} from {initial} for {span_s[0]} to {span_s[1]} s, then the switch."
    return sample


#: The situations each primitive meets in practice, drawn uniformly per trial.
SAMPLERS: dict[str, dict[str, Sampler]] = {
    "stand": {
        "standing-perturbed": standing_perturbed,
        "kick-stand": kick_stand,
        "walking": walking,
        "after-lie": after_primitive("lie", "standing", "after-lie", (1.0, 3.0)),
        "after-land": after_primitive("land", "airborne", "after-land", (1.0, 2.0)),
        "kick-stand-land": kick_stand_land,
    },
    "walk": {
        "standing-perturbed": standing_perturbed,
        "kick-walk": kick_walk,
        "walking": walking,
        "leg-pull": leg_pull,
        "after-stand": after_primitive("stand", "standing", "after-stand", (0.5, 2.0)),
    },
    "lie": {
        "standing-perturbed": standing_perturbed,
        "kick-stand": kick_stand,
        "lying": lying,
        "after-land": after_primitive("land", "airborne", "after-land", (0.5, 2.0)),
        "kick-walk": kick_walk,
        "collapsed": collapsed,
    },
    "land": {
        "airborne": airborne,
        "kick-stand": kick_stand,
        "lying": lying,
        "standing-perturbed": standing_perturbed,
        "collapsed": collapsed,
        # Land as the way out of a trot (Walk → Land → Stand), where Stand's peeled S
        # admits no moving legs.
        "walking": walking,
        "kick-walk": kick_walk,
        # Land (and Lie before it) under a long pull, where the executive takes the
        # dragged robot (the leg-pull campaign).
        "leg-pull": leg_pull_land,
    },
}


def draw_situation(
    primitive: str, seed: int, low: tuple, high: tuple, ctx: SamplingContext = A1_CONTEXT
) -> Situation:
    """The situation of trial ``seed`` for ``primitive`` (Ξ = [low, high]) of the robot
    ``ctx`` describes.

    Raises:
        UnknownNameError: ``primitive`` has no samplers.
    """
    if primitive not in SAMPLERS:
        raise UnknownNameError("primitive", primitive, SAMPLERS)
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x5A3]))
    kinds = SAMPLERS[primitive]
    name = tuple(kinds)[int(rng.integers(len(kinds)))]
    return kinds[name](rng, tuple(low), tuple(high), ctx)
