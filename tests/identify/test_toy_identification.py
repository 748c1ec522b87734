"""End to end on the toy of mp_ompl.identify.toy: a known basin and a known rate.

The cubic toy ẋ_i = -(x_i - x_i³) has the safe RoA |x_i| < 1 exactly and local rate 1; the
linear toy ẋ = -2x has ||x(t)|| = ||x0|| e^{-2t} (M = 1, α = 2). Both return noisy states
(σ = 0.003 per coordinate). The campaign runs through mp_ompl.campaign, in-process.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.identify import (
    FORMAT,
    CoordinateFeatures,
    FitConfig,
    FlooredExponentialConvergence,
    IdentifiedRoa,
    estimate_roa,
    validate_roa,
    validate_table,
)
from mp_ompl.identify.toy import FACTORY, ToyPrimitive, flow
from mp_ompl.sets import Box

SEED = 0
N = 3000  # a third each to fit, to choose the scale and to certify: ~550 certify starts in S


@pytest.fixture(scope="module")
def cubic(tmp_path_factory):
    out = tmp_path_factory.mktemp("toy")
    result, table = estimate_roa(FACTORY, {}, n_samples=N, seed=SEED, out_dir=out, progress=False)
    return result, table, out


@pytest.fixture(scope="module")
def cubic_fresh(cubic):
    result = cubic[0]
    return validate_roa(result, n_samples=1000, seed=SEED + 1, progress=False)[0]


def test_recovers_the_basin(cubic):
    result = cubic[0]
    lo, hi = result.region.lower, result.region.upper
    # S lies inside the true safe RoA (the open unit box) and recovers at least 90 % of it
    # per side.
    assert np.all(lo > -1.0) and np.all(hi < 1.0)
    assert np.all(lo < -0.9) and np.all(hi > 0.9)
    assert result.meets_target and result.soundness.lower >= 0.99
    assert result.n_samples == N and result.n_fit == N // 3 and result.n_trial_errors == 0


def test_the_scale_is_chosen_on_one_third_and_certified_on_another(cubic):
    """Trials 0..999 fit, 1000..1999 choose the scale, 2000..2999 certify it: the counts
    in the data file are recomputed here from the table, split by trial index."""
    result, table, _ = cubic
    phi = np.stack(table["features"].to_numpy())  # (N, 2)
    inside = result.region.contains(phi)
    trial = table["trial"].to_numpy()
    n_third = N // 3
    assert (result.n_fit, result.n_select, result.n_holdout) == (n_third, n_third, n_third)
    certify = inside & (trial >= 2 * n_third)
    select = inside & (trial >= n_third) & (trial < 2 * n_third)
    assert result.soundness.trials == int(certify.sum()) > 500
    assert result.settings["scale_selection"]["trials"] == int(select.sum())
    # the selection aims at 0.995 (halfway to 1) so that the certificate at 0.99 holds
    assert result.settings["scale_selection"]["lower95"] >= 0.99


def test_soundness_interval_covers_the_fresh_rate(cubic, cubic_fresh):
    result = cubic[0]
    fresh = cubic_fresh.soundness
    assert fresh.trials > 500
    assert result.soundness.lower <= fresh.rate <= result.soundness.upper
    assert fresh.lower >= 0.99  # the certificate holds on samples it never saw
    assert cubic_fresh.within_eps_at_dt_min.rate >= 0.95
    doc = cubic_fresh.as_dict()
    assert doc["primitive"] == "toy" and doc["samples"] == 1000
    assert set(doc["soundness"]) >= {"rate", "lower95", "upper95"}
    with pytest.raises(OutOfRangeError, match="seed=0 not in any seed but the estimate's"):
        validate_roa(result, n_samples=10, seed=SEED)


def test_coverage_matches_the_analytic_value(cubic, cubic_fresh):
    """Success ⟺ x0 in the unit box (up to a thin slow layer at its edge), so the true
    coverage P(x0 ∈ S | success) is area(S) / area(unit box) = area(S) / 4."""
    result = cubic[0]
    truth = float(np.prod(result.region.upper - result.region.lower)) / 4.0
    for cov in (result.coverage, cubic_fresh.coverage):
        assert cov.lower - 0.02 <= truth <= cov.upper + 0.02


def test_envelope_bounds_the_analytic_flow_and_its_rate(cubic):
    """The fitted (M, α) must bound the exact, noise-free flow from every start in S
    wherever e > ε; the rate cannot beat the true asymptotic rate 1 by much."""
    result = cubic[0]
    assert 0.7 <= result.alpha_per_s <= 1.05
    assert 1.0 <= result.m <= 8.0
    tau = np.linspace(0.0, 8.0, 801)
    lo, hi = result.region.lower, result.region.upper
    g1, g2 = np.meshgrid(np.linspace(lo[0], hi[0], 15), np.linspace(lo[1], hi[1], 15))
    for x0 in np.column_stack([g1.ravel(), g2.ravel()]):
        e = np.linalg.norm(flow(x0, tau, 1.0, True), axis=1)
        d = np.hypot(np.linalg.norm(x0), result.deviation_floor)
        bound = result.m * d * np.exp(-result.alpha_per_s * tau)
        above = e > result.epsilon
        assert np.all(e[above] <= bound[above] * (1 + 1e-9)), x0


@pytest.mark.slow
def test_linear_toy_gives_back_m_and_alpha():
    result, _ = estimate_roa(
        FACTORY, {"cubic": False, "rate_per_s": 2.0}, n_samples=N, seed=SEED, progress=False
    )
    # Noise lifts the normalised trace where e is near ε by at most log 2 (ε margin 2):
    # tolerances 10 % on α and [1, 1.6] on M.
    assert result.alpha_per_s == pytest.approx(2.0, rel=0.1)
    assert 1.0 <= result.m <= 1.6
    # C = the unit box is the safe RoA.
    assert np.all(result.region.lower > -1.0) and np.all(result.region.upper < 1.0)
    assert result.soundness.rate >= 0.99


@pytest.mark.slow
def test_a_dead_time_is_measured_from_and_counted_in_dt_min():
    """The linear toy holding still for 1.5 s before it decays at α = 2: the envelope is
    fitted from the dead time (M and α as without one), and Δt_min counts it."""
    params = {"cubic": False, "rate_per_s": 2.0, "delay_s": 1.5, "horizon_s": 9.5}
    result, table = estimate_roa(FACTORY, params, n_samples=N, seed=SEED, progress=False)
    assert result.dead_time
    assert np.allclose(table["dead_s"], 1.5)
    assert result.alpha_per_s == pytest.approx(2.0, rel=0.1)
    assert 1.0 <= result.m <= 1.6
    assert result.soundness.rate >= 0.99 and result.within_eps_at_dt_min.rate >= 0.95
    # The same runs labelled as if the loop acted from t0: an envelope that has to cover
    # the 1.5 s plateau (M >= e^{1.5 α}), or runs that miss it.
    blind = table.assign(dead_s=0.0)
    from mp_ompl.identify.estimate import fit_roa

    naive = fit_roa(
        blind,
        primitive="toy",
        feature_id=result.feature_id,
        feature_names=result.feature_names,
        feature_units=result.feature_units,
        campaign_seed=SEED,
    )
    assert not naive.dead_time
    assert naive.m > 5.0 * result.m or naive.alpha_per_s < 0.5 * result.alpha_per_s


def test_data_file_round_trip_and_what_it_builds(cubic):
    result, _, out = cubic
    path = out / "toy.json"
    doc = json.loads(path.read_text())
    assert doc["format"] == FORMAT and doc["format_version"] == 1
    for key in (
        "feature_names",
        "region",
        "m",
        "alpha_per_s",
        "epsilon",
        "n_samples",
        "campaign_seed",
        "soundness",
        "coverage",
        "code_version",
    ):
        assert key in doc
    assert set(doc["soundness"]) >= {"rate", "lower95", "upper95"}
    # what it ran on: mp-ompl and what it requires, directly (numpy) or not
    assert doc["stack"]["numpy"] == np.__version__ and "mp-ompl" in doc["stack"]
    loaded = IdentifiedRoa.load(path)
    assert loaded == result
    # The StateSet and the convergence the primitive takes.
    feats = CoordinateFeatures((0, 1), ("x1", "x2"))
    s = loaded.state_set(feats)
    assert isinstance(s, Box)
    pts = np.random.default_rng(3).uniform(-1.3, 1.3, size=(500, 2))
    assert [s.contains(p, np.empty(0)) for p in pts] == loaded.region.contains(pts).tolist()
    conv = loaded.convergence()
    assert isinstance(conv, FlooredExponentialConvergence)
    prim = ToyPrimitive(1.5)
    prim.safe_roa, prim.roa, prim.convergence = s, s, conv
    x0 = np.array([0.5, -0.3])
    dt = prim.dt_min(x0, np.empty(0))
    np.testing.assert_array_equal(prim.transfer(x0, [], 0.0, dt), [0.0, 0.0])
    np.testing.assert_array_equal(prim.transfer(x0, [], 0.0, 0.5 * dt), x0)  # too early
    with pytest.raises(UnknownNameError, match="feature map for toy"):
        loaded.state_set(CoordinateFeatures((1, 0), ("x2", "x1")))


def test_figures_are_written(cubic):
    out = cubic[2]
    for name in ("toy_starts.png", "toy_envelope.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_ellipsoid_family_and_wilson(cubic):
    _, table, _ = cubic
    from mp_ompl.identify import fit_roa

    result = fit_roa(
        table,
        primitive="toy",
        feature_id="coords[0, 1]",
        feature_names=("x1", "x2"),
        feature_units=("", ""),
        campaign_seed=SEED,
        config=FitConfig(family="ellipsoid", interval_method="wilson"),
    )
    r = np.asarray(result.region.extent_high)
    c = np.asarray(result.region.center)
    # The largest axis-aligned ellipse inside the unit box touches it: semi-axes ~ 1. Where
    # it pokes out by less than a growth step, the failing sliver holds too few held-out
    # starts to be seen (a limit of any sample-based certificate): 3 % slack.
    assert np.all(np.abs(c) + r < 1.03) and np.all(r > 0.85)
    assert result.soundness.method == "wilson" and result.meets_target


def test_peeling_recovers_the_basin_too(cubic):
    """The cubic toy's basin is a box: peeling from the starts' bounding box (±1.3)
    finds its faces as growing about the centre does, at scale 1."""
    result, table, _ = cubic
    from mp_ompl.identify import fit_roa

    peeled = fit_roa(
        table,
        primitive="toy",
        feature_id="coords[0, 1]",
        feature_names=("x1", "x2"),
        feature_units=("", ""),
        campaign_seed=SEED,
        config=FitConfig(search="peel"),
    )
    lo, hi = peeled.region.lower, peeled.region.upper
    assert np.all(lo > -1.0) and np.all(hi < 1.0)
    assert np.all(lo < -0.9) and np.all(hi > 0.9)
    assert peeled.meets_target and peeled.scale == 1.0
    assert peeled.settings["search"] == "peel"
    assert peeled.coverage.rate >= result.coverage.rate - 0.05


@pytest.mark.slow
def test_a_floor_the_basin_does_not_have_is_caught_by_the_certificate(cubic):
    """Flooring x1's lower face puts it at the lowest start (-1.3), beyond the basin's
    face at -1: the certificate is measured on the floored S, so it fails, whatever the
    search, instead of certifying a box the primitives would then extend."""
    _, table, _ = cubic
    from mp_ompl.identify import fit_roa

    for search in ("grow", "peel"):
        floored = fit_roa(
            table,
            primitive="toy",
            feature_id="coords[0, 1]",
            feature_names=("x1", "x2"),
            feature_units=("", ""),
            campaign_seed=SEED,
            config=FitConfig(search=search, floor_features=(0,)),
        )
        assert floored.region.lower[0] < -1.25
        assert not floored.meets_target and floored.soundness.lower < 0.9
    with pytest.raises(OutOfRangeError, match=r"floor_features=\(2,\) not in indices < 2"):
        fit_roa(
            table,
            primitive="toy",
            feature_id="coords[0, 1]",
            feature_names=("x1", "x2"),
            feature_units=("", ""),
            campaign_seed=SEED,
            config=FitConfig(floor_features=(2,)),
        )


@pytest.mark.slow
def test_an_upper_face_held_beyond_the_basin_is_caught_by_the_certificate(cubic):
    """What S must admit for the graph's sake (``upper_minimums``) is not assumed safe:
    with x1's upper face held at 1.25, past the basin's face at 1, the held-out starts
    between the two fail, and the certificate says so whatever the search."""
    _, table, _ = cubic
    from mp_ompl.identify import fit_roa

    kw = dict(
        primitive="toy",
        feature_id="coords[0, 1]",
        feature_names=("x1", "x2"),
        feature_units=("", ""),
        campaign_seed=SEED,
    )
    for search in ("grow", "peel"):
        held = fit_roa(table, **kw, config=FitConfig(search=search, upper_minimums=((0, 1.25),)))
        assert held.region.upper[0] >= 1.25
        assert not held.meets_target and held.soundness.lower < 0.95
    with pytest.raises(OutOfRangeError, match=r"^upper_minimums=\(\(2, 1\.0\),\) not in ind"):
        fit_roa(table, **kw, config=FitConfig(upper_minimums=((2, 1.0),)))


@pytest.mark.slow
def test_refitting_the_envelope_in_s_shrinks_m_and_keeps_the_target(cubic):
    result, table, _ = cubic
    from mp_ompl.identify import fit_roa

    refit = fit_roa(
        table,
        primitive="toy",
        feature_id="coords[0, 1]",
        feature_names=("x1", "x2"),
        feature_units=("", ""),
        campaign_seed=SEED,
        config=FitConfig(refit_envelope_in_s=True),
    )
    assert refit.m < 0.8 * result.m and refit.meets_target
    assert refit.soundness.lower >= 0.99 and refit.epsilon == result.epsilon


def test_function_features_build_a_region_set_in_both_backends(cubic):
    import dataclasses

    import casadi as ca

    from mp_ompl import CASADI
    from mp_ompl.identify import FunctionFeatures
    from mp_ompl.identify.region_set import RegionSet

    def swapped(x, xi, ops):  # features written once against ops
        return ops.vector([x[1], x[0]]) if ops.symbolic else np.array([x[1], x[0]])

    feats = FunctionFeatures(swapped, ("x2", "x1"), "toy.swapped", depends_on_args=False)
    result = dataclasses.replace(cubic[0], feature_id="toy.swapped", feature_names=("x2", "x1"))
    s = result.state_set(feats)
    assert isinstance(s, RegionSet) and not s.depends_on_args
    pts = np.random.default_rng(5).uniform(-1.3, 1.3, size=(300, 2))
    expect = result.region.contains(pts[:, ::-1])
    assert [s.contains(p, np.empty(0)) for p in pts] == expect.tolist()
    x = ca.SX.sym("x", 2)
    f = ca.Function("m", [x], [s.margins(x, ca.SX(0, 1), CASADI)])
    for p in pts[:20]:
        np.testing.assert_allclose(np.array(f(p)).ravel(), s.margins(p, np.empty(0)), atol=1e-12)


def test_the_exit_tube_is_what_the_flow_leaves_after_dt_min(cubic, cubic_fresh):
    """The toy's features are its coordinates and x* = 0: after Δt_min a converged run is
    within ε of 0, so the tube can't exceed ε much (the grid reads a little before Δt_min),
    and it can't be below the sensor noise (σ = 3 mm, the extreme of ~100 samples per run:
    about 2.5 σ)."""
    result = cubic[0]
    tube = cubic_fresh.exit_tube
    assert tube is not None and tube.feature_names == result.feature_names
    assert tube.n_runs >= 400 and tube.seed == SEED + 1
    for r in (*tube.below, *tube.above):
        assert 2.0 * 0.003 < r < 1.5 * result.epsilon, (tube, result.epsilon)
    # symmetric flow, symmetric noise: the two sides agree within sampling error
    np.testing.assert_allclose(tube.below, tube.above, rtol=0.5)


def test_a_table_whose_tube_was_recorded_over_other_features_is_refused(cubic):
    result, table, _ = cubic
    three = table.assign(tube_low=[np.zeros(15 * 3)] * len(table))  # 15 grid times, k = 3
    with pytest.raises(OutOfRangeError) as e:
        validate_table(result, three)
    assert str(e.value) == (
        f"tube_low size=45 not in 30 (15 grid times x the 2 features of {result.feature_id})"
    )


def test_a_tube_recorded_over_more_features_extends_the_tube_and_leaves_s_alone(cubic, cubic_fresh):
    """Recording |x| too (the toy's ``radius_feature``) changes neither the runs nor what S
    reads: the rates and the tube's (x1, x2) columns are the two-feature validation's. The
    radius of a run's state is at least each |x_i|, and never under x*'s (0), so its
    column is at least the others' and 0 below."""
    result = cubic[0]
    wide, table = validate_roa(
        result,
        n_samples=1000,
        seed=SEED + 1,
        progress=False,
        record_params={"radius_feature": True},
    )
    assert np.stack(table.features).shape == (1000, 3)
    assert wide.soundness == cubic_fresh.soundness
    assert wide.coverage == cubic_fresh.coverage
    tube, narrow = wide.exit_tube, cubic_fresh.exit_tube
    assert tube.feature_names == ("x1", "x2", "radius") and tube.n_runs == narrow.n_runs
    assert tube.below[:2] == narrow.below and tube.above[:2] == narrow.above
    assert tube.below[2] == 0.0
    assert max(*narrow.below, *narrow.above) <= tube.above[2] < 1.5 * np.sqrt(2) * result.epsilon


def test_recording_features_that_do_not_extend_s_is_refused_before_any_run(cubic):
    other = dataclasses.replace(cubic[0], feature_names=("y1", "y2"))
    with pytest.raises(OutOfRangeError) as e:
        validate_roa(other, n_samples=10, seed=SEED + 1, record_params={"radius_feature": True})
    assert str(e.value) == (
        "record_params={'radius_feature': True} features=('x1', 'x2', 'radius') not in "
        "features starting with S's ('y1', 'y2')"
    )
