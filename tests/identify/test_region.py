"""Feature regions: membership in both backends, growth and held-out certification."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mp_ompl import CASADI
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.identify.region import FeatureRegion, certify_scale, grow_region

RNG = np.random.default_rng(8)


def test_box_and_ellipsoid_membership_and_margins():
    box = FeatureRegion("box", (0.0, 1.0), (0.5, 0.2), (1.0, 0.3))
    pts = np.array([[0.9, 1.25], [-0.6, 1.0], [0.0, 0.79], [-0.5, 1.3]])
    assert box.contains(pts).tolist() == [True, False, False, True]
    for p, inside in zip(pts, box.contains(pts), strict=True):
        assert (box.margins(p).min() >= 0) == inside
    ell = FeatureRegion("ellipsoid", (0.0, 0.0), (2.0, 1.0), (2.0, 1.0))
    assert ell.contains(np.array([[1.9, 0.0], [0.0, 1.1], [1.2, 0.7]])).tolist() == [
        True,
        False,
        True,
    ]
    x = ca.SX.sym("phi", 2)
    for reg in (box, ell):
        f = ca.Function("m", [x], [reg.margins(x, CASADI)])
        for p in RNG.uniform(-2, 2, size=(20, 2)):
            np.testing.assert_allclose(np.array(f(p)).ravel(), reg.margins(p), atol=1e-12)
    assert box.scaled(0.5).upper.tolist() == [0.5, 1.15]


def test_region_rejects_bad_fields():
    with pytest.raises(UnknownNameError, match="region family='sphere'"):
        FeatureRegion("sphere", (0.0,), (1.0,), (1.0,))
    with pytest.raises(OutOfRangeError, match="region extent_low"):
        FeatureRegion("box", (0.0,), (-1.0,), (1.0,))
    with pytest.raises(OutOfRangeError, match="ellipsoid extents"):
        FeatureRegion("ellipsoid", (0.0,), (1.0,), (2.0,))


def _split(truth, n=6000):
    phi = RNG.uniform(-1.0, 1.0, size=(n, 2))
    ok = truth(phi)
    return phi[: n // 2], ok[: n // 2], phi[n // 2 :], ok[n // 2 :]


def test_box_growth_finds_an_asymmetric_box_and_certifies_it():
    def truth(p):
        return (p[:, 0] > -0.4) & (p[:, 0] < 0.7) & (np.abs(p[:, 1]) < 0.5)

    pf, of, ph, oh = _split(truth)
    shape = grow_region(pf, of, np.zeros(2), np.ones(2), "box", 0.99, 0.95, "clopper-pearson")
    np.testing.assert_allclose(shape.lower, [-0.4, -0.5], atol=0.06)
    np.testing.assert_allclose(shape.upper, [0.7, 0.5], atol=0.06)
    s, est, met = certify_scale(shape, ph, oh, 0.99, 0.95, "clopper-pearson")
    assert met and est.lower >= 0.99 and 0.85 <= s <= 1.0
    # The certified region lies inside the truth up to one growth step.
    reg = shape.scaled(s)
    assert reg.lower[0] > -0.4 - 0.02 and reg.upper[0] < 0.7 + 0.035


def test_ellipsoid_growth_finds_a_disc():
    def truth(p):
        return np.hypot(p[:, 0], p[:, 1]) < 0.8

    pf, of, ph, oh = _split(truth)
    shape = grow_region(pf, of, np.zeros(2), np.ones(2), "ellipsoid", 0.99, 0.95, "wilson")
    np.testing.assert_allclose(shape.extent_high, [0.8, 0.8], atol=0.06)
    _, est, met = certify_scale(shape, ph, oh, 0.99, 0.95, "wilson")
    assert met and est.lower >= 0.99


def test_uncertifiable_target_is_reported_not_hidden():
    def truth(p):
        return RNG.uniform(size=len(p)) < 0.95  # 5 % failures everywhere

    pf, of, ph, oh = _split(truth, 2000)
    shape = grow_region(pf, of, np.zeros(2), np.ones(2), "box", 0.99, 0.95, "clopper-pearson")
    _, est, met = certify_scale(shape, ph, oh, 0.99, 0.95, "clopper-pearson")
    assert not met and est.lower < 0.99
