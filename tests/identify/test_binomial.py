"""Wilson and Clopper–Pearson bounds against published values and their exact coverage."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.identify.binomial import (
    clopper_pearson_bounds,
    estimate,
    normal_quantile,
    wilson_bounds,
)

# Newcombe, "Two-sided confidence intervals for the single proportion: comparison of seven
# methods", Statistics in Medicine 17 (1998) 857-872, Table I: 95 % two-sided intervals,
# method 3 (Wilson score) and method 5 (Clopper-Pearson exact). A two-sided 95 % interval
# is the pair of one-sided 97.5 % bounds.
NEWCOMBE = [
    # k, n, wilson (lo, hi), exact (lo, hi)
    (81, 263, (0.2553, 0.3662), (0.2527, 0.3676)),
    (15, 148, (0.0624, 0.1605), (0.0578, 0.1617)),
    (0, 20, (0.0000, 0.1611), (0.0000, 0.1684)),
    (1, 29, (0.0061, 0.1718), (0.0009, 0.1776)),
]


@pytest.mark.parametrize(("k", "n", "wilson", "exact"), NEWCOMBE)
def test_published_two_sided_intervals(k, n, wilson, exact):
    np.testing.assert_allclose(wilson_bounds(k, n, 0.975), wilson, atol=5e-5)
    np.testing.assert_allclose(clopper_pearson_bounds(k, n, 0.975), exact, atol=5e-5)


def test_closed_forms_and_the_issue_example():
    # k = n: the exact lower bound is (1 - c)^(1/n); k = 0: the upper is 1 - (1 - c)^(1/n)
    # (the "rule of three", ~3/n at 95 %).
    assert clopper_pearson_bounds(500, 500)[0] == pytest.approx(0.05 ** (1 / 500), abs=1e-12)
    assert clopper_pearson_bounds(0, 300)[1] == pytest.approx(1 - 0.05 ** (1 / 300), abs=1e-12)
    # Wilson at k = n: n / (n + z²).
    z = normal_quantile(0.95)
    assert wilson_bounds(500, 500)[0] == pytest.approx(500 / (500 + z * z), abs=1e-12)
    # 499 of 500 clears a one-sided 95 % lower bound of 0.99.
    assert 0.99 < clopper_pearson_bounds(499, 500)[0] == pytest.approx(0.99055, abs=1e-5)
    assert 0.99 < wilson_bounds(499, 500)[0] == pytest.approx(0.99109, abs=1e-5)
    # 498 of 500 does not.
    assert clopper_pearson_bounds(498, 500)[0] < 0.99
    assert normal_quantile(0.975) == pytest.approx(1.959963984540054, abs=1e-12)


@functools.cache
def _lower_bounds(method: str, n: int) -> np.ndarray:
    fn = clopper_pearson_bounds if method == "cp" else wilson_bounds
    return np.array([fn(i, n, 0.95)[0] for i in range(n + 1)])


def _exact_coverage(method: str, n: int, p: float) -> float:
    """P(lower(K) <= p) for K ~ Binomial(n, p), summed exactly over k."""
    k = np.arange(n + 1)
    log_pmf = (
        np.array([math.lgamma(n + 1) - math.lgamma(i + 1) - math.lgamma(n - i + 1) for i in k])
        + k * math.log(p)
        + (n - k) * math.log1p(-p)
    )
    pmf = np.exp(log_pmf)
    covered = _lower_bounds(method, n) <= p
    return float(pmf[covered].sum())


@pytest.mark.parametrize("p", [pytest.param(0.99, marks=pytest.mark.slow), 0.995, 0.9])
def test_one_sided_lower_bound_coverage(p):
    n = 300
    assert _exact_coverage("cp", n, p) >= 0.95  # exact: never below the nominal level
    assert _exact_coverage("wilson", n, p) >= 0.90  # approximate, close to nominal


def test_estimate_and_bad_inputs():
    e = estimate(9, 10, 0.95, "wilson")
    assert e.rate == 0.9 and e.lower < 0.9 < e.upper and e.method == "wilson"
    assert e.as_dict()["lower95"] == e.lower and e.as_dict()["upper95"] == e.upper
    assert math.isnan(estimate(0, 0).rate) and estimate(0, 0)[2:4] != (0, 0)
    with pytest.raises(UnknownNameError, match="interval method='exact' not in"):
        estimate(1, 2, method="exact")
    with pytest.raises(OutOfRangeError, match=r"successes=3 not in integers in \[0, trials=2\]"):
        estimate(3, 2)
    with pytest.raises(OutOfRangeError, match="trials=-1"):
        wilson_bounds(0, -1)
    with pytest.raises(OutOfRangeError, match="confidence=1"):
        clopper_pearson_bounds(1, 2, 1.0)
    with pytest.raises(OutOfRangeError, match="p=0"):
        normal_quantile(0.0)
