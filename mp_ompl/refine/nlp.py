"""Refinement as one CasADi NLP over every node's (ξ_i, t0_i, Δt_i).

    min_w   Σ_i J(x*_{i-1}, x*_i)  (+ τ Σ_i Δt_i, optional, see ``time_weight_per_s``)
    s.t.    margins of S_i(ξ_i) at x*_{i-1}          >= margin_tol
            Δt_i - Δt_min_i(x*_{i-1}, ξ_i, t0_i)      >= dt_tol_s
            ξ_i ∈ Ξ_i,  t0_i ∈ t0_range_s,  0 <= Δt_i <= Δt_i⁰ + dt_extra_max_s
            ξ_m = ξ_d,  t0_m = t0_d                   (the goal step, as parameters)

with x*_i chained symbolically (:class:`SymbolicPath`) and IPOPT warm-started from the
feasible path (its values Δt_i⁰ etc.). A duration the setpoint ignores is not a decision
variable: it is set afterwards to max(Δt_i⁰, Δt_min_i + dt_tol_s).

Inward tolerances: a solver meets constraints only to its own tolerance (IPOPT leaves
violations of ~1e-9), while the numeric re-check of the transfer functions accepts
nothing below 0. So the NLP asks for margins >= margin_tol and Δt - Δt_min >= dt_tol_s;
a constraint the warm start itself meets by less keeps the warm start's value as its
bound, so the NLP is always feasible at its initial point.

Building the NLP (symbolic chain, derivatives, solver) costs about a solve, so the solver
is cached per (graph, primitive sequence), LRU; the primitives' own CasADi math is traced
once per graph (:func:`transfer_functions`), and :meth:`NlpRefiner.prepare` does that and
any known sequences ahead of time.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.graph import MotionPrimitiveGraph
from mp_ompl.path import Step
from mp_ompl.refine.base import Refiner
from mp_ompl.refine.cache import SequenceCache
from mp_ompl.refine.symbolic import SymbolicPath, transfer_functions
from mp_ompl.refine.verify import VerifiedPath

#: Solvers: name -> (CasADi plugin, default options). "sqp" is CasADi's sqpmethod with
#: the qrqp QP solver: faster per solve than IPOPT on ``chain`` but it stalls on many of
#: its paths (benchmarks/bench_refine.py compares them), so IPOPT is the default.
SOLVERS: dict[str, tuple[str, dict[str, Any]]] = {
    "ipopt": (
        "ipopt",
        {
            "print_time": False,
            # The parametric sensitivities (lam_p, d/dp of the Lagrangian) are never used;
            # computing them differentiates the setpoints in x0, where some are not smooth
            # (the A1's land: sqrt at zero sink speed gave "NaN detected for grad_gamma_p").
            "calc_lam_p": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.tol": 1e-6,  # on the cost: ~1e-7 relative, far below what matters
            "ipopt.constr_viol_tol": 1e-9,
            # Paths with redundant nodes have whole manifolds of optima, where IPOPT
            # keeps polishing the dual error long after the cost stopped moving: stop
            # after 3 iterations in a row with a relative cost change below 1e-10.
            "ipopt.acceptable_tol": 1e-4,
            "ipopt.acceptable_iter": 3,
            "ipopt.acceptable_obj_change_tol": 1e-10,
            "ipopt.acceptable_constr_viol_tol": 1e-9,
            "ipopt.max_iter": 500,
        },
    ),
    "sqp": (
        "sqpmethod",
        {
            "print_time": False,
            "calc_lam_p": False,
            "print_header": False,
            "print_iteration": False,
            "print_status": False,
            "error_on_fail": False,
            "qpsol": "qrqp",
            "qpsol_options": {"print_iter": False, "print_header": False, "error_on_fail": False},
            "convexify_strategy": "regularize",
            "max_iter": 100,
            "tol_pr": 1e-9,
            "tol_du": 1e-9,
        },
    ),
}


#: Solver statuses that mean a local optimum was found.
CONVERGED = frozenset({"Solve_Succeeded", "Solved_To_Acceptable_Level"})


class NlpSolution(NamedTuple):
    """One NLP solve.

    Attributes:
        w0: (n_w,) the warm start; w: (n_w,) the solver's answer; p: the parameters.
        status: the solver's return status ("" when there was nothing to solve).
        iterations: solver iterations.
        sym: the sequence's :class:`SymbolicPath`.
    """

    w0: np.ndarray
    w: np.ndarray
    p: np.ndarray
    status: str
    iterations: int
    sym: SymbolicPath


class _Built(NamedTuple):
    sym: SymbolicPath
    solver: ca.Function | None  # None when w is empty
    tol: np.ndarray  # (n_g,) inward tolerance of each constraint


class NlpRefiner(Refiner):
    """Refine all nodes at once by solving the NLP above.

    Args:
        solver: ``"ipopt"`` or ``"sqp"``.
        margin_tol: inward tolerance on the margins of S (state units).
        dt_tol_s: inward tolerance on Δt >= Δt_min (s).
        time_weight_per_s: τ >= 0, a tie-breaker preferring short durations among paths
            of equal cost. It shifts the optimal Σ J by at most τ Σ Δt; 0 by default
            (it doubles IPOPT's iterations on ``chain``).
        solver_options: extra CasADi options merged over the defaults.
        cache_size: solvers kept per graph.

    Raises:
        UnknownNameError: unknown solver.
        OutOfRangeError: a negative tolerance or weight, or cache_size < 1.
    """

    name = "nlp"

    def __init__(
        self,
        solver: str = "ipopt",
        *,
        margin_tol: float = 1e-6,
        dt_tol_s: float = 1e-6,
        time_weight_per_s: float = 0.0,
        solver_options: Mapping[str, Any] | None = None,
        cache_size: int = 256,
    ) -> None:
        if solver not in SOLVERS:
            raise UnknownNameError("NLP solver", solver, SOLVERS)
        for field, value in (
            ("margin_tol", margin_tol),
            ("dt_tol_s", dt_tol_s),
            ("time_weight_per_s", time_weight_per_s),
        ):
            if not (math.isfinite(value) and value >= 0.0):
                raise OutOfRangeError(field, value, "[0, inf)")
        self.solver_name = solver
        self.margin_tol = float(margin_tol)
        self.dt_tol_s = float(dt_tol_s)
        self.time_weight_per_s = float(time_weight_per_s)
        plugin, options = SOLVERS[solver]
        self._plugin = plugin
        self._options = {**options, **dict(solver_options or {})}
        self.cache = SequenceCache(self._build, cache_size)

    def _build(self, graph: MotionPrimitiveGraph, names: tuple[str, ...]) -> _Built:
        sym = SymbolicPath(graph, names)
        if sym.n_w == 0:
            return _Built(sym, None, np.zeros(0))
        f = sym.f + self.time_weight_per_s * sym.dt_sum if self.time_weight_per_s else sym.f
        nlp = {"x": sym.w, "p": sym.p, "f": f, "g": sym.g}
        solver = ca.nlpsol(f"refine_{'_'.join(names)}", self._plugin, nlp, self._options)
        tol = np.array(
            [self.margin_tol if k == "margin" else self.dt_tol_s for k in sym.g_kind], dtype=float
        )
        return _Built(sym, solver, tol)

    def prepare(self, graph: MotionPrimitiveGraph, sequences: Iterable[Sequence[str]] = ()) -> None:
        """Build ahead of time what refining on ``graph`` needs: its primitives' CasADi
        transfer Functions (the costly part on a large model such as the A1) and the
        NLPs of ``sequences`` (primitive names, each ending with the goal primitive), so
        that no path met in the loop pays for them. Later sequences still build, cheaply
        (one inlined Function call per node, then IPOPT's derivatives).

        Raises:
            UnknownNameError: a name that is not one of the graph's primitives.
        """
        transfer_functions(graph)
        for names in sequences:
            self.cache.get(graph, tuple(graph.primitive(n).name for n in names))

    def solve(
        self, graph: MotionPrimitiveGraph, x0: np.ndarray, steps: tuple[Step, ...]
    ) -> NlpSolution:
        """Solve the NLP of ``steps``' sequence, warm-started at ``steps``."""
        b = self.cache.get(graph, tuple(s.primitive for s in steps))
        w0, p = b.sym.pack(x0, steps)
        if b.solver is None:
            return NlpSolution(w0, w0, p, "", 0, b.sym)
        _, g0 = b.sym.fg(w0, p)
        lbg = np.minimum(b.tol, np.asarray(g0, dtype=float).reshape(-1))
        ubx = b.sym.ubw.copy()
        # Past its sampling window a duration is a trust region in time: a Δt that J
        # barely depends on would otherwise wander off under IPOPT's barrier.
        ubx[b.sym.dt_index] = w0[b.sym.dt_index] + b.sym.dt_extra_s
        try:
            sol = b.solver(x0=w0, p=p, lbx=b.sym.lbw, ubx=ubx, lbg=lbg, ubg=np.inf)
        except RuntimeError as exc:  # a solver failure leaves the feasible path as it is
            return NlpSolution(w0, w0, p, f"solver_error: {exc}", 0, b.sym)
        try:
            stats = b.solver.stats()
        except RuntimeError:  # some sqpmethod configurations fail to report
            stats = {}
        w = np.asarray(sol["x"], dtype=float).reshape(-1)
        return NlpSolution(
            w0, w, p, str(stats.get("return_status", "")), int(stats.get("iter_count", 0)), b.sym
        )

    def propose(
        self, graph: MotionPrimitiveGraph, x0: np.ndarray, path: VerifiedPath
    ) -> Iterator[tuple[tuple[Step, ...], bool]]:
        """The NLP's solution, then points back along the segment to the warm start (in
        case the solution fails the numeric re-check)."""
        sol = self.solve(graph, x0, path.steps)
        if sol.sym.n_w == 0 or not np.all(np.isfinite(sol.w)):
            return
        floor = np.array([s.dt_s for s in path.steps], dtype=float)
        converged = sol.status in CONVERGED
        for alpha in (1.0, 0.5, 0.25):
            w = sol.w0 + alpha * (sol.w - sol.w0)
            yield sol.sym.unpack(w, sol.p, floor, self.dt_tol_s), converged and alpha == 1.0
