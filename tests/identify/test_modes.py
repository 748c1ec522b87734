"""S with several modes: a cluster of starts far from the others gets a region of its own."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from mp_ompl.errors import OutOfRangeError
from mp_ompl.identify import FitConfig, IdentifiedRoa, RegionUnion, fit_roa

TAU_S = np.linspace(0.0, 3.0, 61)


def _table(seed: int = 3, n: int = 6000) -> pd.DataFrame:
    """Starts in two modes, as a campaign table: a square of upright starts that succeed
    inside |φ| < 0.5 and fall outside it, and a tight cluster at (3, 0) — a robot resting on
    the ground — from which every run succeeds. Safe runs decay as 0.2 e^{-2τ} + noise."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        if rng.random() < 0.1:
            phi = np.array([3.0, 0.0]) + rng.normal(scale=0.01, size=2)
            safe = True
        else:
            phi = rng.uniform(-1.0, 1.0, size=2)
            safe = bool(np.all(np.abs(phi) < 0.5))
        err = 0.2 * np.exp(-2.0 * TAU_S) + 0.002 * rng.random(TAU_S.size)
        rows.append(
            {
                "trial": i,
                "error": None,
                "tau_s": TAU_S,
                "err": err,
                "d0": float(err[0]),
                "features": phi,
                "rollout_safe": safe,
                "in_safe_set": True,
            }
        )
    return pd.DataFrame(rows)


def _fit(table: pd.DataFrame, config: FitConfig) -> IdentifiedRoa:
    return fit_roa(
        table,
        primitive="toy",
        feature_id="toy.v1",
        feature_names=("a", "b"),
        feature_units=("", ""),
        campaign_seed=3,
        config=config,
    )


@pytest.mark.slow
@pytest.mark.parametrize("search", ["grow", "peel"])
def test_a_resting_mode_enters_s_only_with_its_own_centre(search):
    table = _table()
    one = _fit(table, FitConfig(search=search))
    # the centre named roughly (the data sit at (3, 0)): its region grows about the data
    two = _fit(table, FitConfig(extra_centers=((2.7, 0.2),), search=search))
    cluster = np.array([[3.0, 0.0], [3.01, -0.01]])
    # Without the named mode, growing about the upright centre leaves the cluster out;
    # peeling, which maximises the rate and not the coverage, ends in the cluster alone.
    assert one.region.contains(cluster).all() == (search == "peel")
    assert isinstance(two.region, RegionUnion) and two.region.contains(cluster).all()
    assert two.region.contains(np.array([[0.0, 0.0]]))[0]
    assert not two.region.contains(np.array([[0.8, 0.0], [1.5, 0.0]])).any()  # no bridge
    assert two.soundness.lower >= 0.99 and two.meets_target
    assert two.coverage.rate > 0.9 > one.coverage.rate
    assert IdentifiedRoa.from_dict(two.to_dict()) == two


@pytest.mark.slow
def test_a_mode_without_data_is_dropped_and_bad_centres_are_rejected():
    table = _table()
    lonely = _fit(table, FitConfig(extra_centers=((-20.0, 40.0),)))
    assert not isinstance(lonely.region, RegionUnion)  # nothing was tested there
    with pytest.raises(OutOfRangeError, match="extra_centers"):
        FitConfig(extra_centers=((float("nan"), 0.0),))
    with pytest.raises(OutOfRangeError, match="extra_centers"):
        _fit(table, FitConfig(extra_centers=((1.0, 2.0, 3.0),)))


@pytest.mark.slow
def test_validation_counts_a_start_outside_c_as_outside_s():
    """S = C ∩ region in the fit and in validation alike: a start outside C fails (its
    first sample leaves C) whatever its features, and must not count against S. (The
    validation once counted them: Stand's fresh soundness read 375/396 for 375/379.)"""
    from mp_ompl.identify.estimate import validate_table

    result = _fit(_table(), FitConfig())
    fresh = _table(seed=4, n=2000)
    base = validate_table(result, fresh)
    outside_c = np.arange(len(fresh)) % 5 == 0  # a fifth of the starts, e.g. a foot up
    fresh["x0_in_safe_set"] = ~outside_c
    fresh.loc[outside_c, "rollout_safe"] = False
    v = validate_table(result, fresh)
    inside = result.region.contains(np.stack(fresh["features"].to_numpy()))
    assert v.soundness.trials == int((inside & ~outside_c).sum()) < base.soundness.trials
    assert v.soundness.rate >= 0.99 and v.soundness.successes == v.soundness.trials - int(
        (inside & ~outside_c & ~fresh["rollout_safe"].to_numpy(bool)).sum()
    )
