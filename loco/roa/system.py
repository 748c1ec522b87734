"""A robot's primitives as identification systems (:mod:`mp_ompl.identify`'s factories).

``loco.roa.system:a1_system`` with ``primitive=NAME`` (and ``robot=NAME``, a robot bundle
of :mod:`loco.robots`, the A1 by default) gives the primitive, the sampler of its
starts (:mod:`loco.roa.scenarios`, played in the simulator), the closed-loop rollout and
the features of S (:mod:`control.roa_features`). Only the factory's name, its parameters
and a seed cross to a campaign worker.

The sampler plays a whole situation — a kick while standing, a pull while walking — up to
the switch, so the start is a real simulator state with its arena (stones, ledge) and its
ongoing disturbance (a pull may last past the switch). The rollout continues *that*
simulation: ``identification_trial`` calls ``sample_start`` and then ``rollout`` for the
same trial in the same process, and the rollout takes the prepared simulator whose x0 it is
given. Given any other x0 (a caller replaying a stored start), it starts a fresh flat-ground
simulation there.
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING

import numpy as np

from control.primitives import PRIMITIVES, QuadrupedPrimitive
from loco.roa.trial import TRIAL_DURATION_S, Prepared, continue_trial, prepare_trial
from mp_ompl.errors import UnknownNameError
from mp_ompl.identify.system import ClosedLoopRun, IdentificationSystem, StartSample

if TYPE_CHECKING:
    from loco.robots.bundle import RobotBundle


class _A1Trials:
    """The sampler and the rollout of one primitive, sharing the prepared simulation."""

    def __init__(
        self,
        primitive: QuadrupedPrimitive,
        duration_s: float,
        record_hz: float,
        bundle: RobotBundle,
    ) -> None:
        self.primitive = primitive
        self.bundle = bundle
        self.duration_s = float(duration_s)
        self.record_hz = float(record_hz)
        self._pending: Prepared | None = None

    def sample_start(self, rng: np.random.Generator) -> StartSample:
        seed = int(rng.integers(2**31))
        self._pending = prepare_trial(self.primitive, seed, self.bundle)
        p = self._pending
        # The A1 primitives' setpoints run on the primitive's own clock (t0 = 0 at the
        # switch, t0_range (0, 0)); the controller keeps the sim's clock internally.
        return StartSample(p.x0.copy(), p.xi.copy(), 0.0)

    def rollout(
        self, x0: np.ndarray, xi: np.ndarray, t0_s: float, rng: np.random.Generator
    ) -> ClosedLoopRun:
        del rng  # the simulation is deterministic; its randomness was drawn by the sampler
        prepared, self._pending = self._pending, None
        if prepared is None or not np.array_equal(prepared.x0, x0):
            prepared = self._fresh(x0, xi)
        else:
            prepared = prepared._replace(xi=np.asarray(xi, dtype=float))
        run = continue_trial(self.primitive, prepared, self.duration_s, self.record_hz)
        return ClosedLoopRun(run.t_s + t0_s, run.x, not run.fell, "fell" if run.fell else "")

    def _fresh(self, x0: np.ndarray, xi: np.ndarray) -> Prepared:
        from loco.roa.scenarios import Situation

        nq = self.primitive.robot.nq
        sim = self.bundle.make_sim("flat", 0, initial_state=(x0[:nq], x0[nq:]))
        situation = Situation("given", "flat", "custom", xi=tuple(float(v) for v in xi))
        return Prepared(sim, situation, np.asarray(x0, float), np.asarray(xi, float), 0.0)


@cache
def a1_system(
    primitive: str,
    duration_s: float = 0.0,
    record_hz: float = 100.0,
    leg_fold: bool = False,
    robot: str = "a1",
) -> IdentificationSystem:
    """The identification system of primitive ``primitive`` of the robot bundle ``robot``.

    Args:
        primitive: a name of ``control.primitives.PRIMITIVES``.
        duration_s: how long each rollout runs (s); 0 takes
            :data:`loco.roa.trial.TRIAL_DURATION_S`.
        record_hz: record rate of the rollouts (Hz).
        leg_fold: S's features include the leg fold (:mod:`control.roa_features`). A data
            file records it in its system parameters, so validation measures it again.
        robot: a robot bundle's name (:func:`loco.robots.robot_bundle`).

    Raises:
        UnknownNameError: an unknown primitive or robot.
    """
    if primitive not in PRIMITIVES:
        raise UnknownNameError("primitive", primitive, PRIMITIVES)
    bundle = _robot_bundle(robot)
    # The primitive with the hand-set estimates: identification must not depend on the
    # S it is replacing (only C, the setpoint and W enter the labels).
    prim = PRIMITIVES[primitive](robot=bundle.robot(), identified=False)
    trials = _A1Trials(prim, duration_s or TRIAL_DURATION_S[primitive], record_hz, bundle)
    features = prim.roa_features(bool(leg_fold))
    return IdentificationSystem(prim, trials.sample_start, trials.rollout, features)


def _robot_bundle(name: str) -> RobotBundle:
    from loco.robots import robot_bundle

    return robot_bundle(name)
