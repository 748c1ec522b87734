"""The paper's per-node constrained gradient descent (Section III-B), for comparison.

Node i's local cost is J_i = J(x*_{i-1}, x*_i) + J(x*_i, x*_{i+1}), and its gradient with
respect to the node's free (ξ_i, t0_i, Δt_i) is

    ∇J_i = (∂J(x*_{i-1}, x*_i)/∂x*_i + ∂J(x*_i, x*_{i+1})/∂x*_i) ∂x*_i/∂(ξ_i, t0_i, Δt_i)

which CasADi gives by differentiating the chained setpoints (x*_{i+1} is the next node's
setpoint of x*_i, so its dependence on x*_i is included; later nodes are not). Nodes are
visited in turn; each takes a projected step (onto Ξ_i, t0_range_s, and Δt_i >=
Δt_min_i + dt_tol_s) with a backtracking line search that rejects any step leaving the
constraints of the whole path (every later margin and duration) or not lowering the total
cost by the Armijo fraction. Sweeps repeat until one lowers the cost by less than
``min_decrease``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import NamedTuple

import casadi as ca
import numpy as np

from mp_ompl.errors import OutOfRangeError
from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.path import Step
from mp_ompl.refine.base import Refiner
from mp_ompl.refine.cache import SequenceCache
from mp_ompl.refine.symbolic import SymbolicPath
from mp_ompl.refine.verify import VerifiedPath


class _Built(NamedTuple):
    sym: SymbolicPath
    local_grad: ca.Function | None  # (w, p) -> (n_w,): ∂J_{node(k)}/∂w_k
    nodes: tuple[np.ndarray, ...]  # per step, its indices into w (may be empty)
    dt_of_node: np.ndarray  # (m,) index into w of each step's Δt, -1 if not free
    tol: np.ndarray  # (n_g,) inward tolerance of each constraint


class GradientRefiner(Refiner):
    """Per-node projected gradient descent with a feasibility-keeping line search.

    Args:
        step: initial step length per node (in the units of its variables).
        max_sweeps: sweeps over all nodes at most.
        max_backtracks: halvings of the step before a node is left alone in a sweep.
        armijo: sufficient-decrease fraction c1 in (0, 1).
        min_decrease: a sweep that lowers the cost by less ends the descent.
        margin_tol, dt_tol_s: inward tolerances as in :class:`NlpRefiner`.

    Raises:
        OutOfRangeError: a parameter out of its range (named in the message).
    """

    name = "gradient"

    def __init__(
        self,
        *,
        step: float = 0.1,
        max_sweeps: int = 100,
        max_backtracks: int = 20,
        armijo: float = 1e-4,
        min_decrease: float = 1e-9,
        margin_tol: float = 1e-6,
        dt_tol_s: float = 1e-6,
        cache_size: int = 256,
    ) -> None:
        for field, value in (("step", step), ("min_decrease", min_decrease)):
            if not (math.isfinite(value) and value > 0.0):
                raise OutOfRangeError(field, value, "(0, inf)")
        for field, value in (("margin_tol", margin_tol), ("dt_tol_s", dt_tol_s)):
            if not (math.isfinite(value) and value >= 0.0):
                raise OutOfRangeError(field, value, "[0, inf)")
        for field, value in (("max_sweeps", max_sweeps), ("max_backtracks", max_backtracks)):
            if not (isinstance(value, int) and value >= 1):
                raise OutOfRangeError(field, value, "integers >= 1")
        if not (0.0 < armijo < 1.0):
            raise OutOfRangeError("armijo", armijo, "(0, 1)")
        self.step = float(step)
        self.max_sweeps = max_sweeps
        self.max_backtracks = max_backtracks
        self.armijo = float(armijo)
        self.min_decrease = float(min_decrease)
        self.margin_tol = float(margin_tol)
        self.dt_tol_s = float(dt_tol_s)
        self.cache = SequenceCache(self._build, cache_size)
        #: Sweeps of the last descent (diagnostics).
        self.last_sweeps = 0
        #: Whether the last descent stopped on ``min_decrease`` (not on max_sweeps).
        self.last_converged = True

    def _build(self, graph: MotionPrimitiveGraph, names: tuple[str, ...]) -> _Built:
        sym = SymbolicPath(graph, names)
        m = len(names)
        nodes = tuple(sym.free_of_node(i) for i in range(m))
        dt_of_node = np.full(m, -1, dtype=int)
        for k in sym.dt_index:
            dt_of_node[sym.free[k].node] = k
        tol = np.array(
            [self.margin_tol if k == "margin" else self.dt_tol_s for k in sym.g_kind], dtype=float
        )
        if sym.n_w == 0:
            return _Built(sym, None, nodes, dt_of_node, tol)
        parts = [ca.SX(0, 1)] * m
        for i, idx in enumerate(nodes):
            if idx.size == 0:
                continue
            local = sym.edge_costs[i] + (sym.edge_costs[i + 1] if i + 1 < m else 0.0)
            grad = ca.gradient(local, sym.w)
            parts[i] = ca.vertcat(*[grad[int(k)] for k in idx])
        # Entries of w are ordered by node, so stacking the nodes' parts lines up with w.
        local_grad = ca.Function("local_grad", [sym.w, sym.p], [ca.vertcat(*parts)])
        return _Built(sym, local_grad, nodes, dt_of_node, tol)

    def descend(
        self, graph: MotionPrimitiveGraph, x0: np.ndarray, steps: tuple[Step, ...]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, _Built]:
        """Run the descent from ``steps``; returns (w0, w, p, built)."""
        b = self.cache.get(graph, tuple(s.primitive for s in steps))
        sym = b.sym
        w0, p = sym.pack(x0, steps)
        self.last_sweeps = 0
        self.last_converged = True
        if b.local_grad is None:
            return w0, w0, p, b
        f0, g0 = sym.fg(w0, p)
        lbg = np.minimum(b.tol, np.asarray(g0, dtype=float).reshape(-1))
        w = w0.copy()
        f = float(f0)
        eta = np.full(len(steps), self.step)
        for sweep in range(self.max_sweeps):
            f_start = f
            for i, idx in enumerate(b.nodes):
                if idx.size == 0:
                    continue
                grad = np.asarray(b.local_grad(w, p), dtype=float).reshape(-1)[idx]
                if not np.any(grad):
                    continue
                for _ in range(self.max_backtracks):
                    trial = w.copy()
                    trial[idx] = np.clip(w[idx] - eta[i] * grad, sym.lbw[idx], sym.ubw[idx])
                    k = b.dt_of_node[i]
                    if k >= 0:  # project Δt_i onto Δt_i >= Δt_min_i(x*_{i-1}, ξ_i, t0_i)
                        dt_min = float(sym.dt_min_fn(trial, p)[i])
                        trial[k] = max(trial[k], dt_min + self.dt_tol_s)
                    decrease = float(grad @ (trial[idx] - w[idx]))
                    if decrease >= 0.0:  # the projection left no descent
                        eta[i] *= 0.5
                        continue
                    f_trial, g_trial = sym.fg(trial, p)
                    f_trial = float(f_trial)
                    feasible = np.all(np.asarray(g_trial, dtype=float).reshape(-1) >= lbg)
                    if feasible and f_trial <= f + self.armijo * decrease:
                        w, f = trial, f_trial
                        eta[i] *= 2.0
                        break
                    eta[i] *= 0.5
            self.last_sweeps = sweep + 1
            if f_start - f < self.min_decrease:
                break
        else:
            self.last_converged = False
        return w0, w, p, b

    def propose(
        self, graph: MotionPrimitiveGraph, x0: np.ndarray, path: VerifiedPath
    ) -> Iterator[tuple[tuple[Step, ...], bool]]:
        """The descent's end point (its constraints hold with the inward tolerances)."""
        w0, w, p, b = self.descend(graph, x0, path.steps)
        if np.array_equal(w, w0):
            return
        floor = np.array([s.dt_s for s in path.steps], dtype=float)
        yield b.sym.unpack(w, p, floor, self.dt_tol_s), self.last_converged
