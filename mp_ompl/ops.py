"""Two backends for the same math: NumPy for the planner's hot path, CasADi for the NLP.

A primitive writes its setpoint and margins once, against an ``ops`` argument::

    def setpoint(self, x0, xi, t, ops=NUMPY):
        return ops.vector([x0[0] + xi[0] * t, x0[1]])

Called with NumPy arrays and ``ops=NUMPY`` it returns an ``ndarray``; called with CasADi
symbols and ``ops=CASADI`` it returns a CasADi expression, which the refinement NLP
differentiates. Indexing (``x[0]``, ``x[1:3]``) and arithmetic with Python floats behave
the same in both; everything else goes through ``ops``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

#: A vector in either backend: ``np.ndarray`` (n,) or a CasADi column ``SX``/``MX``/``DM``.
Vector = Any
#: A scalar in either backend.
Scalar = Any


class Ops(ABC):
    """Array operations a primitive may use; one subclass per backend."""

    symbolic: bool

    @abstractmethod
    def vector(self, items: Sequence[Scalar]) -> Vector:
        """Column vector from scalars."""

    @abstractmethod
    def concat(self, parts: Sequence[Vector]) -> Vector:
        """Vectors stacked end to end."""

    @abstractmethod
    def sumsqr(self, v: Vector) -> Scalar:
        """Sum of squares of the entries."""

    @abstractmethod
    def dot(self, a: Vector, b: Vector) -> Scalar:
        """Inner product."""

    @abstractmethod
    def mtimes(self, a: Any, b: Vector) -> Vector:
        """Matrix product; ``a`` may be a constant ndarray."""

    @abstractmethod
    def if_else(self, cond: Scalar, a: Scalar, b: Scalar) -> Scalar:
        """``a`` where ``cond`` holds, else ``b`` (both branches are evaluated)."""

    sqrt: Any
    exp: Any
    log: Any
    sin: Any
    cos: Any
    tanh: Any
    atan2: Any
    acos: Any
    asin: Any
    fabs: Any
    fmin: Any
    fmax: Any


class NumpyOps(Ops):
    """NumPy backend: concrete ``float64`` arrays."""

    symbolic = False
    sqrt = staticmethod(np.sqrt)
    exp = staticmethod(np.exp)
    log = staticmethod(np.log)
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    tanh = staticmethod(np.tanh)
    atan2 = staticmethod(np.arctan2)
    acos = staticmethod(np.arccos)
    asin = staticmethod(np.arcsin)
    fabs = staticmethod(np.abs)
    fmin = staticmethod(np.minimum)
    fmax = staticmethod(np.maximum)

    def vector(self, items: Sequence[Scalar]) -> np.ndarray:
        return np.array(items, dtype=float)

    def concat(self, parts: Sequence[Vector]) -> np.ndarray:
        return np.concatenate([np.atleast_1d(p) for p in parts])

    def sumsqr(self, v: Vector) -> float:
        v = np.asarray(v)
        return float(v @ v)

    def dot(self, a: Vector, b: Vector) -> float:
        return float(np.dot(a, b))

    def mtimes(self, a: Any, b: Vector) -> np.ndarray:
        return np.asarray(a) @ b

    def if_else(self, cond: Scalar, a: Scalar, b: Scalar) -> Scalar:
        return a if cond else b


class CasadiOps(Ops):
    """CasADi backend: ``SX``/``MX`` expressions (``DM`` for constants)."""

    symbolic = True
    sqrt = staticmethod(ca.sqrt)
    exp = staticmethod(ca.exp)
    log = staticmethod(ca.log)
    sin = staticmethod(ca.sin)
    cos = staticmethod(ca.cos)
    tanh = staticmethod(ca.tanh)
    atan2 = staticmethod(ca.atan2)
    acos = staticmethod(ca.acos)
    asin = staticmethod(ca.asin)
    fabs = staticmethod(ca.fabs)
    fmin = staticmethod(ca.fmin)
    fmax = staticmethod(ca.fmax)

    def vector(self, items: Sequence[Scalar]) -> Vector:
        return ca.vertcat(*items)

    def concat(self, parts: Sequence[Vector]) -> Vector:
        return ca.vertcat(*parts)

    def sumsqr(self, v: Vector) -> Scalar:
        return ca.sumsqr(v)

    def dot(self, a: Vector, b: Vector) -> Scalar:
        return ca.dot(a, b)

    def mtimes(self, a: Any, b: Vector) -> Vector:
        return ca.mtimes(ca.DM(a) if isinstance(a, np.ndarray) else a, b)

    def if_else(self, cond: Scalar, a: Scalar, b: Scalar) -> Scalar:
        return ca.if_else(cond, a, b)


NUMPY = NumpyOps()
CASADI = CasadiOps()
