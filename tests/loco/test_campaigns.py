"""Robustness campaigns: grids, the trial, determinism across workers and resume, report,
and the CLI's one-line errors."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from loco.campaigns.definitions import CAMPAIGNS, campaign
from loco.campaigns.report import (
    by_level,
    compare_cells,
    comparison_markdown,
    summary_markdown,
    write_report,
)
from loco.campaigns.trial import campaign_trial
from mp_ompl.campaign import run_campaign
from mp_ompl.cli import main
from mp_ompl.errors import OutOfRangeError, UnknownNameError


def test_the_grids_are_the_issues():
    kicks = CAMPAIGNS["kick-stand"].cells()
    assert len(kicks) == 12 * 10  # 12 directions × 2-20 N·s in 2 N·s steps
    assert sorted({c["impulse_ns"] for c in kicks}) == [float(i) for i in range(2, 21, 2)]
    assert sorted({c["direction_deg"] for c in kicks}) == [30.0 * i for i in range(12)]
    pulls = CAMPAIGNS["leg-pull"].cells()
    assert {c["force_n"] for c in pulls} == {40.0, 60.0, 80.0, 100.0, 120.0, 140.0, 160.0}
    assert {c["pull_s"] for c in pulls} == {0.5, 1.0, 1.5, 2.0}
    assert {c["speed_mps"] for c in CAMPAIGNS["ledge"].cells()} == {
        0.0,
        0.25,
        0.5,
        0.75,
        1.0,
        1.25,
        1.5,
    }
    assert len(campaign("stones").grid(7)) == 7
    with pytest.raises(UnknownNameError, match=r"^campaign='dance' not in \{kick-stand, "):
        campaign("dance")
    with pytest.raises(
        OutOfRangeError, match=r"^trials_per_cell=0 not in integers in \[1, 1000\]$"
    ):
        campaign("stones").grid(0)


def test_success_per_level_carries_the_wilson_interval():
    table = pd.DataFrame(
        {
            "impulse_ns": [2.0] * 10 + [4.0] * 10,
            "success": [True] * 10 + [True] * 3 + [False] * 7,
            "error": [None] * 20,
        }
    )
    rates = by_level(table, "impulse_ns")
    assert [r.trials for r in rates] == [10, 10]
    # Newcombe (1998), Table I: 10/10 -> [0.7225, 1]; 3/10 -> [0.1078, 0.6032] (95 %)
    assert (round(rates[0].lower95, 4), rates[0].upper95) == (0.7225, 1.0)
    assert (round(rates[1].lower95, 4), round(rates[1].upper95, 4)) == (0.1078, 0.6032)


def test_cells_are_compared_by_disjoint_wilson_intervals():
    # (impulse, direction): mpg successes, fsm successes, of 10 each
    cells = {(4.0, 0.0): (10, 2), (4.0, 90.0): (5, 6), (8.0, 0.0): (0, 10), (8.0, 90.0): (9, 4)}
    rows = [
        {
            "campaign": "kick-stand",
            "method": method,
            "planner": "mpg",
            "impulse_ns": level,
            "direction_deg": d,
            "success": j < k,
            "error": None,
        }
        for (level, d), (k_mpg, k_fsm) in cells.items()
        for method, k in (("mpg", k_mpg), ("fsm", k_fsm))
        for j in range(10)
    ]
    table = pd.DataFrame(rows)
    comp = {c.cell: c for c in compare_cells(table, "kick-stand", "mpg/mpg")}
    # 10/10 -> [0.7225, 1] against 2/10 -> [0.0567, 0.5098]: disjoint
    assert comp[(4.0, 0.0)].verdict == "better"
    assert comp[(4.0, 90.0)].verdict == "tie"
    assert comp[(8.0, 0.0)].verdict == "worse"
    # 9/10 -> [0.5958, 0.9821] against 4/10 -> [0.1682, 0.6873]: they overlap
    assert comp[(8.0, 90.0)].verdict == "tie"
    assert round(comp[(8.0, 90.0)].ours.lower95, 4) == 0.5958
    md = "\n".join(comparison_markdown(table, "kick-stand"))
    assert "| mpg/mpg | 4 | 1 | 2 | 1 | 2 | 1 |" in md
    assert "worse: impulse_ns 8, direction_deg 0: 0/10 against 10/10" in md
    assert "not clearly better where fsm < 50 %: impulse_ns 8, direction_deg 90: 9/10" in md


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["campaign", "dance", "--method", "mpg"], "campaign='dance' not in {kick-stand,"),
        (["campaign", "ledge", "--method", "pray"], "method='pray' not in {mpg, fsm, single}"),
        (["campaign", "ledge", "--method", "mpg", "--planner", "prm"], "planner='prm' not in"),
        (["campaign", "ledge", "--method", "fsm", "--planner", "rrt"], "--planner='rrt' not in"),
        (["campaign", "ledge", "--method", "fsm", "--trials-per-cell", "0"], "trials_per_cell=0"),
    ],
)
def test_bad_campaign_input_is_one_line_and_exit_2(capsys, tmp_path, argv, message):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def _params(method: str) -> list[dict]:
    cells = [{"impulse_ns": 4.0, "direction_deg": 90.0}, {"impulse_ns": 20.0, "direction_deg": 0.0}]
    return [{"campaign": "kick-stand", "method": method, "planner": "mpg", **c} for c in cells * 2]


@pytest.mark.slow
def test_a_tiny_campaign_is_the_same_on_1_and_2_workers_and_after_a_resume(tmp_path):
    params = _params("single")
    serial = run_campaign(campaign_trial, params, seed=3, progress=False)
    dask = run_campaign(campaign_trial, params, seed=3, backend="dask", n_workers=2, progress=False)
    cols = [c for c in serial.columns if c != "wall_s"]
    pd.testing.assert_frame_equal(serial[cols], dask[cols])
    path = tmp_path / "t.parquet"
    run_campaign(campaign_trial, params[:2], seed=3, out_path=path, progress=False)  # "crash"
    resumed = run_campaign(
        campaign_trial, params, seed=3, out_path=path, resume=True, progress=False
    )
    pd.testing.assert_frame_equal(serial[cols], resumed[cols])
    # physics, not bookkeeping: the commanded Stand alone survives 4 N·s, not 20 N·s
    small = serial[serial["impulse_ns"] == 4.0]
    big = serial[serial["impulse_ns"] == 20.0]
    assert small["success"].all() and not small["fell"].any()
    assert big["fell"].all() and not big["success"].any()
    assert (serial["replans"] == 0).all() and serial["plan_ms"].isna().all()  # never plans


@pytest.mark.slow
def test_the_report_writes_figures_and_tables(tmp_path):
    rows = []
    for method, rate in (("fsm", 0.4), ("mpg", 0.8)):
        rng = np.random.default_rng(0)
        for level in (4.0, 8.0):
            for d in (0.0, 90.0):
                rows.append(
                    {
                        "campaign": "kick-stand",
                        "method": method,
                        "planner": "mpg",
                        "impulse_ns": level,
                        "direction_deg": d,
                        "fell": False,
                        "success": bool(rng.random() < rate),
                        "recover_s": 1.0,
                        "error": None,
                    }
                )
    pd.DataFrame(rows).to_parquet(tmp_path / "kick-stand-mix.parquet")
    paths = write_report(tmp_path)
    names = {p.name for p in paths}
    assert {"kick-stand-success.png", "kick-stand-directions.png", "report.md"} <= names
    assert "kick-stand-certified.png" in names
    md = (tmp_path / "report.md").read_text()
    # a table without uncertified_moves: the certified rate is unknown, not invented
    assert "| mpg/mpg | 4 |" in md and "unknown (table without uncertified_moves)" in md
    assert "| fsm | 4 |" in md and "| mpg/mpg | 4 |" in md  # 2 levels × 2 directions
    assert "| 4 | " in summary_markdown(pd.DataFrame(rows), ["kick-stand"])


@pytest.mark.slow
def test_ctrl_c_is_one_line_and_the_same_command_resumes(capsys, tmp_path, monkeypatch):
    """Ctrl-C in ``mp-ompl campaign`` exits 130 with one line; the trials finished before it
    are on disk as parts (no final table yet), and the same command runs only the rest."""
    import mp_ompl.campaign.engine as engine

    real, ran = engine.run_trial, []

    def interrupted(trial, index, seed, params, timeout_s):
        if len(ran) == 2:
            raise KeyboardInterrupt
        ran.append(index)
        return real(trial, index, seed, params, timeout_s)

    argv = [
        "campaign",
        "ledge",
        "--method",
        "single",
        "--trials-per-cell",
        "1",
        "--workers",
        "1",
        "--out",
        str(tmp_path),
    ]
    monkeypatch.setattr(engine, "run_trial", interrupted)
    assert main(argv) == 130
    assert capsys.readouterr().err == "mp-ompl campaign: interrupted\n"
    table = tmp_path / "ledge-single.parquet"
    assert not table.exists() and len(list(tmp_path.glob("*.parts/part-*.parquet"))) == 1

    def counting(trial, index, seed, params, timeout_s):
        ran.append(index)
        return real(trial, index, seed, params, timeout_s)

    monkeypatch.setattr(engine, "run_trial", counting)
    assert main(argv) == 0
    assert ran == [0, 1, 2, 3, 4, 5, 6]  # 0 and 1 before Ctrl-C, the rest on resume
    assert pd.read_parquet(table)["trial"].tolist() == list(range(7))
