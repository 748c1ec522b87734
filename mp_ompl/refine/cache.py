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
    ``size`` results per graph; a graph's entries go when the graph is garbage collected
    (they are kept in :meth:`MotionPrimitiveGraph.memo`, since they refer to the graph).

    Raises:
        OutOfRangeError: size < 1.
    """

    def __init__(self, build: Callable[[MotionPrimitiveGraph, tuple[str, ...]], T], size: int):
        if not (isinstance(size, int) and size >= 1):
            raise OutOfRangeError("cache size", size, "integers >= 1")
        self._build = build
        self.size = size
        self._graphs: weakref.WeakSet[MotionPrimitiveGraph] = weakref.WeakSet()
        self.builds = 0

    def _per_graph(self, graph: MotionPrimitiveGraph) -> OrderedDict:
        memo = graph.memo(self)
        per_graph = memo.get("sequences")
        if per_graph is None:
            per_graph = memo["sequences"] = OrderedDict()
            self._graphs.add(graph)
        return per_graph

    def get(self, graph: MotionPrimitiveGraph, names: tuple[str, ...]) -> T:
        per_graph = self._per_graph(graph)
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
        return sum(len(g.memo(self).get("sequences", ())) for g in list(self._graphs))
