"""Feature maps φ(x0, ξ) ∈ R^k: the coordinates a safe region of attraction is fitted over.

A feature map is written against ``ops`` (like a setpoint), so the identified set's margins
run in NumPy for the planner and in CasADi for refinement.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence

import numpy as np

from mp_ompl.errors import MalformedArrayError, OutOfRangeError
from mp_ompl.ops import NUMPY, Ops, Vector

#: ξ for a map that reads none.
_NO_ARGS = np.empty(0)


class FeatureMap(ABC):
    """φ: (x (n,), ξ (a,)) -> (k,), with names, units and a stable identifier.

    Attributes:
        feature_id: names the map in data files (``"a1.stand.v1"``): a data file is only
            loaded against the map that made it.
        names, units: one per feature.
        lower_bounds: the least value each feature can take, whatever x and ξ (-inf: no
            such bound; a norm's is 0). A box face at or below it bounds nothing, so an
            exit tube does not move it (:class:`mp_ompl.identify.region_set.RegionSet`).
    """

    feature_id: str
    names: tuple[str, ...]
    units: tuple[str, ...]
    lower_bounds: tuple[float, ...]

    def _init(
        self,
        feature_id: str,
        names: Sequence[str],
        units: Sequence[str] | None,
        lower_bounds: Sequence[float] | None = None,
    ) -> None:
        if not isinstance(feature_id, str) or not feature_id:
            raise OutOfRangeError("feature_id", feature_id, "non-empty strings")
        names = tuple(names)
        units = tuple(units) if units is not None else ("",) * len(names)
        if not names or len(units) != len(names) or len(set(names)) != len(names):
            raise OutOfRangeError(
                "feature names/units", (names, units), "k >= 1 unique names, k units"
            )
        bounds = (-math.inf,) * len(names) if lower_bounds is None else tuple(lower_bounds)
        if len(bounds) != len(names) or any(math.isnan(b) or b == math.inf for b in bounds):
            raise OutOfRangeError(
                "feature lower_bounds", bounds, f"{len(names)} values in [-inf, inf)"
            )
        self.feature_id, self.names, self.units = feature_id, names, units
        self.lower_bounds = tuple(float(b) for b in bounds)

    @property
    def dim(self) -> int:
        """k."""
        return len(self.names)

    @abstractmethod
    def __call__(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        """φ(x, ξ) (k,) in either backend."""

    @property
    def depends_on_args(self) -> bool:
        return True

    def values_without_args(self, x: np.ndarray) -> np.ndarray:
        """φ at x with ξ unknown (k,): the features that do not read ξ, NaN at the others.

        A map that depends on ξ through some features only overrides this (Walk's speed
        about its command); NaN reads as "unknown" to every test of a face, so a map that
        does not stays sound."""
        if not self.depends_on_args:
            return self.numeric(x, _NO_ARGS)
        return np.full(self.dim, np.nan)

    def numeric(self, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """φ(x, ξ) as a finite float array (k,).

        Raises:
            MalformedArrayError: the map returned the wrong shape or a non-finite value.
        """
        phi = np.asarray(self(x, xi, NUMPY), dtype=float).reshape(-1)
        if phi.shape != (self.dim,) or not np.all(np.isfinite(phi)):
            raise MalformedArrayError(f"features {self.feature_id}", phi, f"finite ({self.dim},)")
        return phi


class CoordinateFeatures(FeatureMap):
    """φ(x) = x[dims]: state coordinates as features (independent of ξ)."""

    def __init__(
        self,
        dims: Sequence[int],
        names: Sequence[str],
        units: Sequence[str] | None = None,
        feature_id: str | None = None,
        lower_bounds: Sequence[float] | None = None,
    ) -> None:
        self.dims = tuple(int(d) for d in dims)
        if len(self.dims) != len(tuple(names)) or any(d < 0 for d in self.dims):
            raise OutOfRangeError("dims", dims, f"{len(tuple(names))} indices >= 0")
        self._init(feature_id or f"coords{list(self.dims)}", names, units, lower_bounds)

    def __call__(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        if ops.symbolic:
            return ops.vector([x[d] for d in self.dims])
        return np.asarray(x, dtype=float)[list(self.dims)]

    @property
    def depends_on_args(self) -> bool:
        return False


class FunctionFeatures(FeatureMap):
    """φ given by a user function ``fn(x, xi, ops) -> (k,)`` written against ``ops``."""

    def __init__(
        self,
        fn: Callable[[Vector, Vector, Ops], Vector],
        names: Sequence[str],
        feature_id: str,
        units: Sequence[str] | None = None,
        depends_on_args: bool = True,
        lower_bounds: Sequence[float] | None = None,
    ) -> None:
        self._fn = fn
        self._depends = bool(depends_on_args)
        self._init(feature_id, names, units, lower_bounds)

    def __call__(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        return self._fn(x, xi, ops)

    @property
    def depends_on_args(self) -> bool:
        return self._depends
