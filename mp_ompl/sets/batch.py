"""A NumPy backend that evaluates a primitive's math for many candidates at once.

Vectors are (dim, B) arrays, one column per candidate, scalars (B,) arrays: indexing
(``x[0]``, ``x[1:3]``) and arithmetic then act on all candidates together, so the same
``setpoint``/``margins`` code written against ``ops`` runs vectorised. Code that leaves
``ops`` (``float(x[0])``, ``x.dot(...)``) fails here; callers fall back to a loop over
the scalar backend (see :func:`call_batched`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from mp_ompl.ops import NumpyOps, Scalar, Vector


class BatchOps(NumpyOps):
    """NumPy backend over columns: a vector is (dim, B), a scalar (B,) or a float."""

    def vector(self, items: Sequence[Scalar]) -> np.ndarray:
        if not items:
            return np.empty((0, 1))
        try:  # all entries (B,) arrays, or all floats: one call
            return np.array(items, dtype=float)
        except ValueError:  # floats mixed with (B,) arrays
            return np.stack(np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in items]))

    def concat(self, parts: Sequence[Vector]) -> np.ndarray:
        cols = [np.asarray(p, dtype=float) for p in parts]
        cols = [c.reshape(1, -1) if c.ndim == 1 else c for c in cols]
        width = max(c.shape[1] for c in cols)
        return np.concatenate([np.broadcast_to(c, (c.shape[0], width)) for c in cols])

    def sumsqr(self, v: Vector) -> Scalar:
        v = np.asarray(v)
        return np.einsum("i...,i...->...", v, v)

    def dot(self, a: Vector, b: Vector) -> Scalar:
        return np.einsum("i...,i...->...", np.asarray(a), np.asarray(b))

    def mtimes(self, a: Any, b: Vector) -> np.ndarray:
        return np.asarray(a) @ b

    def if_else(self, cond: Scalar, a: Scalar, b: Scalar) -> Scalar:
        return np.where(cond, a, b)


BATCH = BatchOps()


#: Rows compared with the scalar code the first time a set or primitive runs batched.
_CHECK_ROWS = 8


def call_batched(
    vectorised: Callable[[], np.ndarray],
    scalar: Callable[[int], np.ndarray],
    rows: int,
    width: int,
    check: bool = False,
) -> tuple[np.ndarray, bool]:
    """(rows, width) results of ``vectorised()`` ((width, rows) columns, or broadcastable
    to them), or of ``scalar(i)`` row by row when the vectorised call fails or has the
    wrong shape; also whether the vectorised call worked.

    With ``check`` (the first call for a given set or primitive), the first rows are also
    computed by ``scalar`` and must agree (1e-9 relative): code that runs on columns
    but means something else there (a norm over the whole array, say) is caught once
    and looped over from then on.
    """
    out, ok = _vectorised(vectorised, rows, width)
    if out is not None and check:
        head = min(rows, _CHECK_ROWS)
        want = np.array([np.asarray(scalar(i), dtype=float).reshape(width) for i in range(head)])
        ok = want.shape == out[:head].shape and np.allclose(
            out[:head], want, rtol=1e-9, atol=1e-12, equal_nan=True
        )
    if out is not None and ok:
        return out, True
    result = np.empty((rows, width))
    for i in range(rows):
        result[i] = scalar(i)
    return result, False


def _vectorised(
    vectorised: Callable[[], np.ndarray], rows: int, width: int
) -> tuple[np.ndarray | None, bool]:
    try:
        out = np.asarray(vectorised(), dtype=float)
        if out.ndim == 1 and out.shape[0] == width:
            out = out[:, None]
        if out.ndim == 2 and out.shape == (width, rows):
            return out.T, True
        if out.ndim == 2 and out.shape == (width, 1):
            return np.repeat(out.T, rows, axis=0), True
    except (TypeError, ValueError, IndexError, AttributeError):
        pass
    return None, False
