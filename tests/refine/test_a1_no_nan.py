"""The NLP of the A1's land -> walk path evaluates no NaN derivative.

Land's touchdown time sqrt(vz0² + 2 g drop) (control/plans.py) is not smooth in x0 at
zero sink speed: differentiating it there (as the parametric sensitivities would) makes
CasADi print "NaN detected for output grad_gamma_p". The refiner does not compute those
sensitivities and the square root is smoothed. The path starts airborne at rest, zero sink
speed, the point where the term is not smooth.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("mujoco")


def _a1_graph():
    path = Path(__file__).parents[1] / "integration" / "test_a1_graph.py"
    spec = importlib.util.spec_from_file_location("_a1_graph_for_refine", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module.quadruped_graph()


def test_land_walk_refines_without_nan(capfd):
    from mp_ompl.ompl import plan
    from mp_ompl.refine import NlpRefiner, postprocess
    from sim import initial_state

    graph = _a1_graph()
    s = initial_state("airborne")
    x0 = np.concatenate([s.q, s.v])
    refiner = NlpRefiner()
    refiner.prepare(graph, [("land", "walk")])
    for seed in range(2):
        result = plan(graph, x0, seed=seed, time_limit_s=2.0)
        assert result.status == "exact"
        out = postprocess(graph, x0, result.steps, refine=refiner, prune=True)
        assert np.all(np.isfinite(out.states))
    printed = capfd.readouterr()
    assert "NaN" not in printed.out + printed.err
