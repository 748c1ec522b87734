"""A fixed primitive sequence as CasADi expressions: the chained setpoints of the Remark.

For the sequence P_1 ... P_m (P_m the goal primitive) the states are

    x*_0 = x0,    x*_i = x*_i(x*_{i-1}, ξ_i, t0_i + Δt_i)

built by calling each primitive's ``setpoint`` with CasADi symbols (``ops=CASADI``), so
cost, constraints and their derivatives come from the same code the planner runs in
NumPy. Every node contributes its free entries of (ξ_i, t0_i, Δt_i) to the decision
vector w; the rest (x0, the goal's ξ_d and t0_d, ξ entries with a degenerate interval,
the t0 of time-invariant primitives) are parameters p, so one build serves every start
state and every path of the same sequence. A duration the node's setpoint does not
depend on (a time-invariant setpoint) enters nothing but its own Δt_i >= Δt_min_i, so it
is not a variable either: :meth:`SymbolicPath.unpack` sets it in closed form.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import casadi as ca
import numpy as np

from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.ops import CASADI
from mp_ompl.path import Step
from mp_ompl.refine.errors import SymbolicModelError


class Slot(NamedTuple):
    """Where one scalar of w or p lives in a path.

    Attributes:
        node: the step index.
        kind: ``"xi"``, ``"t0"`` or ``"dt"``.
        index: the argument index for ``"xi"``, else 0.
    """

    node: int
    kind: str
    # The field name is the API; it shadows tuple.index(), which nothing here calls.
    index: int  # type: ignore[assignment]


class SymbolicPath:
    """Decision vector, parameters, chained states, cost and constraints of a sequence.

    Attributes:
        names: the primitive sequence (the last one is the goal primitive).
        w: (n_w, 1) SX decision vector; ``free`` says which (node, kind) each entry is.
        p: (n + n_fixed, 1) SX parameters: x0 then the ``fixed`` entries.
        lbw, ubw: (n_w,) bounds of w: Ξ for ξ, t0_range_s for t0, [0, inf) for Δt (s).
        dt_derived: (m,) whether step i's Δt is left out of w: its setpoint does not
            depend on it, so it only has to meet Δt_i >= Δt_min_i (set by ``unpack``).
        dt_index: indices into w of the durations in it.
        dt_extra_s: the ``dt_extra_max_s`` (s) of those steps' primitives.
        f: Σ_i J(x*_{i-1}, x*_i) (scalar SX).
        edge_costs: (m,) SX, J of each step.
        dt_sum: Σ_i Δt_i (s), over the free durations.
        g: (n_g, 1) SX constraints, all ``>= 0`` when feasible: each step's margins of
            S_i(ξ_i) at x*_{i-1}, and Δt_i - Δt_min_i(x*_{i-1}, ξ_i, t0_i). Entries that do
            not depend on w (e.g. the first step's S at x0) are left out: they hold for
            any w once they hold for the path being refined.
        g_kind: (n_g,) ``"margin"`` or ``"dt"`` per entry of g; ``g_node`` its step.
        states: (n, m + 1) SX, x*_0 ... x*_m.

    Raises:
        SymbolicModelError: a primitive's math fails with CasADi symbols, or its setpoint
            does not have shape (n,).
    """

    def __init__(self, graph: MotionPrimitiveGraph, names: Sequence[str]) -> None:
        self.graph = graph
        self.names = tuple(names)
        n = graph.state_dim
        m = len(self.names)
        x0 = ca.SX.sym("x0", n)
        # (symbol, slot, bounds or None for a parameter), in path order
        entries: list[tuple[ca.SX, Slot, tuple[float, float] | None]] = []
        nodes = []
        for i, name in enumerate(self.names):
            prim = graph.primitive(name)
            goal = i == m - 1
            xi_items = []
            for j in range(prim.args.dim):
                lo, hi = prim.args.low[j], prim.args.high[j]
                sym = ca.SX.sym(f"{name}{i}_{prim.args.names[j]}")
                entries.append((sym, Slot(i, "xi", j), None if goal or lo == hi else (lo, hi)))
                xi_items.append(sym)
            xi = ca.vertcat(*xi_items) if xi_items else ca.SX(0, 1)
            t0 = ca.SX.sym(f"{name}{i}_t0")
            t0_free = prim.time_varying and not goal
            entries.append((t0, Slot(i, "t0", 0), prim.t0_range_s if t0_free else None))
            dt = ca.SX.sym(f"{name}{i}_dt")
            entries.append((dt, Slot(i, "dt", 0), (0.0, math.inf)))
            nodes.append((prim, xi, t0, dt))

        x = x0
        states = [x0]
        edge_costs, dt_mins = [], []
        g_all: list[tuple[ca.SX, str, int]] = []  # (expression, kind, node)
        self.dt_derived = np.zeros(m, dtype=bool)
        transfers = transfer_functions(graph)
        for i, (prim, xi, t0, dt) in enumerate(nodes):
            # One call of the primitive's CasADi Function, inlined into this SX graph: the
            # primitive's Python math ran once per graph, not once per node and sequence.
            margins, dt_min, nxt, cost = transfers[prim.name].call([x, xi, t0, dt])
            if i and (self.names[i - 1], prim.name) in transfers:
                # x is step i-1's prediction: it enters S robust to that step's exit tube.
                margins = transfers[(self.names[i - 1], prim.name)].call([x, xi])[0]
            g_all.extend((margins[k], "margin", i) for k in range(margins.numel()))
            # A duration the setpoint ignores only has to satisfy its own Δt >= Δt_min:
            # it leaves the NLP and is set in closed form afterwards (see unpack).
            self.dt_derived[i] = not ca.depends_on(nxt, dt)
            if not self.dt_derived[i]:
                g_all.append((dt - dt_min, "dt", i))
            dt_mins.append(dt_min)
            edge_costs.append(cost)
            states.append(nxt)
            x = nxt

        derived = {i for i in range(m) if self.dt_derived[i]}
        free = [
            e
            for e in entries
            if e[2] is not None and not (e[1].kind == "dt" and e[1].node in derived)
        ]
        fixed = [e for e in entries if e[2] is None]
        self.free = [e[1] for e in free]
        self.fixed = [e[1] for e in fixed]
        self.w = ca.vertcat(*[e[0] for e in free]) if free else ca.SX(0, 1)
        self.p = ca.vertcat(x0, *[e[0] for e in fixed])
        self.n_w = len(free)
        bounds = [e[2] for e in free if e[2] is not None]  # (all of them: free means bounded)
        self.lbw = np.array([b[0] for b in bounds], dtype=float)
        self.ubw = np.array([b[1] for b in bounds], dtype=float)
        self.dt_index = np.array([k for k, s in enumerate(self.free) if s.kind == "dt"], dtype=int)
        self.dt_extra_s = np.array(
            [nodes[self.free[k].node][0].dt_extra_max_s for k in self.dt_index], dtype=float
        )

        keep = [e for e in g_all if ca.depends_on(e[0], self.w)]
        self.g = ca.vertcat(*[e[0] for e in keep]) if keep else ca.SX(0, 1)
        self.g_kind = tuple(e[1] for e in keep)
        self.g_node = np.array([e[2] for e in keep], dtype=int)
        self.n_g = len(keep)
        self.edge_costs = ca.vertcat(*edge_costs)
        self.f = ca.sum1(self.edge_costs)
        self.dt_sum = ca.sum1(ca.vertcat(*[self.w[int(k)] for k in self.dt_index]))
        self.states = ca.horzcat(*states)
        self.fg = ca.Function("fg", [self.w, self.p], [self.f, self.g])
        self.dt_min_fn = ca.Function("dt_min", [self.w, self.p], [ca.vertcat(*dt_mins)])

    def pack(self, x0: np.ndarray, steps: Sequence[Step]) -> tuple[np.ndarray, np.ndarray]:
        """(w, p) of a path of this sequence from x0."""
        values = [_slot_values(steps, s) for s in self.free]
        fixed = [_slot_values(steps, s) for s in self.fixed]
        return np.array(values, dtype=float), np.concatenate([x0, np.array(fixed, dtype=float)])

    def unpack(
        self, w: np.ndarray, p: np.ndarray, dt_floor_s: np.ndarray, dt_tol_s: float = 0.0
    ) -> tuple[Step, ...]:
        """The steps of (w, p).

        A duration outside the NLP (``dt_derived``) becomes max(dt_floor_s[i],
        Δt_min_i + dt_tol_s): the warm start's value, unless the new arguments need longer.
        ξ is kept inside Ξ exactly (a solver's bound handling may leave it 1 ulp outside)
        and durations >= 0.
        """
        n = self.graph.state_dim
        xi = [np.zeros(self.graph.primitive(name).args.dim) for name in self.names]
        t0 = np.zeros(len(self.names))
        dt = np.zeros(len(self.names))
        for slots, values in ((self.free, w), (self.fixed, p[n:])):
            for s, v in zip(slots, values, strict=True):
                if s.kind == "xi":
                    xi[s.node][s.index] = v
                elif s.kind == "t0":
                    t0[s.node] = v
                else:
                    dt[s.node] = v
        if self.dt_derived.any():
            dt_min = np.asarray(self.dt_min_fn(w, p), dtype=float).reshape(-1)
            need = np.maximum(dt_floor_s, dt_min + dt_tol_s)
            dt = np.where(self.dt_derived, need, dt)
        steps = []
        for i, name in enumerate(self.names):
            box = self.graph.primitive(name).args
            a = np.clip(xi[i], box.low_array, box.high_array)
            steps.append(
                Step(name, tuple(float(v) for v in a), float(t0[i]), max(float(dt[i]), 0.0))
            )
        return tuple(steps)

    def free_of_node(self, node: int) -> np.ndarray:
        """Indices into w of node ``node``'s free (ξ, t0, Δt) entries."""
        return np.array([k for k, s in enumerate(self.free) if s.node == node], dtype=int)


def transfer_functions(graph: MotionPrimitiveGraph) -> dict:
    """Per primitive, the SX Function (x (n), ξ (a), t0, Δt) -> (margins of S at x,
    Δt_min, x* at t0 + Δt, J(x, x*)), built once per graph (kept while it lives); and per
    pair (before, primitive) whose entry set differs from S (an exit tube), keyed by the
    two names, (x, ξ) -> the margins of that entry set.

    Raises:
        SymbolicModelError: a primitive's math fails with CasADi symbols, or its setpoint
            does not have shape (n,).
    """
    memo = graph.memo(transfer_functions)
    if memo:
        return memo
    n = graph.state_dim
    built: dict[str | tuple[str, str], ca.Function] = {}
    for prim in graph.primitives:
        x = ca.SX.sym("x", n)
        xi = ca.SX.sym("xi", prim.args.dim)
        t0 = ca.SX.sym("t0")
        dt = ca.SX.sym("dt")
        try:
            margins = ca.SX(prim.safe_roa.margins(x, xi, CASADI))
            dt_min = ca.SX(prim.dt_min(x, xi, t0, CASADI))
            nxt = ca.SX(prim.setpoint(x, xi, t0 + dt, CASADI))
            cost = ca.SX(graph.cost(x, nxt, CASADI))
        except Exception as exc:  # a primitive's own math: report which one failed
            raise SymbolicModelError(prim.name, f"{type(exc).__name__}: {exc}") from exc
        if nxt.shape != (n, 1):
            raise SymbolicModelError(prim.name, f"setpoint has shape {nxt.shape}, not ({n},)")
        if margins.shape[1] != 1:
            margins = ca.vec(margins)
        built[prim.name] = ca.Function(
            f"transfer_{prim.name}", [x, xi, t0, dt], [margins, dt_min, nxt, cost]
        )
        j = graph.index(prim.name)
        for k, before in enumerate(graph.primitives):
            entry = graph.entry_set(j, k)
            if entry is prim.safe_roa:
                continue
            try:
                robust = ca.SX(entry.margins(x, xi, CASADI))
            except Exception as exc:
                raise SymbolicModelError(prim.name, f"{type(exc).__name__}: {exc}") from exc
            built[(before.name, prim.name)] = ca.Function(
                f"entry_{before.name}_{prim.name}", [x, xi], [ca.vec(robust)]
            )
    memo.update(built)
    return memo


def _slot_values(steps: Sequence[Step], slot: Slot) -> float:
    step = steps[slot.node]
    if slot.kind == "xi":
        return float(step.args[slot.index])
    return float(step.t0_s if slot.kind == "t0" else step.dt_s)
