"""The paper's five experiments as named scenarios (one per module; see each docstring)."""

from __future__ import annotations

from loco.experiments.base import Experiment
from loco.experiments.kick_stand import EXPERIMENT as KICK_STAND
from loco.experiments.ledge import EXPERIMENT as LEDGE
from loco.experiments.leg_pull import EXPERIMENT as LEG_PULL
from loco.experiments.nominal import EXPERIMENT as NOMINAL
from loco.experiments.stones import EXPERIMENT as STONES

#: Experiments by name, in the paper's order.
EXPERIMENTS: dict[str, Experiment] = {
    e.name: e for e in (NOMINAL, KICK_STAND, LEG_PULL, STONES, LEDGE)
}


def get_experiment(name: str) -> Experiment:
    """The experiment called ``name``.

    Raises:
        UnknownNameError: no such experiment (the message lists them).
    """
    from mp_ompl.errors import UnknownNameError

    try:
        return EXPERIMENTS[name]
    except KeyError:
        raise UnknownNameError("experiment", name, EXPERIMENTS) from None


__all__ = ["EXPERIMENTS", "Experiment", "get_experiment"]
