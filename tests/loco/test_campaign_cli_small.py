"""``mp-ompl campaign``: its help, and trying a campaign small before running it all."""

from __future__ import annotations

import pandas as pd
import pytest

import loco.cli.campaign as campaign_cli
from loco.cli.campaign import selected_trials
from mp_ompl.cli import main
from mp_ompl.errors import OutOfRangeError


def test_help_describes_the_command_in_whole_sentences(capsys):
    with pytest.raises(SystemExit):
        main(["campaign", "--help"])
    text = capsys.readouterr().out
    description = text.split("\n\n")[1]
    assert description.startswith("Run a seeded Monte Carlo robustness campaign")
    assert description.rstrip().endswith("figures and summary.")
    for option in ("--cells", "--max-trials", "--list-cells"):
        assert option in description or option in text


def test_selection_covers_the_grid_before_repeating_a_cell():
    assert selected_trials(4, 3, None, None) is None
    # trial c * 3 + r is repetition r of cell c
    assert selected_trials(4, 3, None, 5) == [0, 3, 6, 9, 1]
    assert selected_trials(4, 3, "2,0", None) == [6, 0, 7, 1, 8, 2]
    assert selected_trials(4, 3, "2,0", 3) == [6, 0, 7]
    for bad in ("4", "1,1", "x", "-1"):
        with pytest.raises(OutOfRangeError, match="--cells="):
            selected_trials(4, 3, bad, None)


def _quick_trial(params, seed):
    """Stands in for the simulation: the CLI's selection and table are what is tested."""
    return {"success": float(params["speed_mps"]) < 1.0, "seed_mod": seed % 97}


def test_a_small_try_then_the_same_command_without_limits_runs_the_rest(
    capsys, tmp_path, monkeypatch
):
    monkeypatch.setattr(campaign_cli, "_trial", lambda: _quick_trial)
    base = [
        "campaign",
        "ledge",
        "--method",
        "single",
        "--trials-per-cell",
        "2",
        "--workers",
        "1",
        "--out",
        str(tmp_path),
        "--json",
    ]
    assert main([*base, "--cells", "1,4", "--max-trials", "3"]) == 0
    capsys.readouterr()
    table = pd.read_parquet(tmp_path / "ledge-single.parquet")
    assert table["trial"].tolist() == [2, 3, 8]  # cells 1 and 4, then cell 1 again
    assert table["speed_mps"].tolist() == [0.25, 0.25, 1.0]
    assert main(base) == 0
    full = pd.read_parquet(tmp_path / "ledge-single.parquet")
    assert full["trial"].tolist() == list(range(14))
    pd.testing.assert_frame_equal(
        full.set_index("trial").loc[[2, 3, 8]].drop(columns="wall_s"),
        table.set_index("trial").drop(columns="wall_s"),
    )
    assert main([*base, "--max-trials", "0"]) == 2
    assert "--max-trials=0 not in integers >= 1" in capsys.readouterr().err


def test_list_cells_prints_the_grid(capsys):
    assert main(["campaign", "ledge", "--method", "single", "--list-cells"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "0 speed_mps=0.0" and lines[-1] == "6 speed_mps=1.5"
