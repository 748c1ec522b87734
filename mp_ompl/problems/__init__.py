"""Shipped example problems, by name."""

from __future__ import annotations

from collections.abc import Callable

from mp_ompl.errors import UnknownNameError
from mp_ompl.problems.base import Problem
from mp_ompl.problems.chain import chain, unreachable
from mp_ompl.problems.deep import DEPTHS, deep

#: name -> factory of the problem.
PROBLEMS: dict[str, Callable[[], Problem]] = {"chain": chain, "unreachable": unreachable}
for _depth in DEPTHS:
    PROBLEMS[f"deep-{_depth}"] = lambda d=_depth: deep(d)


def load_problem(name: str) -> Problem:
    """The shipped problem called ``name``.

    Raises:
        UnknownNameError: not a shipped problem (the message lists them).
    """
    try:
        factory = PROBLEMS[name]
    except KeyError:
        raise UnknownNameError("problem", name, PROBLEMS) from None
    return factory()


__all__ = ["PROBLEMS", "Problem", "load_problem"]
