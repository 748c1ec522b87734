"""Feature regions: membership in both backends, growth and held-out certification."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mp_ompl import CASADI
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.identify.region import (
    FeatureRegion,
    RegionUnion,
    certify_scale,
    choose_region,
    grow_region,
    peel_boxes,
    region_from_dict,
)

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


def test_union_membership_margins_and_json_round_trip():
    a = FeatureRegion("box", (0.0, 0.0), (0.5, 0.5), (0.5, 0.5))
    b = FeatureRegion("ellipsoid", (3.0, 0.0), (0.2, 0.2), (0.2, 0.2))
    u = RegionUnion((a, b))
    pts = np.array([[0.4, -0.4], [3.1, 0.1], [1.5, 0.0], [3.0, 0.3]])
    assert u.contains(pts).tolist() == [True, True, False, False]
    for p, inside in zip(pts, u.contains(pts), strict=True):
        assert (u.margins(p)[0] >= 0) == inside
    x = ca.SX.sym("phi", 2)
    f = ca.Function("m", [x], [u.margins(x, CASADI)])
    for p in RNG.uniform(-1, 4, size=(30, 2)):
        np.testing.assert_allclose(float(f(p)), u.margins(p)[0], atol=1e-12)
    # The planner evaluates margins on columns of candidates (the batch backend): one pass.
    from mp_ompl.sets.batch import BATCH

    cols = RNG.uniform(-1, 4, size=(2, 25))
    np.testing.assert_allclose(
        u.margins(cols, BATCH)[0], [u.margins(c)[0] for c in cols.T], atol=1e-12
    )
    assert region_from_dict(u.to_dict()) == u
    assert u.scaled(0.5).members[1].extent_high == (0.1, 0.1)
    np.testing.assert_allclose(u.lower, [-0.5, -0.5])
    with pytest.raises(OutOfRangeError, match="union members"):
        RegionUnion((a,))
    with pytest.raises(OutOfRangeError, match="union member dimensions"):
        RegionUnion((a, FeatureRegion("box", (0.0,), (1.0,), (1.0,))))


def test_a_second_mode_behind_a_wall_of_failures_needs_its_own_region():
    """Starts in two modes: a square where the closed loop succeeds inside |φ| < 0.5, and a
    tight cluster far off (a robot resting on the ground) that always succeeds. One box
    about the main centre cannot reach the cluster without crossing the failures; the
    union with a region about the cluster holds both and is still certified."""
    n = 6000
    main = RNG.uniform(-1.0, 1.0, size=(n, 2))
    cluster = np.array([3.0, 0.0]) + RNG.normal(scale=0.01, size=(n // 4, 2))
    phi = np.concatenate([main, cluster])
    ok = np.concatenate([np.all(np.abs(main) < 0.5, axis=1), np.ones(n // 4, bool)])
    order = RNG.permutation(phi.shape[0])
    phi, ok = phi[order], ok[order]
    half = phi.shape[0] // 2
    pf, of, ph, oh = phi[:half], ok[:half], phi[half:], ok[half:]
    args = ("box", 0.99, 0.95, "clopper-pearson")
    one = grow_region(pf, of, np.zeros(2), np.ones(2), *args)
    assert not one.contains(np.array([[3.0, 0.0]]))[0]
    second = grow_region(pf, of, np.median(pf[pf[:, 0] > 2], axis=0), np.ones(2), *args)
    union = RegionUnion((one, second))
    s, est, met = certify_scale(union, ph, oh, 0.99, 0.95, "clopper-pearson")
    assert met and est.lower >= 0.99
    held = union.scaled(s)
    assert held.contains(np.array([[3.0, 0.0], [0.0, 0.0]])).all()
    # It covers both modes' successes, where the single box covers only the main one's.
    assert held.contains(ph[oh]).mean() > 0.9 > one.scaled(s).contains(ph[oh]).mean()


def _l_shaped(rng, n):
    """Starts like a robot's: 40 % at rest near the origin, the rest uniform in the unit
    square; success unless fast *and* violent (x >= 0.3 and y >= 0.2), an L-shaped basin."""
    rest = rng.uniform(size=n) < 0.4
    spread = rng.uniform(0.0, 1.0, size=(n, 2))
    p = np.where(rest[:, None], np.abs(rng.normal(0.0, 0.02, size=(n, 2))), spread)
    return p, (p[:, 0] < 0.3) | (p[:, 1] < 0.2)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_peeling_cuts_off_a_corner_of_failures_that_growth_scales_everything_for(seed):
    rng = np.random.default_rng(seed)
    (pf, of), (ps, os_), (ph, oh) = (_l_shaped(rng, 1000) for _ in range(3))
    centre = np.median(pf[of], axis=0)

    path = peel_boxes(pf, of, centre)
    sizes = [int(b.contains(pf).sum()) for b in path]
    assert sizes[0] == len(pf) and sizes == sorted(sizes, reverse=True)
    assert of[path[-1].contains(pf)].all()  # the path ends where no fit failure is left
    # 0.995 needs ~600 starts without failure; with fewer, the highest bound is taken
    i, est, _ = choose_region(path, ps, os_, 0.995, 0.95, "clopper-pearson")
    assert est.lower >= 0.99
    peeled = path[i].contains(ph)
    held = certify_scale(path[i], ph, oh, 0.99, 0.95, "clopper-pearson", step=1.0)
    assert held[2] and oh[peeled].all()

    grown = grow_region(pf, of, centre, pf.std(axis=0), "box", 0.99, 0.95, "clopper-pearson")
    s, _, _ = certify_scale(grown, ps, os_, 0.995, 0.95, "clopper-pearson")
    grown_in = grown.scaled(s).contains(ph)
    # both sound; peeling keeps one arm of the L (3/4 or more of the successes), growth a
    # square in its elbow
    cover_peel, cover_grow = (float((m & oh).sum() / oh.sum()) for m in (peeled, grown_in))
    assert cover_peel >= 0.7 and cover_peel >= cover_grow + 0.2


def test_peeling_rejects_bad_settings():
    pf, of = _l_shaped(np.random.default_rng(0), 50)
    with pytest.raises(OutOfRangeError, match=r"^peel fraction=0\.5 not in \(0, 0\.5\)$"):
        peel_boxes(pf, of, np.zeros(2), fraction=0.5)
    with pytest.raises(OutOfRangeError, match="fit samples=0"):
        peel_boxes(pf[:0], of[:0], np.zeros(2))
    with pytest.raises(OutOfRangeError, match="candidate regions"):
        choose_region([], pf, of, 0.99, 0.95, "wilson")


def test_a_floor_keeps_its_lower_faces_at_the_rest_and_the_path_never_cuts_them():
    rng = np.random.default_rng(4)
    pf, of = _l_shaped(rng, 1000)
    path = peel_boxes(pf, of, np.median(pf[of], axis=0), floors={0: 0.0, 1: 0.0})
    assert len(path) > 3
    for b in path:
        np.testing.assert_allclose(b.lower, [0.0, 0.0], atol=1e-15)
    box = FeatureRegion("box", (0.5, 0.5), (0.1, 0.2), (0.3, 0.3))
    np.testing.assert_allclose(box.floored({1: 0.0}).lower, [0.4, 0.0])
    np.testing.assert_allclose(box.floored({0: 0.45}).lower, [0.4, 0.3])  # never up
    union = RegionUnion((box, box.scaled(0.5)))
    np.testing.assert_allclose(union.floored({0: 0.0}).lower, [0.0, 0.3])
    disc = FeatureRegion("ellipsoid", (0.0, 0.0), (1.0, 1.0), (1.0, 1.0))
    assert disc.floored({}) is disc
    with pytest.raises(OutOfRangeError, match="floored region family='ellipsoid' not in box"):
        disc.floored({0: 0.0})


def test_an_upper_minimum_holds_a_face_open_and_the_peel_cuts_the_corner_elsewhere():
    """The L's failures (x >= 0.3 and y >= 0.2) go by cutting x's upper face (to the arm
    along y) or y's (the arm along x); with x's face held at 0.9 only y's cut is left."""
    rng = np.random.default_rng(5)
    pf, of = _l_shaped(rng, 1000)
    centre = np.median(pf[of], axis=0)
    free = peel_boxes(pf, of, centre)[-1]
    path = peel_boxes(pf, of, centre, upper_minimums={0: 0.9})
    for b in path:
        assert b.upper[0] >= 0.9
    end = path[-1]
    assert of[end.contains(pf)].all() and end.contains(pf).sum() > 200
    assert free.upper[0] < 0.3 < 0.9 <= end.upper[0] and end.upper[1] < 0.2 < free.upper[1]
    # every sample inside a box is one the path kept: the held face cut no sample below it
    kept = np.ones(len(pf), dtype=bool)
    for b in path:
        inside = b.contains(pf)
        assert not (inside & ~kept).any()
        kept = inside
    box = FeatureRegion("box", (0.5, 0.5), (0.1, 0.2), (0.3, 0.3))
    np.testing.assert_allclose(box.reaching({1: 0.9}).upper, [0.8, 0.9])
    np.testing.assert_allclose(box.reaching({0: 0.6}).upper, [0.8, 0.8])  # never down
    union = RegionUnion((box, box.scaled(0.5)))
    np.testing.assert_allclose(union.reaching({0: 1.0}).members[1].upper, [0.65, 0.65])
    np.testing.assert_allclose(union.reaching({0: 1.0}).members[0].upper, [1.0, 0.8])
    wide = FeatureRegion("box", (0.1, 0.1), (0.1, 0.1), (0.9, 0.9))  # holds the corner
    s, est, _ = certify_scale(wide, pf, of, 0.99, 0.95, "wilson", upper_minimums={1: 0.9})
    chosen = wide.scaled(s).reaching({1: 0.9})
    assert s < 0.3 and chosen.upper[1] == pytest.approx(0.9)  # x shrank, y's face held
    assert est.trials == int(chosen.contains(pf).sum())
    disc = FeatureRegion("ellipsoid", (0.0, 0.0), (1.0, 1.0), (1.0, 1.0))
    with pytest.raises(OutOfRangeError, match="reaching region family='ellipsoid' not in box"):
        disc.reaching({0: 2.0})
    beyond = peel_boxes(pf, of, centre, upper_minimums={0: 1.5})  # past the samples (< 1)
    assert all(b.upper[0] == pytest.approx(1.5) for b in beyond)
    with pytest.raises(OutOfRangeError, match=r"^upper minimum feature indices=\[2\] not in"):
        peel_boxes(pf, of, centre, upper_minimums={2: 0.5})
