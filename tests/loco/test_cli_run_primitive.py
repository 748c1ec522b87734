"""``mp-ompl run-primitive``: errors are one line with the allowed set or range."""

from __future__ import annotations

import json

import numpy as np
import pytest

from control.model import default_robot
from mp_ompl.cli import main


def _error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_unknown_primitive_lists_the_names(capsys):
    with pytest.raises(SystemExit) as exc:  # argparse's choices: exit 2, one line
        main(["run-primitive", "jump"])
    assert exc.value.code == 2
    line = _error_line(capsys)
    assert "invalid choice: 'jump'" in line and "'lie', 'stand', 'walk', 'land'" in line


def test_unknown_argument_key_lists_the_keys(capsys):
    assert main(["run-primitive", "walk", "--arg", "speed=0.2"]) == 2
    assert _error_line(capsys) == (
        "mp-ompl run-primitive: error: argument of walk='speed' not in {h, vx, vy, wz}"
    )


def test_argument_out_of_range_gives_the_range(capsys):
    assert main(["run-primitive", "stand", "--arg", "h=0.42"]) == 2
    lo, hi = default_robot().stand_args.low[0], default_robot().stand_args.high[0]
    assert (
        _error_line(capsys)
        == f"mp-ompl run-primitive: error: stand.h=0.42 not in [{lo:g}, {hi:g}] m"
    )


def test_primitive_without_arguments_rejects_any(capsys):
    assert main(["run-primitive", "land", "--arg", "h=0.3"]) == 2
    assert "argument of land='h' not in {}" in _error_line(capsys)


def test_malformed_argument_and_bad_duration(capsys):
    assert main(["run-primitive", "stand", "--arg", "h"]) == 2
    assert "--arg='h' not in KEY=VALUE" in _error_line(capsys)
    assert main(["run-primitive", "stand", "--arg", "h=abc"]) == 2
    assert "--arg h='abc' not in numbers" in _error_line(capsys)
    assert main(["run-primitive", "stand", "--duration", "-1"]) == 2
    assert "duration_s=-1.0 not in (0, 600] s" in _error_line(capsys)


def test_unknown_start_lists_the_starts(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run-primitive", "stand", "--start", "sitting"])
    assert exc.value.code == 2
    assert "'lying', 'standing', 'airborne'" in _error_line(capsys)


@pytest.mark.slow
def test_json_summary_and_out_files(capsys, tmp_path):
    code = main(
        [
            "run-primitive",
            "stand",
            "--arg",
            "h=0.22",
            "--duration",
            "1.0",
            "--json",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("fell", "tracking", "controller_ms", "real_time_factor", "qp_failures"):
        assert key in out
    assert set(out["tracking"]) == {"h", "theta_x", "theta_y", "theta_z"}
    assert set(out["controller_ms"]) == {"median", "p99"}
    assert out["fell"] is False and out["qp_failures"] == 0
    assert out["args"]["h"] == 0.22
    log = np.load(tmp_path / "log.npz")
    assert log["q"].shape == (1000, 19) and log["tau_nm"].shape == (1000, 12)
    assert json.loads((tmp_path / "summary.json").read_text())["fell"] is False


@pytest.mark.slow
def test_same_seed_same_run(capsys):
    runs = []
    for _ in range(2):
        assert (
            main(
                [
                    "run-primitive",
                    "land",
                    "--start",
                    "airborne",
                    "--duration",
                    "0.6",
                    "--json",
                    "--seed",
                    "3",
                ]
            )
            == 0
        )
        summary = json.loads(capsys.readouterr().out)
        runs.append((summary["final_base_height_m"], summary["tracking"]["speed"]))
    assert runs[0] == runs[1]
