"""The per-graph caches of the refiners free a graph with its solvers.

A campaign builds a graph per trial; a cache that kept every graph (with its CasADi
solvers) alive would grow a long-lived worker trial after trial, until Dask paused it.
"""

from __future__ import annotations

import gc
import weakref

import pytest

from mp_ompl.problems import load_problem
from mp_ompl.refine import GradientRefiner, NlpRefiner, require_feasible
from mp_ompl.refine.cache import SequenceCache
from mp_ompl.refine.symbolic import transfer_functions


@pytest.mark.parametrize("refiner_cls", [NlpRefiner, GradientRefiner])
def test_a_refined_graph_is_freed_with_its_solvers(refiner_cls, hand_path):
    refiner = refiner_cls()
    problem = load_problem("chain")
    graph = problem.graph
    refiner.refine(graph, problem.start, require_feasible(graph, problem.start, hand_path))
    assert len(refiner.cache) == 1
    gone = weakref.ref(graph)
    del graph, problem
    gc.collect()
    assert gone() is None
    assert len(refiner.cache) == 0


def test_transfer_functions_are_built_once_per_graph_and_freed_with_it():
    graph = load_problem("chain").graph
    first = transfer_functions(graph)
    assert transfer_functions(graph) is first
    assert set(graph.names) <= set(first)
    gone = weakref.ref(graph)
    del graph
    gc.collect()
    assert gone() is None


def test_a_start_excluding_view_keeps_its_own_entries():
    graph = load_problem("chain").graph
    cache = SequenceCache(lambda g, names: (g, names), size=4)
    cache.get(graph, ("settle",))
    view = graph.excluding_at_start("settle")
    assert cache.get(view, ("settle",))[0] is view
    assert cache.builds == 2
    assert len(cache) == 2
