"""Base class of the state sets a motion primitive carries: C, Ω and the safe RoA S."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np

from mp_ompl.ops import NUMPY, Ops, Vector

if TYPE_CHECKING:
    from mp_ompl.tube import ExitTube


class StateSet(ABC):
    """A set of states x (n,) that may depend on the primitive's arguments ξ (a,).

    Membership is given by a vector of margins, each a smooth function of (x, ξ) that is
    >= 0 inside the set and < 0 outside; the set is their intersection. Smooth margins
    let the refinement NLP use them as constraints ``margins(x, ξ) >= 0``.
    """

    #: Number of entries of :meth:`margins`.
    n_margins: int

    @abstractmethod
    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        """Signed margins (n_margins,): all >= 0 exactly when x is in the set."""

    def margin(self, x: np.ndarray, xi: np.ndarray) -> float:
        """Smallest margin (numeric); ``+inf`` for a set without constraints."""
        if self.n_margins == 0:
            return float("inf")
        return float(np.min(self.margins(x, xi)))

    def margins_batch(self, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """Margins (B, n_margins) of B candidates: states x (B, n), arguments ξ (B, a).

        Row i equals ``margins(x[i], xi[i])`` (to rounding). Runs the ``margins`` code once
        on columns (:mod:`mp_ompl.sets.batch`), or loops when that code leaves ``ops``.
        """
        from mp_ompl.sets.batch import BATCH, call_batched

        rows = x.shape[0]
        if self.n_margins == 0:
            return np.empty((rows, 0))
        if self._batch_ok is False:  # this set's code is known not to vectorise
            return _loop(self, x, xi)
        out, ok = call_batched(
            lambda: self.margins(x.T, xi.T, BATCH),
            lambda i: self.margins(x[i], xi[i]),
            rows,
            self.n_margins,
            check=self._batch_ok is None,
        )
        self._batch_ok = ok
        return out

    def margin_batch(self, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """Smallest margin (B,) of each candidate (``+inf`` without constraints)."""
        if self.n_margins == 0:
            return np.full(x.shape[0], np.inf)
        return self.margins_batch(x, xi).min(axis=1)

    #: Whether ``margins`` ran vectorised last time (None: not tried yet).
    _batch_ok: bool | None = None

    def contains(self, x: np.ndarray, xi: np.ndarray) -> bool:
        """Whether x (n,) lies in the set for arguments ξ (a,)."""
        return self.margin(x, xi) >= 0.0

    @property
    def depends_on_args(self) -> bool:
        """Whether the margins depend on ξ (conservatively True unless a set knows)."""
        return True

    def split_by_args(self) -> tuple[StateSet | None, StateSet | None]:
        """(the part that ignores ξ, the part that depends on it); either may be None.

        Membership is membership of both parts. A planner memoises the first per state.
        """
        return (None, self) if self.depends_on_args else (self, None)

    def robust_to(self, tube: ExitTube | None) -> StateSet:
        """The set a *predicted* state must lie in for every state within ``tube`` of it
        to lie in this one (:mod:`mp_ompl.tube`); None: this set.

        A tube is over features: only sets defined over them (an identified region,
        :class:`mp_ompl.identify.region_set.RegionSet`) can shrink by it. Any other set
        — a safe set C of joint limits and contacts — returns itself, and is tested at
        the prediction as before.
        """
        return self

    def excludes_for_all_args(self, x: np.ndarray) -> bool:
        """True only if x lies outside the set for every ξ (a sound, possibly weak test).

        Exact for sets whose margins don't depend on ξ; False (unknown) otherwise. The
        planner uses it to prove a problem infeasible.
        """
        return not self.depends_on_args and self.margin(x, _NO_ARGS) < 0.0


_NO_ARGS = np.empty(0)


def _loop(s: StateSet, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
    out = np.empty((x.shape[0], s.n_margins))
    for i in range(x.shape[0]):
        out[i] = s.margins(x[i], xi[i])
    return out
