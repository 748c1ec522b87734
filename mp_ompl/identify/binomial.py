"""Confidence bounds on a success probability: Wilson score and Clopper–Pearson (exact).

Both give one-sided bounds at ``confidence`` (a lower bound L with P(p >= L) >= confidence,
and the same for the upper bound); a two-sided interval at level 1 - 2(1 - c) is the pair
at confidence c (the 95 % two-sided interval is the pair of 97.5 % one-sided bounds).
Pure NumPy: the normal quantile by bisection on ``erfc``, the binomial tails summed in
log space.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError

METHODS = ("clopper-pearson", "wilson")


class BinomialEstimate(NamedTuple):
    """k successes in n trials, the rate and its one-sided bounds at ``confidence``."""

    successes: int
    trials: int
    rate: float  # k / n (nan for n = 0)
    lower: float  # one-sided lower bound at `confidence`
    upper: float  # one-sided upper bound at `confidence`
    confidence: float
    method: str

    def as_dict(self) -> dict[str, float | int | str]:
        """JSON form: rate, lower95, upper95 (the bounds at ``confidence``), counts, method."""
        tag = f"{100 * self.confidence:g}".replace(".", "_")
        return {
            "rate": self.rate,
            f"lower{tag}": self.lower,
            f"upper{tag}": self.upper,
            "successes": self.successes,
            "trials": self.trials,
            "confidence": self.confidence,
            "method": self.method,
        }


def _check(k: object, n: object, confidence: float) -> tuple[int, int, float]:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or int(n) < 0:
        raise OutOfRangeError("trials", n, "integers >= 0")
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 0 <= int(k) <= int(n):
        raise OutOfRangeError("successes", k, f"integers in [0, trials={n}]")
    c = float(confidence)
    if not (math.isfinite(c) and 0.5 <= c < 1.0):
        raise OutOfRangeError("confidence", confidence, "[0.5, 1)")
    return int(k), int(n), c


def normal_quantile(p: float) -> float:
    """Φ⁻¹(p) for p in (0, 1), to 1e-13 (bisection on the normal CDF).

    Raises:
        OutOfRangeError: p outside (0, 1).
    """
    if not (0.0 < p < 1.0):
        raise OutOfRangeError("p", p, "(0, 1)")
    lo, hi = -40.0, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if 0.5 * math.erfc(-mid / math.sqrt(2.0)) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-13:
            break
    return 0.5 * (lo + hi)


def wilson_bounds(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """One-sided Wilson score bounds (lower, upper) on p; (0, 1) when n = 0.

    Raises:
        OutOfRangeError: k, n or confidence out of range.
    """
    k, n, c = _check(k, n, confidence)
    if n == 0:
        return 0.0, 1.0
    z = normal_quantile(c)
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def _log_pmf(n: int, p: float) -> np.ndarray:
    """log P(X = j), j = 0..n, X ~ Binomial(n, p) with 0 < p < 1."""
    j = np.arange(n + 1)
    log_fact = np.concatenate([[0.0], np.cumsum(np.log(np.arange(1, n + 1)))])
    return log_fact[n] - log_fact[j] - log_fact[n - j] + j * math.log(p) + (n - j) * math.log1p(-p)


def _tail_ge(k: int, n: int, p: float) -> float:
    """P(X >= k) for X ~ Binomial(n, p)."""
    lp = _log_pmf(n, p)[k:]
    top = lp.max()
    return float(min(1.0, math.exp(top) * np.exp(lp - top).sum()))


def _bisect(f, target: float, increasing: bool) -> float:
    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if (f(mid) < target) == increasing:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def clopper_pearson_bounds(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """One-sided Clopper–Pearson bounds (lower, upper) on p; (0, 1) when n = 0.

    lower solves P(X >= k | p) = 1 - confidence (0 for k = 0); upper solves
    P(X <= k | p) = 1 - confidence (1 for k = n). Exact: coverage >= confidence for every p.

    Raises:
        OutOfRangeError: k, n or confidence out of range.
    """
    k, n, c = _check(k, n, confidence)
    alpha = 1.0 - c
    if n == 0:
        return 0.0, 1.0
    if k == 0:
        lower = 0.0
    elif k == n:
        lower = alpha ** (1.0 / n)
    else:
        lower = _bisect(lambda p: _tail_ge(k, n, p), alpha, increasing=True)
    if k == n:
        upper = 1.0
    elif k == 0:
        upper = 1.0 - alpha ** (1.0 / n)
    else:
        # P(X <= k | p) = 1 - P(X >= k + 1 | p), decreasing in p.
        upper = _bisect(lambda p: 1.0 - _tail_ge(k + 1, n, p), alpha, increasing=False)
    return lower, upper


def estimate(
    k: int, n: int, confidence: float = 0.95, method: str = "clopper-pearson"
) -> BinomialEstimate:
    """The rate k/n with one-sided bounds by ``method`` (``clopper-pearson`` or ``wilson``).

    Raises:
        UnknownNameError: an unknown method.
        OutOfRangeError: k, n or confidence out of range.
    """
    if method not in METHODS:
        raise UnknownNameError("interval method", method, METHODS)
    fn = clopper_pearson_bounds if method == "clopper-pearson" else wilson_bounds
    lower, upper = fn(k, n, confidence)
    rate = k / n if n else float("nan")
    return BinomialEstimate(int(k), int(n), rate, lower, upper, float(confidence), method)
