"""One safe-RoA trial: replay a situation, switch to the tested primitive, record the run.

The trial is what a robot executing a planned transition does: the lead primitive (or
nothing) runs until the switch, then the tested primitive's controller is reset from the
measured state x0 with its ξ at the switch time t0, and runs for ``duration_s``. The run is
recorded at ``record_hz`` (states, and whether they lie in the primitive's safe set C) for
the identification in :mod:`mp_ompl.identify`.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from control.primitives import PRIMITIVES, QuadrupedPrimitive
from loco.roa.scenarios import SamplingContext, Situation, draw_situation
from mp_ompl.errors import OutOfRangeError, UnknownNameError

if TYPE_CHECKING:
    from loco.robots.bundle import RobotBundle

#: How long each primitive runs after the switch in a trial (s of sim time).
TRIAL_DURATION_S: dict[str, float] = {"stand": 4.0, "walk": 4.0, "lie": 4.0, "land": 3.0}
#: How long (s) a start on the ground must keep its trunk, hips and thighs clear of it
#: before a touch counts as a fall. Lifting a lying robot (Lie, Land) makes the trunk touch
#: and leave the ground for tens of ms; counting the first touch after the first clear
#: record as a fall would call such lifts falls (``tests/loco/test_roa.py`` replays two).
GROUND_CLEAR_S = 0.1


class TrialRun(NamedTuple):
    """A recorded trial.

    Attributes:
        primitive, seed: what was run.
        situation: the lead-up (:class:`loco.roa.scenarios.Situation`).
        x0: (37,) measured state at the switch; xi: ξ; t0_s: switch time (sim, s).
        t_s: (n,) record times after the switch (s, from 0); x: (n, 37) states.
        in_c: (n,) whether each recorded state lies in the primitive's C.
        fell: the trunk, a hip or a thigh touched the ground after the switch (a start
            already on the ground counts only once it has left it for
            :data:`GROUND_CLEAR_S`).
        qp_failures: ticks whose controller fell back to damping.
        wall_s: wall time of the trial (s).
    """

    primitive: str
    seed: int
    situation: Situation
    x0: np.ndarray
    xi: np.ndarray
    t0_s: float
    t_s: np.ndarray
    x: np.ndarray
    in_c: np.ndarray
    fell: bool
    qp_failures: int
    wall_s: float

    @property
    def safe(self) -> bool:
        """Stayed in C at every record and did not fall."""
        return bool(self.in_c.all()) and not self.fell


def _disturbances(situation: Situation) -> list:
    from sim import LegPull, TrunkKick

    out = []
    for d in situation.disturbances:
        if d[0] == "kick":
            out.append(TrunkKick(impulse_ns=np.array(d[1]), start_s=float(d[2])))
        else:
            _, leg, force, start_s, duration_s = d
            out.append(
                LegPull(
                    leg=leg,
                    force_n=np.array(force),
                    start_s=float(start_s),
                    duration_s=float(duration_s),
                )
            )
    return out


class Prepared(NamedTuple):
    """A situation played up to the switch: the simulator, ready for the tested primitive.

    Attributes:
        sim: the simulator at the switch (mutable: :func:`continue_trial` steps it on).
        situation: what was played.
        x0: (37,) the measured state at the switch; xi: ξ; t0_s: the switch's sim time.
    """

    sim: object
    situation: Situation
    x0: np.ndarray
    xi: np.ndarray
    t0_s: float


class Continued(NamedTuple):
    """The tested primitive's run after the switch (records at ``record_hz``)."""

    t_s: np.ndarray
    x: np.ndarray
    in_c: np.ndarray
    fell: bool
    qp_failures: int


def _bundle(bundle: RobotBundle | None) -> RobotBundle:
    if bundle is None:
        from loco.robots.a1 import A1

        return A1
    return bundle


def _primitive(primitive: str | QuadrupedPrimitive, bundle: RobotBundle) -> QuadrupedPrimitive:
    if isinstance(primitive, str):
        if primitive not in PRIMITIVES:
            raise UnknownNameError("primitive", primitive, PRIMITIVES)
        # labels need C, x* and W only
        return PRIMITIVES[primitive](robot=bundle.robot(), identified=False)
    return primitive


