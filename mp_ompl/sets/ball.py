"""A ball in some coordinates of the state, its centre possibly a function of ξ."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from mp_ompl.errors import OutOfRangeError
from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.sets.base import StateSet

#: ``center(xi, ops) -> (len(dims),)``: a ball centre that moves with the arguments.
CenterFn = Callable[[Vector, Ops], Vector]


class Ball(StateSet):
    """{x : ||x[dims] - c(ξ)|| <= r}.

    The margin is (r² - ||x[dims] - c||²) / (2r): smooth everywhere, equal to r - distance
    to first order at the boundary, so it reads in the state's units.

    Args:
        center: constant centre (len(dims),) or a function ``center(xi, ops)``.
        radius: r > 0, in the state's units.
        dims: state coordinates the ball constrains (all when None).

    Raises:
        OutOfRangeError: radius not positive and finite.
    """

    n_margins = 1

    def __init__(
        self, center: Sequence[float] | CenterFn, radius: float, dims: Sequence[int] | None = None
    ) -> None:
        if not (np.isfinite(radius) and radius > 0.0):
            raise OutOfRangeError("radius", radius, "(0, inf)")
        self.radius = float(radius)
        self.dims = None if dims is None else np.asarray(dims, dtype=int)
        # Contiguous coordinates index as a slice: a view, cheaper than fancy indexing.
        self._index = _as_slice(self.dims) if self.dims is not None else None
        self._r_sq = self.radius**2
        self._inv_2r = 0.5 / self.radius
        self._center_fn = center if callable(center) else None
        self._center = None if callable(center) else np.asarray(center, dtype=float)

    def center(self, xi: Vector, ops: Ops = NUMPY) -> Vector:
        """The ball's centre for arguments ξ."""
        if self._center_fn is not None:
            return self._center_fn(xi, ops)
        return self._center

    def _coords(self, x: Vector, ops: Ops) -> Vector:
        if self.dims is None:
            return x
        if ops.symbolic:
            return ops.vector([x[int(i)] for i in self.dims])
        return x[self.dims]

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        d = self._coords(x, ops) - self.center(xi, ops)
        value = (self.radius**2 - ops.sumsqr(d)) / (2.0 * self.radius)
        return ops.vector([value])

    def margin(self, x: np.ndarray, xi: np.ndarray) -> float:
        c = self._center if self._center_fn is None else self._center_fn(xi, NUMPY)
        d = (x if self.dims is None else x[self._index]) - c
        return (self._r_sq - float(d.dot(d))) * self._inv_2r

    def margins_batch(self, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
        center_fn = self._center_fn
        if center_fn is None:
            c = self._center  # (k,)
        else:
            from mp_ompl.sets.batch import BATCH, call_batched

            k = x.shape[1] if self.dims is None else self.dims.size
            c, self._center_batch_ok = call_batched(
                lambda: center_fn(xi.T, BATCH),
                lambda i: center_fn(xi[i], NUMPY),
                x.shape[0],
                k,
                check=self._center_batch_ok is None,
            )  # (B, k)
        d = (x if self.dims is None else x[:, self._index]) - c
        return ((self._r_sq - np.einsum("ij,ij->i", d, d)) * self._inv_2r)[:, None]

    #: Whether the centre function ran vectorised last time (None: not tried yet).
    _center_batch_ok: bool | None = None

    @property
    def depends_on_args(self) -> bool:
        return self._center_fn is not None


def _as_slice(dims: np.ndarray) -> slice | np.ndarray:
    if dims.size and np.array_equal(dims, np.arange(dims[0], dims[0] + dims.size)):
        return slice(int(dims[0]), int(dims[0]) + int(dims.size))
    return dims
