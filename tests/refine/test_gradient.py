"""The paper's per-node constrained gradient descent."""

from __future__ import annotations

import importlib
import re

import casadi as ca
import numpy as np
import pytest

from mp_ompl.errors import OutOfRangeError
from mp_ompl.path import reaches_goal
from mp_ompl.refine import GradientRefiner, NlpRefiner, require_feasible

chain_module = importlib.import_module("mp_ompl.problems.chain")


def test_local_gradient_is_the_gradient_of_the_nodes_two_costs(chain, hand_path):
    refiner = GradientRefiner()
    b = refiner.cache.get(chain.graph, tuple(s.primitive for s in hand_path))
    w, p = b.sym.pack(chain.start, hand_path)
    grad = np.asarray(b.local_grad(w, p)).reshape(-1)
    edge = ca.Function("e", [b.sym.w, b.sym.p], [b.sym.edge_costs])
    h = 1e-6
    for k, slot in enumerate(b.sym.free):
        i = slot.node
        wp, wm = w.copy(), w.copy()
        wp[k] += h
        wm[k] -= h
        ep, em = (np.asarray(edge(v, p)).reshape(-1) for v in (wp, wm))
        local = slice(i, min(i + 2, len(hand_path)))  # J(x*_{i-1}, x*_i) + J(x*_i, x*_{i+1})
        fd = (ep[local].sum() - em[local].sum()) / (2 * h)
        assert grad[k] == pytest.approx(fd, abs=1e-6)


def test_descent_reaches_the_nlp_optimum_on_the_hand_path(chain, hand_path):
    path = require_feasible(chain.graph, chain.start, hand_path)
    grad = GradientRefiner().refine(chain.graph, chain.start, path)
    nlp = NlpRefiner().refine(chain.graph, chain.start, path)
    assert grad.improved and reaches_goal(chain.graph, chain.start, grad.path.steps)
    assert grad.path.cost == pytest.approx(nlp.path.cost, abs=1e-4)


def test_descent_never_raises_the_cost_on_random_paths(chain, random_paths):
    refiner = GradientRefiner(max_sweeps=20)
    for steps in random_paths[:25]:
        path = require_feasible(chain.graph, chain.start, steps)
        out = refiner.refine(chain.graph, chain.start, path)
        assert out.path.cost <= path.cost
        assert reaches_goal(chain.graph, chain.start, out.path.steps)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"step": 0.0}, "step=0.0 not in (0, inf)"),
        ({"max_sweeps": 0}, "max_sweeps=0 not in integers >= 1"),
        ({"armijo": 1.0}, "armijo=1.0 not in (0, 1)"),
        ({"dt_tol_s": -1e-6}, "dt_tol_s=-1e-06 not in [0, inf)"),
    ],
)
def test_bad_parameters_name_the_field(kwargs, message):
    with pytest.raises(OutOfRangeError, match=re.escape(message)):
        GradientRefiner(**kwargs)
