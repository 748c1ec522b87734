"""An LRU cache of per-sequence objects (symbolic paths, solvers), one per graph."""

from __future__ import annotations

import weakref
from collections import OrderedDict
from collections.abc import Callable
from typing import Generic, TypeVar

from mp_ompl.errors import OutOfRangeError
from mp_ompl.graph import MotionPrimitiveGraph

T = TypeVar("T")


class SequenceCache(Generic[T]):
    """``get(graph, names)`` builds ``build(graph, names)`` once and keeps the last
    ``size`` results per graph; a graph's entries go when the graph is garbage collected.

    Raises:
        OutOfRangeError: size < 1.
    """

    def __init__(self, build: Callable[[MotionPrimitiveGraph, tuple[str, ...]], T], size: int):
        if not (isinstance(size, int) and size >= 1):
            raise OutOfRangeError("cache size", size, "integers >= 1")
        self._build = build
        self.size = size
        self._store: weakref.WeakKeyDictionary[MotionPrimitiveGraph, OrderedDict] = (
            weakref.WeakKeyDictionary()
        )
        self.builds = 0

    def get(self, graph: MotionPrimitiveGraph, names: tuple[str, ...]) -> T:
        per_graph = self._store.get(graph)
        if per_graph is None:
            per_graph = self._store[graph] = OrderedDict()
        entry = per_graph.get(names)
        if entry is not None:
            per_graph.move_to_end(names)
            return entry
        entry = self._build(graph, names)
        self.builds += 1
        per_graph[names] = entry
        if len(per_graph) > self.size:
            per_graph.popitem(last=False)
        return entry

    def __len__(self) -> int:
        return sum(len(v) for v in self._store.values())
