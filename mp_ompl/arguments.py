"""The argument set Ξ of a motion primitive: a named box, possibly empty."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mp_ompl.errors import ArgumentOutOfRangeError, DuplicateNameError, MalformedArrayError


@dataclass(frozen=True)
class ArgumentBox:
    """Ξ = [low_1, high_1] × ... × [low_a, high_a]; a = 0 is the empty argument set.

    Attributes:
        names: argument names (identifiers, unique).
        low, high: bounds per argument, finite, low <= high.
        units: unit of each argument (``"m"``, ``"rad"``, ``"m/s"``; may be ``""``).

    Raises:
        MalformedArrayError: lengths differ, a bound is not finite, low > high, or a
            name is empty, not an identifier or repeated.
    """

    names: tuple[str, ...] = ()
    low: tuple[float, ...] = ()
    high: tuple[float, ...] = ()
    units: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        names = tuple(self.names)
        units = tuple(self.units) if self.units else ("",) * len(names)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "units", units)
        n = len(names)
        if not (len(self.low) == len(self.high) == len(units) == n):
            lengths = (n, len(self.low), len(self.high), len(units))
            raise MalformedArrayError(
                "argument box (names, low, high, units) lengths", lengths, "equal lengths"
            )
        try:
            low = tuple(float(v) for v in self.low)
            high = tuple(float(v) for v in self.high)
        except (TypeError, ValueError) as exc:
            raise MalformedArrayError(
                "argument box bounds", (self.low, self.high), "numbers"
            ) from exc
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)
        for i, name in enumerate(names):
            if not isinstance(name, str) or not name.isidentifier():
                raise MalformedArrayError(f"argument names[{i}]", name, "Python identifiers")
            if not (math.isfinite(low[i]) and math.isfinite(high[i])):
                raise MalformedArrayError(f"{name} bounds", (low[i], high[i]), "finite values")
            if low[i] > high[i]:
                raise MalformedArrayError(f"{name} bounds", (low[i], high[i]), "low <= high")
        if len(set(names)) != n:
            dup = next(x for x in names if names.count(x) > 1)
            raise DuplicateNameError("argument", dup)

    @classmethod
    def from_dict(cls, spec: Mapping[str, tuple[float, float] | tuple[float, float, str]]):
        """``{"h": (0.15, 0.35, "m"), ...}`` (the unit is optional)."""
        names, low, high, units = [], [], [], []
        for name, bounds in spec.items():
            if len(bounds) not in (2, 3):
                raise MalformedArrayError(f"{name} bounds", bounds, "(low, high[, unit])")
            names.append(name)
            low.append(bounds[0])
            high.append(bounds[1])
            units.append(bounds[2] if len(bounds) == 3 else "")
        return cls(tuple(names), tuple(low), tuple(high), tuple(units))

    @property
    def dim(self) -> int:
        """a, the number of arguments."""
        return len(self.names)

    @property
    def low_array(self) -> np.ndarray:
        return np.array(self.low, dtype=float)

    @property
    def high_array(self) -> np.ndarray:
        return np.array(self.high, dtype=float)

    def check(self, xi: npt.ArrayLike, primitive: str = "primitive") -> np.ndarray:
        """ξ as a float64 array (a,), verified to lie in Ξ.

        Raises:
            MalformedArrayError: wrong number of values, or NaN/Inf among them.
            ArgumentOutOfRangeError: a value outside its interval (naming it).
        """
        arr = np.atleast_1d(np.array(xi, dtype=float)) if np.size(xi) else np.empty(0)
        if arr.shape != (self.dim,):
            names = ", ".join(self.names)
            raise MalformedArrayError(
                f"{primitive} argument count", int(arr.size), f"{{{self.dim}}} ({names})"
            )
        for i, name in enumerate(self.names):
            v = float(arr[i])
            if not math.isfinite(v):
                raise MalformedArrayError(f"{primitive}.{name}", v, "finite values")
            if not (self.low[i] <= v <= self.high[i]):
                raise ArgumentOutOfRangeError(
                    primitive, name, v, self.low[i], self.high[i], self.units[i]
                )
        return arr

    def from_mapping(self, values: Mapping[str, float], primitive: str = "primitive"):
        """ξ from ``{name: value}``; missing names take the box centre.

        Raises:
            UnknownNameError: a key that is not an argument name.
            ArgumentOutOfRangeError: a value outside Ξ.
        """
        from mp_ompl.errors import UnknownNameError

        for key in values:
            if key not in self.names:
                raise UnknownNameError(f"argument of {primitive}", key, self.names)
        xi = [
            float(values.get(n, 0.5 * (lo + hi)))
            for n, lo, hi in zip(self.names, self.low, self.high, strict=True)
        ]
        return self.check(xi, primitive)

    def denormalize(self, u: Sequence[float]) -> np.ndarray:
        """ξ = low + u (high - low) for u in [0, 1]^a."""
        lo, hi = self.low_array, self.high_array
        return lo + np.asarray(u, dtype=float)[: self.dim] * (hi - lo)

    def normalize(self, xi: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`denormalize` (0 for a degenerate interval)."""
        lo, hi = self.low_array, self.high_array
        span = hi - lo
        return np.divide(xi - lo, span, out=np.zeros(self.dim), where=span > 0)

    def format(self, xi: Sequence[float]) -> str:
        """``h=0.25 m, vx=0.2 m/s`` (empty string for Ξ = ∅)."""
        parts = []
        for name, v, unit in zip(self.names, xi, self.units, strict=True):
            parts.append(f"{name}={float(v):.4g}" + (f" {unit}" if unit else ""))
        return ", ".join(parts)


EMPTY = ArgumentBox()