def prepare_trial(
    primitive: QuadrupedPrimitive, seed: int, bundle: RobotBundle | None = None
) -> Prepared:
    """Play trial ``seed``'s situation for ``primitive`` up to the switch, simulating
    ``bundle``'s robot (the A1 by default: it should be the robot of ``primitive``)."""
    bundle = _bundle(bundle)
    box = primitive.args
    ctx = SamplingContext(bundle.description, bundle.samplers)
    situation = draw_situation(primitive.name, seed, box.low, box.high, ctx)
    sim = bundle.make_sim(situation.arena, int(seed) % 2**32, initial_state="standing")
    state = sim.named_state(situation.initial, **situation.initial_kw)
    if situation.extra_v is not None:
        state = type(state)(state.q, state.v + np.asarray(situation.extra_v))
    sim.reset(initial_state=state, disturbances=_disturbances(situation))
    n_switch = round(situation.switch_s / sim.dt_s)
    if situation.lead is None:
        for _ in range(n_switch):
            sim.step_passive()
    else:
        # The lead, then each relay primitive from its start step, up to the switch.
        stages = [(situation.lead, situation.lead_xi, 0.0), *situation.relay]
        ends = [round(s[2] / sim.dt_s) for s in stages[1:]] + [n_switch]
        done = 0
        for (name, stage_xi, _), end in zip(stages, ends, strict=True):
            stage = PRIMITIVES[name](robot=primitive.robot, identified=False)
            ctrl = stage.make_controller()
            ctrl.reset(np.concatenate([sim.q, sim.v]), stage_xi, sim.time_s)
            while done < end:
                sim.step(ctrl.compute(sim.q, sim.v, sim.foot_contacts, sim.time_s))
                done += 1
    x0 = np.concatenate([sim.q, sim.v])
    return Prepared(sim, situation, x0, np.asarray(situation.xi, float), float(sim.time_s))


def continue_trial(
    primitive: QuadrupedPrimitive, prepared: Prepared, duration_s: float, record_hz: float = 100.0
) -> Continued:
    """Switch ``prepared``'s simulator to ``primitive`` and run it for ``duration_s``."""
    sim, xi, t0 = prepared.sim, prepared.xi, prepared.t0_s
    ctrl = primitive.make_controller()
    ctrl.reset(prepared.x0, xi, t0)
    every = max(1, round(1.0 / (record_hz * sim.dt_s)))
    n = round(duration_s / sim.dt_s)
    records = n // every + 1
    t_s = np.empty(records)
    x = np.empty((records, primitive.state_dim))
    in_c = np.empty(records, dtype=bool)
    nq = sim.q.size
    # A start on the ground (lying) is not a fall until it has left it: the trunk scrapes
    # on and off the ground for tens of ms while the legs lift it, and a touch in that chatter
    # is the lift-off, not a fall.
    grounded = sim.fell
    clear_since_s = None  # since when the grounded start's trunk, hips and thighs are clear
    fell = False
    r = 0
    for k in range(n + 1):
        if k % every == 0:
            t_s[r] = sim.time_s - t0
            x[r, :nq] = sim.q
            x[r, nq:] = sim.v
            in_c[r] = primitive.safe_set.contains(x[r], xi)
            now_fell = sim.fell
            if grounded:
                if now_fell:
                    clear_since_s = None
                elif clear_since_s is None:
                    clear_since_s = t_s[r]
                grounded = clear_since_s is None or t_s[r] - clear_since_s < GROUND_CLEAR_S
            else:
                fell = fell or now_fell
            r += 1
        if k == n:
            break
        sim.step(ctrl.compute(sim.q, sim.v, sim.foot_contacts, sim.time_s))
    return Continued(t_s[:r], x[:r], in_c[:r], bool(fell), int(ctrl.diagnostics.qp_failures))


def _check_run_options(duration_s: float, record_hz: float) -> None:
    if not 0.0 < duration_s <= 60.0:
        raise OutOfRangeError("duration_s", duration_s, "(0, 60] s")
    if not 1.0 <= record_hz <= 1000.0:
        raise OutOfRangeError("record_hz", record_hz, "[1, 1000] Hz")


def run_trial(
    primitive: str | QuadrupedPrimitive,
    seed: int,
    *,
    duration_s: float | None = None,
    record_hz: float = 100.0,
    bundle: RobotBundle | None = None,
) -> TrialRun:
    """Replay trial ``seed`` of ``primitive`` (a name of ``control.primitives.PRIMITIVES``,
    or an instance, e.g. with other sets) of ``bundle``'s robot (the A1 by default) and
    record it.

    Raises:
        UnknownNameError: an unknown primitive.
        OutOfRangeError: duration not in (0, 60] s, record rate not in [1, 1000] Hz.
    """
    wall0 = time.perf_counter()
    bundle = _bundle(bundle)
    primitive = _primitive(primitive, bundle)
    duration_s = TRIAL_DURATION_S.get(primitive.name, 4.0) if duration_s is None else duration_s
    _check_run_options(duration_s, record_hz)
    prepared = prepare_trial(primitive, seed, bundle)
    run = continue_trial(primitive, prepared, duration_s, record_hz)
    return TrialRun(
        primitive.name,
        int(seed),
        prepared.situation,
        prepared.x0,
        prepared.xi,
        prepared.t0_s,
        run.t_s,
        run.x,
        run.in_c,
        run.fell,
        run.qp_failures,
        time.perf_counter() - wall0,
    )
