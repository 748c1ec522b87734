"""Arenas for the A1: ``flat``, ``stones``, ``ledge`` (registry :data:`ARENAS`)."""

from __future__ import annotations

from mp_ompl.errors import UnknownNameError
from sim.arenas.base import Arena
from sim.arenas.flat import FlatArena
from sim.arenas.ledge import LedgeArena
from sim.arenas.stones import Stone, StonesArena

#: Arena classes by registry name; each builds with its default parameters.
ARENAS: dict[str, type[Arena]] = {
    FlatArena.name: FlatArena,
    StonesArena.name: StonesArena,
    LedgeArena.name: LedgeArena,
}


def make_arena(arena: str | Arena) -> Arena:
    """The arena named ``arena`` (default parameters), or ``arena`` itself if one is given.

    Raises:
        UnknownNameError: no arena of that name.
    """
    if isinstance(arena, Arena):
        return arena
    try:
        return ARENAS[arena]()
    except (KeyError, TypeError):
        raise UnknownNameError("arena", arena, ARENAS) from None


__all__ = ["ARENAS", "Arena", "FlatArena", "LedgeArena", "Stone", "StonesArena", "make_arena"]
