"""Motion primitives (Definition 1) and their transfer functions (Definition 2).

A primitive is the tuple (Ξ, x*, k, Ω, C, S): the argument box, the setpoint, an optional
control law, the region of attraction, the safe set and the estimate of the safe region of
attraction. Its transfer function

    F(x0, ξ, t0, Δt) = x*(x0, ξ, t0 + Δt)   if x0 ∈ S(ξ) and Δt >= Δt_min(x0, ξ, t0)
                       x0                    otherwise

abstracts its closed loop. Subclasses write the setpoint once against ``ops`` (see
:mod:`mp_ompl.ops`); the same code runs in NumPy for planning and in CasADi for refinement.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from mp_ompl.arguments import EMPTY, ArgumentBox
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.errors import MalformedArrayError, OutOfRangeError, UnavailableError
from mp_ompl.ops import NUMPY, Ops, Scalar, Vector
from mp_ompl.sets.base import StateSet
from mp_ompl.tube import ExitTube
from mp_ompl.validation import check_finite_scalar, check_state


class MotionPrimitive(ABC):
    """Base class of motion primitives over a state x ∈ R^n.

    Args:
        name: unique within a graph.
        state_dim: n.
        args: Ξ (``EMPTY`` for none).
        safe_set: C(ξ).
        safe_roa: S(ξ), the estimate of the safe region of attraction (⊆ C ∩ Ω).
        roa: Ω(ξ); defaults to ``safe_roa``, an inner estimate.
        convergence: the closed loop's exponential convergence (gives Δt_min).
        t0_range_s: [t_min, t_max] of the initial time t0 (s); (0, 0) for a setpoint that
            does not depend on time.
        dt_extra_max_s: Δt is sampled in [Δt_min, Δt_min + dt_extra_max_s] (s).
        deviation_weights: per-coordinate weights of the deviation norm d = ||W (x0 - x*)||
            used by Δt_min (None: all 1; 0 ignores a coordinate, e.g. a position that the
            primitive does not regulate).
        exit_tube: how far the robot leaves this primitive's x* after Δt_min, in the
            features of the S it hands over to (:mod:`mp_ompl.tube`); None: the next S is
            tested at x* alone (the paper's point-wise composition).

    Raises:
        OutOfRangeError: a malformed parameter (named in the message).
    """

    def __init__(
        self,
        name: str,
        state_dim: int,
        args: ArgumentBox = EMPTY,
        *,
        safe_set: StateSet,
        safe_roa: StateSet,
        roa: StateSet | None = None,
        convergence: ExponentialConvergence | None = None,
        t0_range_s: tuple[float, float] = (0.0, 0.0),
        dt_extra_max_s: float = 1.0,
        deviation_weights: Sequence[float] | None = None,
        exit_tube: ExitTube | None = None,
    ) -> None:
        if not isinstance(name, str) or not name:
            raise OutOfRangeError("primitive name", name, "non-empty strings")
        if not isinstance(state_dim, int) or state_dim < 1:
            raise OutOfRangeError(f"{name}: state_dim", state_dim, "integers >= 1")
        if not isinstance(args, ArgumentBox):
            raise OutOfRangeError(f"{name}: args", type(args).__name__, "ArgumentBox")
        t_lo = check_finite_scalar(f"{name}: t0_range_s[0]", t0_range_s[0], 0.0, math.inf)
        t_hi = check_finite_scalar(f"{name}: t0_range_s[1]", t0_range_s[1], t_lo, math.inf)
        self.name = name
        self.state_dim = state_dim
        self.args = args
        self.safe_set = safe_set
        self.safe_roa = safe_roa
        self.roa = safe_roa if roa is None else roa
        self.convergence = convergence or ExponentialConvergence()
        self.t0_range_s = (t_lo, t_hi)
        self.dt_extra_max_s = check_finite_scalar(
            f"{name}: dt_extra_max_s", dt_extra_max_s, 0.0, math.inf
        )
        if deviation_weights is None:
            self.deviation_weights = np.ones(state_dim)
        else:
            w = np.asarray(deviation_weights, dtype=float)
            if w.shape != (state_dim,) or not np.all(np.isfinite(w)) or np.any(w < 0):
                raise OutOfRangeError(
                    f"{name}: deviation_weights", deviation_weights, f"({state_dim},) >= 0"
                )
            self.deviation_weights = w
        self._w_sq = self.deviation_weights**2
        if exit_tube is not None and not isinstance(exit_tube, ExitTube):
            raise OutOfRangeError(
                f"{name}: exit_tube", type(exit_tube).__name__, "ExitTube or None"
            )
        self.exit_tube = exit_tube

    # -- Definition 1 ---------------------------------------------------------------------

    @abstractmethod
    def setpoint(self, x0: Vector, xi: Vector, t: Scalar, ops: Ops = NUMPY) -> Vector:
        """x*(x0, ξ, t) (n,): the desired state at primitive time t (s), either backend."""

    @property
    def time_varying(self) -> bool:
        """Whether t0 is sampled (the setpoint depends on time)."""
        return self.t0_range_s[1] > self.t0_range_s[0]

    def make_controller(self, **options: object) -> object:
        """A fresh instance of this primitive's control law k(x, ξ, t), for execution.

        Planning needs none: robot packages override this (e.g. ``control.primitives``).

        Raises:
            UnavailableError: this primitive has no control law.
        """
        raise UnavailableError(f"{self.name} control law", "the primitive defines none")

    # -- Proposition 1 ----------------------------------------------------------------------

    def deviation_sq(self, x0: Vector, xi: Vector, t0: Scalar, ops: Ops = NUMPY) -> Scalar:
        """d² = ||W (x0 - x*(x0, ξ, t0))||², the initial tracking error squared."""
        e = x0 - self.setpoint(x0, xi, t0, ops)
        if ops.symbolic:
            return ops.dot(self._w_sq, e * e)
        return float(e.dot(self._w_sq * e))

    def dead_time_s(self, x0: Vector, xi: Vector, t0: Scalar = 0.0, ops: Ops = NUMPY) -> Scalar:
        """Time (s) after t0 before the closed loop can act on its error: the envelope of
        Proposition 1 holds from t0 + dead time (a flight before touchdown, say). 0 here;
        overriding it sets :attr:`has_dead_time`."""
        return 0.0

    #: Whether the class overrides :meth:`dead_time_s` (then it is part of Δt_min, and
    #: identification fits the envelope from t0 + dead time); set per class, never by hand.
    has_dead_time: bool = False

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        cls.has_dead_time = cls.dead_time_s is not MotionPrimitive.dead_time_s

    def dead_time_bound_s(self, low: np.ndarray, high: np.ndarray) -> float:
        """An upper bound (s) on :meth:`dead_time_s` over the state box [low, high] (n,)
        (the planner's bound on useful Δt); 0 here."""
        return 0.0

    def dt_min(self, x0: Vector, xi: Vector, t0: Scalar = 0.0, ops: Ops = NUMPY) -> Scalar:
        """Δt_min(x0, ξ, t0) (s) of Proposition 1 (smooth bound, see ExponentialConvergence),
        after the dead time."""
        conv = self.convergence.dt_min_from_sq(self.deviation_sq(x0, xi, t0, ops), ops)
        if not self.has_dead_time:
            return conv
        return self.dead_time_s(x0, xi, t0, ops) + conv

    # -- Batched evaluation (the planner's inner loop) ------------------------------------

    def setpoint_batch(self, x0: np.ndarray, xi: np.ndarray, t: np.ndarray) -> np.ndarray:
        """x*(x0_i, ξ_i, t_i) (B, n) for B candidates: x0 (B, n), ξ (B, a), t (B,) (s).

        Row i equals ``setpoint(x0[i], xi[i], t[i])`` (to rounding): the ``ops`` code runs
        once on columns (:mod:`mp_ompl.sets.batch`), or row by row if it leaves ``ops``.
        """
        return self._batched(self.setpoint, "_batch_ok", x0, xi, t, self.state_dim)

    def _batched(
        self, fn, flag: str, x0: np.ndarray, xi: np.ndarray, t: np.ndarray, width: int
    ) -> np.ndarray:
        """``fn(x0, ξ, t[, ops])`` on B rows (B, width): once on columns in the BATCH
        backend, or row by row when that failed before; the attribute ``flag`` remembers
        which (None: not tried yet, and the first call is checked against the rows)."""
        from mp_ompl.sets.batch import BATCH, call_batched

        rows = x0.shape[0]
        known = getattr(self, flag)
        if known is False:
            out = np.empty((rows, width))
            for i in range(rows):
                out[i] = fn(x0[i], xi[i], float(t[i]))
            return out
        out, ok = call_batched(
            lambda: fn(x0.T, xi.T, t, BATCH),
            lambda i: fn(x0[i], xi[i], float(t[i])),
            rows,
            width,
            check=known is None,
        )
        setattr(self, flag, ok)
        return out

    def dt_min_batch(self, x0: np.ndarray, xi: np.ndarray, t0: np.ndarray) -> np.ndarray:
        """Δt_min (B,) (s) of B candidates (see :meth:`setpoint_batch` for the shapes)."""
        e = x0 - self.setpoint_batch(x0, xi, t0)
        conv = self.convergence.dt_min_from_sq_batch((e * e) @ self._w_sq)
        if not self.has_dead_time:
            return conv
        return self.dead_time_batch(x0, xi, t0) + conv

    def dead_time_batch(self, x0: np.ndarray, xi: np.ndarray, t0: np.ndarray) -> np.ndarray:
        """:meth:`dead_time_s` (B,) (s) of B candidates (shapes as :meth:`setpoint_batch`)."""
        return self._batched(self.dead_time_s, "_dead_batch_ok", x0, xi, t0, 1)[:, 0]

    #: Whether ``setpoint`` (``dead_time_s``) ran vectorised last time (None: not tried yet).
    _batch_ok: bool | None = None
    _dead_batch_ok: bool | None = None

    @property
    def setpoint_batches(self) -> bool:
        """False once a :meth:`setpoint_batch` call found that ``setpoint`` does not run
        on columns (its rows are then computed one by one); True before the first call."""
        return self._batch_ok is not False

    # -- Definition 2 -----------------------------------------------------------------------

    def try_transfer(
        self,
        x0: np.ndarray,
        xi: np.ndarray,
        t0: float,
        dt: float,
        entry: StateSet | None = None,
    ) -> np.ndarray | None:
        """x*(x0, ξ, t0 + Δt) when the transfer applies, else None. Unchecked (hot path).

        ``entry``: the set x0 must lie in, when x0 is another primitive's prediction (S
        robust to that primitive's exit tube, :meth:`MotionPrimitiveGraph.entry_set`);
        None: S."""
        if not (self.safe_roa if entry is None else entry).contains(x0, xi):
            return None
        if dt < self.dt_min(x0, xi, t0):
            return None
        return self.setpoint(x0, xi, t0 + dt)

    def transfer(self, x0: object, xi: npt.ArrayLike, t0_s: float, dt_s: float) -> np.ndarray:
        """F(x0, ξ, t0, Δt) (n,) of Definition 2, with its inputs checked.

        Raises:
            MalformedArrayError: x0 malformed or not finite, or the setpoint not finite.
            ArgumentOutOfRangeError: ξ not in Ξ (wrong count: the box's own error).
            OutOfRangeError: t0 or Δt negative or not finite.
        """
        x = check_state(x0, self.state_dim, f"{self.name}: x0")
        arg = self.args.check(xi, self.name)
        t0 = check_finite_scalar(f"{self.name}: t0_s", t0_s, 0.0, math.inf)
        dt = check_finite_scalar(f"{self.name}: dt_s", dt_s, 0.0, math.inf)
        out = self.try_transfer(x, arg, t0, dt)
        if out is None:
            return x
        if not np.all(np.isfinite(out)):
            raise MalformedArrayError(f"{self.name}.setpoint", out, "finite values")
        return out

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, n={self.state_dim}, args={self.args.names})"
