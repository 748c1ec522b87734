"""The identification trial and its inputs: factories, malformed rollouts, bad settings."""

from __future__ import annotations

import numpy as np
import pytest

from mp_ompl.errors import MalformedArrayError, OutOfRangeError, UnknownNameError
from mp_ompl.identify import FitConfig, fit_roa, identification_trial, tracking_errors
from mp_ompl.identify.estimate import run_identification_campaign
from mp_ompl.identify.system import ClosedLoopRun, IdentificationSystem, build_system, load_factory
from mp_ompl.identify.toy import FACTORY, toy_system

HERE = __name__


def broken_rollout_system(kind: str = "shape") -> IdentificationSystem:
    """The toy with a rollout that returns nonsense for every other seed."""
    base = toy_system()

    def rollout(x0, xi, t0_s, rng):
        run = base.rollout(x0, xi, t0_s, rng)
        if rng.uniform() < 0.5:
            return run
        if kind == "shape":
            return ClosedLoopRun(run.times_s, run.states[:, :1], True)
        return ClosedLoopRun(run.times_s[::-1], run.states, True)

    return base._replace(rollout=rollout)


def not_a_system():
    return 42


def test_trial_outputs_are_the_measured_run():
    out = identification_trial({"system": FACTORY, "noise": 0.0}, 7)
    sysm = build_system(FACTORY, {"noise": 0.0})
    start = sysm.sample_start(np.random.default_rng(7))
    np.testing.assert_array_equal(out["x0"], start.x0)
    np.testing.assert_array_equal(out["features"], start.x0)
    assert out["d0"] == pytest.approx(np.linalg.norm(start.x0))
    # Noise-free cubic toy: e(t) is the norm of the exact flow.
    from mp_ompl.identify.toy import flow

    np.testing.assert_allclose(
        out["err"], np.linalg.norm(flow(start.x0, out["tau_s"], 1.0, True), axis=1)
    )
    inside = bool(np.all(np.abs(start.x0) < 1.0))
    assert out["rollout_safe"] == inside == out["in_safe_set"]
    e = tracking_errors(
        sysm.primitive, start.x0, np.empty(0), out["tau_s"], np.zeros((out["tau_s"].size, 2))
    )
    assert np.all(e == 0.0)


def test_factory_names_are_checked():
    with pytest.raises(UnknownNameError, match="system factory='toy'"):
        load_factory("toy")
    with pytest.raises(UnknownNameError, match="system factory module='no_such_module_xyz'"):
        load_factory("no_such_module_xyz:f")
    with pytest.raises(UnknownNameError, match=r"system factory in mp_ompl\.identify\.toy='nope'"):
        load_factory("mp_ompl.identify.toy:nope")
    with pytest.raises(OutOfRangeError, match=r"not_a_system\(\) result='int'"):
        build_system(f"{HERE}:not_a_system", {})


@pytest.mark.parametrize(
    ("kind", "message"), [("shape", "rollout (times_s, states)"), ("order", "rollout times_s")]
)
def test_malformed_rollouts_are_recorded_and_counted(kind, message):
    table = run_identification_campaign(
        f"{HERE}:broken_rollout_system", {"kind": kind}, n_samples=40, seed=2, progress=False
    )
    bad = table["error"].notna()
    assert 5 < int(bad.sum()) < 35
    assert table.loc[bad, "error"].str.startswith(f"MalformedArrayError: {message}").all()
    assert issubclass(MalformedArrayError, ValueError)
    result = fit_roa(
        table,
        primitive="toy",
        feature_id="coords[0, 1]",
        feature_names=("x1", "x2"),
        feature_units=("", ""),
        campaign_seed=2,
        config=FitConfig(target=0.5),
    )
    assert result.n_trial_errors == int(bad.sum())


def test_bad_settings_and_tables():
    with pytest.raises(OutOfRangeError, match=r"^target=1\.0 not in \(0, 1\)$"):
        FitConfig(target=1.0)
    with pytest.raises(OutOfRangeError, match="interval_method='exact'"):
        FitConfig(interval_method="exact")
    with pytest.raises(OutOfRangeError, match="family='sphere'"):
        FitConfig(family="sphere")
    with pytest.raises(OutOfRangeError, match=r"^search='rake' not in grow\|peel$"):
        FitConfig(search="rake")
    with pytest.raises(
        OutOfRangeError, match=r"^family='ellipsoid' not in box \(search='peel' peels boxes\)$"
    ):
        FitConfig(search="peel", family="ellipsoid")
    with pytest.raises(OutOfRangeError, match=r"^peel_fraction=0\.0 not in \(0, 0\.5\)$"):
        FitConfig(peel_fraction=0.0)
    with pytest.raises(OutOfRangeError, match=r"^floor_features=\(-1,\) not in feature"):
        FitConfig(floor_features=(-1,))
    with pytest.raises(OutOfRangeError, match=r"^family='ellipsoid' not in box \(floor_"):
        FitConfig(floor_features=(0,), family="ellipsoid")
    with pytest.raises(
        OutOfRangeError, match=r"^upper_minimums=\(\(0, nan\),\) not in \(index >= 0, finite"
    ):
        FitConfig(upper_minimums=((0, float("nan")),))
    with pytest.raises(OutOfRangeError, match=r"^family='ellipsoid' not in box \(upper_min"):
        FitConfig(upper_minimums=((0, 1.0),), family="ellipsoid")
    with pytest.raises(
        OutOfRangeError,
        match=r"^select_fraction=0\.6 not in \[0, 1 - holdout_fraction\) = \[0, 0\.5\)$",
    ):
        FitConfig(holdout_fraction=0.5, select_fraction=0.6)
    with pytest.raises(OutOfRangeError, match=r"^select_target=1\.0 not in \(0, 1\) or None$"):
        FitConfig(select_target=1.0)
    import pandas as pd

    with pytest.raises(OutOfRangeError, match="campaign table columns"):
        fit_roa(
            pd.DataFrame({"trial": [0]}),
            primitive="p",
            feature_id="f",
            feature_names=("a",),
            feature_units=("",),
            campaign_seed=0,
        )
