"""One NLP per path length: the primitive of every node chosen by parameters.

:class:`SymbolicPath` builds one NLP per primitive *sequence*, and building it (the
chained CasADi expressions, then IPOPT's derivatives) costs 3-5x a solve: the first path
of each new sequence pays 50-70 ms on ``deep-16``, and a deep graph has more sequences
than can be built ahead of time (two line-ups per gate: 2^G). Here a node i of a path of
length m carries every primitive k at once, selected by a one-hot parameter σ_ik:

    x*_i = Σ_k if_else(σ_ik, x*_k(x*_{i-1}, ξ_ik, t0_i + Δt_i), 0)
    g    = if_else(σ_ik, margins_k(x*_{i-1}, ξ_ik), 0),  if_else(σ_ik, Δt_i - Δt_min_k, 0)

so one NLP serves every sequence of length m (the last node is always the goal
primitive, with ξ_d and t0_d). Inactive entries are fixed by their bounds (lbx = ubx,
which IPOPT removes) and their constraints get lbg = -inf; ``if_else`` evaluates to 0
without touching the unselected branch's value, so a primitive whose math is undefined
away from its own states (NaN) cannot poison the others. :meth:`SwitchedNlpRefiner.prepare`
builds the lengths a graph can need before the loop starts.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from mp_ompl.errors import OutOfRangeError
from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.ops import CASADI
from mp_ompl.path import Step
from mp_ompl.refine.base import Refiner
from mp_ompl.refine.cache import SequenceCache
from mp_ompl.refine.errors import SymbolicModelError
from mp_ompl.refine.nlp import CONVERGED, SOLVERS
from mp_ompl.refine.verify import VerifiedPath


class _Layout(NamedTuple):
    """Where node i's entries sit in w: ξ_ik (per primitive k), t0_i, Δt_i."""

    xi: list[list[np.ndarray]]  # [node][k] -> (a_k,) indices into w
    t0: np.ndarray  # (m,) index of t0_i (-1 for the goal node: a parameter)
    dt: np.ndarray  # (m,)


