"""Checks applied where input enters the package (never in the planner's inner loop)."""

from __future__ import annotations

import math

import numpy as np

from mp_ompl.errors import MalformedArrayError, OutOfRangeError


def check_state(x: object, dim: int, field: str = "state") -> np.ndarray:
    """A finite float64 copy of ``x`` with shape (dim,).

    Raises:
        MalformedArrayError: wrong shape, or NaN/Inf in it (naming the first bad entry).
    """
    try:
        arr = np.array(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise MalformedArrayError(field, type(x).__name__, "numeric vectors") from exc
    if arr.shape != (dim,):
        raise MalformedArrayError(f"{field}.shape", arr.shape, f"({dim},)")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise MalformedArrayError(f"{field}[{i}]", float(arr[i]), "finite values")
    return arr


def check_finite_scalar(name: str, value: object, low: float, high: float) -> float:
    """``value`` as a float in [low, high].

    Raises:
        OutOfRangeError: not a number, NaN/Inf, or out of range.
    """
    try:
        # Any object may come in: float() raising is how a non-number is caught.
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise OutOfRangeError(name, value, f"[{low:g}, {high:g}]") from exc
    if not (math.isfinite(v) and low <= v <= high):
        raise OutOfRangeError(name, value, f"[{low:g}, {high:g}]")
    return v
