"""Campaign trials with OMPL's planners are a function of their seed, not of their order."""

import math

import pytest

from loco.campaigns.definitions import campaign
from loco.campaigns.trial import campaign_trial


@pytest.mark.slow
def test_rrt_kick_stand_trials_rerun_in_the_other_order_give_the_same_rows():
    # One trial that replans once, one that replans several times (a 20 N·s kick).
    cells = [
        p
        for p in campaign("kick-stand").trial_params(1, "mpg", "rrt")
        if (p["impulse_ns"], p["direction_deg"]) in ((2.0, 0.0), (20.0, 330.0))
    ]
    assert len(cells) == 2
    first = [campaign_trial(p, 7) for p in cells]
    again = [campaign_trial(p, 7) for p in cells[::-1]][::-1]
    assert sum(row["replans"] for row in first) >= 5
    for a, b in zip(first, again, strict=True):
        assert math.isfinite(a.pop("plan_ms")) and math.isfinite(b.pop("plan_ms"))  # wall time
        assert a == b