class SwitchedPath:
    """The NLP of every path of ``length`` steps through ``graph`` (see module docstring).

    Attributes:
        w, p: decision vector (n_w,) and parameters (n + (m - 1) K,): x0, then σ.
        f, g: cost Σ J and constraints (all ``>= lbg``).
        g_node, g_prim, g_kind: per entry of g, its node, primitive and "margin" | "dt".

    Raises:
        SymbolicModelError: a primitive's math fails with CasADi symbols.
        OutOfRangeError: length < 1.
    """

    def __init__(self, graph: MotionPrimitiveGraph, length: int) -> None:
        if not (isinstance(length, int) and length >= 1):
            raise OutOfRangeError("length", length, "integers >= 1")
        self.graph = graph
        self.length = m = length
        prims = graph.primitives
        n_k = len(prims)
        n = graph.state_dim
        x0 = ca.SX.sym("x0", n)
        sigma = ca.SX.sym("sigma", max(m - 1, 0) * n_k)
        w_items: list[ca.SX] = []

        def new(name: str) -> tuple[ca.SX, int]:
            s = ca.SX.sym(name)
            w_items.append(s)
            return s, len(w_items) - 1

        xi_idx: list[list[np.ndarray]] = []
        t0_idx = np.full(m, -1, dtype=int)
        dt_idx = np.zeros(m, dtype=int)
        g_items: list[ca.SX] = []
        g_node, g_prim, g_kind = [], [], []
        costs = []
        x = x0
        goal = graph.goal_index
        for i in range(m):
            last = i == m - 1
            active = [goal] if last else range(n_k)
            per_k: list[np.ndarray] = [np.zeros(0, dtype=int)] * n_k
            xis: dict[int, ca.SX] = {}
            for k in active:
                if last:
                    xis[k] = ca.DM(graph.goal_args) if prims[k].args.dim else ca.SX(0, 1)
                    continue
                syms = [new(f"n{i}_{prims[k].name}_{a}") for a in prims[k].args.names]
                per_k[k] = np.array([j for _, j in syms], dtype=int)
                xis[k] = ca.vertcat(*[s for s, _ in syms]) if syms else ca.SX(0, 1)
            xi_idx.append(per_k)
            if last:
                t0 = ca.DM(graph.goal.t0_s)
            else:
                t0, t0_idx[i] = new(f"n{i}_t0")
            dt, dt_idx[i] = new(f"n{i}_dt")
            nxt = ca.SX.zeros(n, 1)
            for k in active:
                prim = prims[k]
                try:
                    xk = ca.SX(prim.setpoint(x, xis[k], t0 + dt, CASADI))
                    margins = ca.SX(prim.safe_roa.margins(x, xis[k], CASADI))
                    dt_min = ca.SX(prim.dt_min(x, xis[k], t0, CASADI))
                except Exception as exc:  # a primitive's own math: say which one failed
                    raise SymbolicModelError(prim.name, f"{type(exc).__name__}: {exc}") from exc
                if xk.shape != (n, 1):
                    raise SymbolicModelError(prim.name, f"setpoint has shape {xk.shape}")
                on = 1.0 if last else sigma[i * n_k + k]
                rows = [margins[r] for r in range(margins.numel())] + [dt - dt_min]
                kinds = ["margin"] * margins.numel() + ["dt"]
                for expr, kind in zip(rows, kinds, strict=True):
                    g_items.append(expr if last else ca.if_else(on, expr, 0.0))
                    g_node.append(i)
                    g_prim.append(k)
                    g_kind.append(kind)
                nxt = nxt + (xk if last else ca.if_else(on, xk, ca.SX.zeros(n, 1)))
            costs.append(ca.SX(graph.cost(x, nxt, CASADI)))
            x = nxt
        self.w = ca.vertcat(*w_items)
        self.p = ca.vertcat(x0, sigma)
        self.n_w = len(w_items)
        self.f = ca.sum1(ca.vertcat(*costs))
        self.g = ca.vertcat(*g_items)
        self.g_node = np.array(g_node, dtype=int)
        self.g_prim = np.array(g_prim, dtype=int)
        self.g_kind = tuple(g_kind)
        self.layout = _Layout(xi_idx, t0_idx, dt_idx)
        self.fg = ca.Function("fg", [self.w, self.p], [self.f, self.g])

    def pack(
        self, x0: np.ndarray, steps: Sequence[Step]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(w0, p, lbw, ubw, active) for a path of this length: the path's values, the
        sequence's σ, bounds fixing every inactive entry, and which rows of g apply."""
        graph, lay = self.graph, self.layout
        n_k = len(graph.primitives)
        w0 = np.zeros(self.n_w)
        lbw = np.zeros(self.n_w)
        ubw = np.zeros(self.n_w)
        sigma = np.zeros(max(self.length - 1, 0) * n_k)
        chosen = np.array([graph.index(s.primitive) for s in steps], dtype=int)
        for i, step in enumerate(steps):
            k_i = chosen[i]
            prim = graph.primitives[k_i]
            if i < self.length - 1:
                sigma[i * n_k + k_i] = 1.0
                for k in range(n_k):
                    idx = lay.xi[i][k]
                    if not idx.size:
                        continue
                    box = graph.primitives[k].args
                    if k == k_i:
                        w0[idx] = step.args
                        lbw[idx], ubw[idx] = box.low, box.high
                    else:  # inactive: fixed anywhere inside its box
                        w0[idx] = lbw[idx] = ubw[idx] = box.low
                j = lay.t0[i]
                w0[j] = step.t0_s
                lbw[j], ubw[j] = prim.t0_range_s if prim.time_varying else (step.t0_s,) * 2
            j = lay.dt[i]
            w0[j] = step.dt_s
            # Past its sampling window a duration is a trust region in time (as NlpRefiner).
            lbw[j], ubw[j] = 0.0, step.dt_s + prim.dt_extra_max_s
        inner = self.g_node < self.length - 1  # rows of switched nodes; the rest: the goal
        active = ~inner
        active[inner] = sigma[self.g_node[inner] * n_k + self.g_prim[inner]] > 0
        p = np.concatenate([x0, sigma])
        return w0, p, lbw, ubw, active

    def unpack(self, w: np.ndarray, steps: Sequence[Step]) -> tuple[Step, ...]:
        """The steps of w for the sequence of ``steps``; ξ clipped into Ξ, Δt >= 0."""
        graph, lay = self.graph, self.layout
        out = []
        for i, step in enumerate(steps):
            k = graph.index(step.primitive)
            box = graph.primitives[k].args
            if i < self.length - 1:
                xi = np.clip(w[lay.xi[i][k]], box.low_array, box.high_array)
                args = tuple(float(v) for v in xi)
                t0 = float(w[lay.t0[i]])
            else:
                args, t0 = step.args, step.t0_s
            out.append(Step(step.primitive, args, t0, max(float(w[lay.dt[i]]), 0.0)))
        return tuple(out)


class _Built(NamedTuple):
    path: SwitchedPath
    solver: ca.Function
    tol: np.ndarray  # (n_g,)


class SwitchedNlpRefiner(Refiner):
    """Refine all nodes at once with the length-m NLP of :class:`SwitchedPath`.

    Same NLP as :class:`NlpRefiner` (cost, margins >= margin_tol, Δt - Δt_min >=
    dt_tol_s, trust region on durations, IPOPT warm-started at the path), but built once
    per path length, so any sequence of a prepared length solves without a build.

    Args:
        margin_tol, dt_tol_s: inward tolerances (state units, s).
        solver_options: extra CasADi/IPOPT options over ``SOLVERS["ipopt"]``.
        cache_size: lengths kept per graph.

    Raises:
        OutOfRangeError: a negative tolerance.
    """

    name = "nlp-switched"

    def __init__(
        self,
        *,
        margin_tol: float = 1e-6,
        dt_tol_s: float = 1e-6,
        solver_options: Mapping[str, Any] | None = None,
        cache_size: int = 64,
    ) -> None:
        for field, value in (("margin_tol", margin_tol), ("dt_tol_s", dt_tol_s)):
            if not (math.isfinite(value) and value >= 0.0):
                raise OutOfRangeError(field, value, "[0, inf)")
        self.margin_tol = float(margin_tol)
        self.dt_tol_s = float(dt_tol_s)
        # The parametric sensitivities (lam_p) are never used: skip their evaluation.
        self._options = {**SOLVERS["ipopt"][1], "calc_lam_p": False, **dict(solver_options or {})}
        self.cache = SequenceCache(self._build, cache_size)

    def _build(self, graph: MotionPrimitiveGraph, key: tuple[str, ...]) -> _Built:
        path = SwitchedPath(graph, len(key))
        nlp = {"x": path.w, "p": path.p, "f": path.f, "g": path.g}
        solver = ca.nlpsol(f"switched_{len(key)}", "ipopt", nlp, self._options)
        tol = np.array(
            [self.margin_tol if k == "margin" else self.dt_tol_s for k in path.g_kind], dtype=float
        )
        return _Built(path, solver, tol)

    @staticmethod
    def _key(length: int) -> tuple[str, ...]:
        return ("",) * length  # the cache is keyed by sequences; one key per length

    def prepare(self, graph: MotionPrimitiveGraph, lengths: Iterable[int]) -> None:
        """Build the NLPs of these path lengths now, so that the loop never builds one."""
        for m in lengths:
            self.cache.get(graph, self._key(int(m)))

    def propose(
        self, graph: MotionPrimitiveGraph, x0: np.ndarray, path: VerifiedPath
    ) -> Iterator[tuple[tuple[Step, ...], bool]]:
        b = self.cache.get(graph, self._key(len(path.steps)))
        w0, p, lbw, ubw, active = b.path.pack(x0, path.steps)
        _, g0 = b.path.fg(w0, p)
        g0 = np.asarray(g0, dtype=float).reshape(-1)
        lbg = np.where(active, np.minimum(b.tol, g0), -np.inf)
        try:
            sol = b.solver(x0=w0, p=p, lbx=lbw, ubx=ubw, lbg=lbg, ubg=np.inf)
        except RuntimeError:  # a solver failure leaves the feasible path as it is
            return
        w = np.asarray(sol["x"], dtype=float).reshape(-1)
        if not np.all(np.isfinite(w)):
            return
        converged = str(b.solver.stats().get("return_status", "")) in CONVERGED
        for alpha in (1.0, 0.5, 0.25):
            yield b.path.unpack(w0 + alpha * (w - w0), path.steps), converged and alpha == 1.0
