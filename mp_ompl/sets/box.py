"""An axis-aligned box (bounds may be infinite) in some coordinates of the state."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mp_ompl.errors import OutOfRangeError
from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.sets.base import StateSet

#: Up to this many bounds, the numeric margin loops over Python scalars.
_SCALAR_MARGINS_MAX = 6


class Box(StateSet):
    """{x : low <= x[dims] <= high}, one margin per finite bound.

    Args:
        low, high: bounds (len(dims),); ``-inf``/``inf`` leave a side open.
        dims: the constrained state coordinates (all when None).

    Raises:
        OutOfRangeError: NaN bounds, low > high, or lengths that disagree.
    """

    def __init__(
        self, low: Sequence[float], high: Sequence[float], dims: Sequence[int] | None = None
    ) -> None:
        low_arr = np.asarray(low, dtype=float)
        high_arr = np.asarray(high, dtype=float)
        dims_arr = np.arange(low_arr.size) if dims is None else np.asarray(dims, dtype=int)
        if not (low_arr.shape == high_arr.shape == dims_arr.shape) or low_arr.ndim != 1:
            raise OutOfRangeError(
                "box shape", (low_arr.shape, high_arr.shape, dims_arr.shape), "equal 1-D shapes"
            )
        if np.isnan(low_arr).any() or np.isnan(high_arr).any():
            raise OutOfRangeError("box bounds", (low, high), "numbers, not NaN")
        bad = np.flatnonzero(low_arr > high_arr)
        if bad.size:
            i = int(bad[0])
            raise OutOfRangeError(
                f"low[{i}]", float(low_arr[i]), f"(-inf, high[{i}]={high_arr[i]:g}]"
            )
        self.low, self.high, self.dims = low_arr, high_arr, dims_arr
        lo_idx = np.flatnonzero(np.isfinite(low_arr))
        hi_idx = np.flatnonzero(np.isfinite(high_arr))
        # Only finite bounds give margins; their order is fixed: all lows, then all highs.
        self._lo_dims, self._lo = dims_arr[lo_idx], low_arr[lo_idx]
        self._hi_dims, self._hi = dims_arr[hi_idx], high_arr[hi_idx]
        self.n_margins = int(lo_idx.size + hi_idx.size)
        pairs = [(int(d), float(b), 1.0) for d, b in zip(self._lo_dims, self._lo, strict=True)]
        pairs += [(int(d), float(b), -1.0) for d, b in zip(self._hi_dims, self._hi, strict=True)]
        self._pairs = pairs if 0 < len(pairs) <= _SCALAR_MARGINS_MAX else None

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        if not ops.symbolic:
            return np.concatenate([x[self._lo_dims] - self._lo, self._hi - x[self._hi_dims]])
        lows = [x[int(d)] - float(b) for d, b in zip(self._lo_dims, self._lo, strict=True)]
        highs = [float(b) - x[int(d)] for d, b in zip(self._hi_dims, self._hi, strict=True)]
        return ops.vector(lows + highs)

    def margin(self, x: np.ndarray, xi: np.ndarray) -> float:
        if self._pairs is not None:
            # A few bounds: Python scalars beat NumPy's per-call overhead (planner hot path).
            return min(sign * (x[d] - b) for d, b, sign in self._pairs)
        if self.n_margins == 0:
            return float("inf")
        m = float("inf")
        if self._lo.size:
            m = (x[self._lo_dims] - self._lo).min()
        if self._hi.size:
            m = min(m, (self._hi - x[self._hi_dims]).min())
        return float(m)

    def margins_batch(self, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        return np.concatenate([x[:, self._lo_dims] - self._lo, self._hi - x[:, self._hi_dims]], 1)

    @property
    def depends_on_args(self) -> bool:
        return False
