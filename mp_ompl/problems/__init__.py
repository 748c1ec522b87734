"""Shipped example problems, by name; robot packages add theirs as plugins.

A problem factory may take keyword options (``start=``): ``mp-ompl plan --problem NAME
--start S`` passes them. Problems of other packages are declared under the entry-point group
``mp_ompl.problems`` (``name = "module:factory"``), so this package names none of them.
"""

from __future__ import annotations

import importlib
import importlib.metadata
from collections.abc import Callable

from mp_ompl.errors import UnknownNameError
from mp_ompl.problems.base import Problem
from mp_ompl.problems.chain import chain, unreachable
from mp_ompl.problems.deep import DEPTHS, deep

ENTRY_POINT_GROUP = "mp_ompl.problems"

#: name -> factory of this package's problems.
PROBLEMS: dict[str, Callable[..., Problem]] = {"chain": chain, "unreachable": unreachable}
for _depth in DEPTHS:
    PROBLEMS[f"deep-{_depth}"] = lambda d=_depth: deep(d)


def problem_names() -> tuple[str, ...]:
    """Every problem name: this package's, then the installed plugins' (sorted)."""
    plugins = sorted(p.name for p in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP))
    return (*PROBLEMS, *(n for n in plugins if n not in PROBLEMS))


def load_problem(name: str, **options: object) -> Problem:
    """The problem called ``name``, built with ``options`` (e.g. ``start="lying"``).

    Raises:
        UnknownNameError: not a known problem (the message lists them), or an option the
            problem does not take.
    """
    factory = PROBLEMS.get(name)
    if factory is None:
        points = {p.name: p for p in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}
        if name not in points:
            raise UnknownNameError("problem", name, problem_names())
        factory = points[name].load()
    try:
        return factory(**options)
    except TypeError as e:
        raise UnknownNameError(f"{name} problem option", ", ".join(options), ("none",)) from e


__all__ = ["ENTRY_POINT_GROUP", "PROBLEMS", "Problem", "load_problem", "problem_names"]
