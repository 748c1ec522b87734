"""``mp-ompl sim`` through the project's CLI dispatcher."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mp_ompl.cli
from sim.render import rendering_unavailable_reason
from sim.video import video_unavailable_reason

REQUIRED_KEYS = {
    "fell",
    "final_base_height",
    "sim_time_s",
    "wall_time_s",
    "real_time_factor",
    "mujoco_warnings",
}


@pytest.fixture
def main(monkeypatch: pytest.MonkeyPatch):
    """mp_ompl.cli.main with only this package's subcommand loaded (isolates these tests
    from the other subcommands' state of work)."""
    monkeypatch.setattr(mp_ompl.cli, "SUBCOMMAND_MODULES", ("sim.cli",))
    return mp_ompl.cli.main


def test_sim_is_registered_with_the_dispatcher() -> None:
    assert "sim.cli" in mp_ompl.cli.SUBCOMMAND_MODULES


def run_json(main, capsys, *args: str) -> dict:
    code = main(["sim", *args, "--json"])
    out = capsys.readouterr().out.strip().splitlines()
    assert code == 0 and len(out) == 1
    return json.loads(out[0])


def test_drop_passive_json(main, capsys) -> None:
    report = run_json(main, capsys, "--scenario", "drop", "--controller", "passive",
                      "--seed", "0", "--duration", "1.5")  # fmt: skip
    assert set(report) >= REQUIRED_KEYS
    assert report["fell"] is True and 0.2 < report["fall_time_s"] < 1.5
    assert 0.05 < report["final_base_height"] < 0.12
    assert report["sim_time_s"] == 1.5 and report["mujoco_warnings"] == 0
    assert report["wall_time_s"] > 0.0
    assert report["real_time_factor"] == pytest.approx(report["sim_time_s"] / report["wall_time_s"])
    assert report["log"] is None and report["video"] is None


def test_same_seed_same_report(main, capsys) -> None:
    a = run_json(main, capsys, "--duration", "0.4", "--seed", "5")
    b = run_json(main, capsys, "--duration", "0.4", "--seed", "5")
    for key in ("fell", "fall_time_s", "final_base_height", "final_max_speed"):
        assert a[key] == b[key]


def test_out_writes_log_and_video(main, capsys, tmp_path: Path) -> None:
    report = run_json(main, capsys, "--duration", "0.5", "--out", str(tmp_path / "run"))
    log = np.load(tmp_path / "run" / "log.npz")
    assert log["q"].shape == (501, 19) and log["v"].shape == (501, 18)
    assert log["foot_contacts"].shape == (501, 4) and log["foot_contacts"].dtype == bool
    assert log["tau_nm"].shape == (500, 12) and np.all(log["tau_nm"] == 0.0)
    np.testing.assert_allclose(log["time_s"][[0, -1]], [0.0, 0.5], atol=1e-12)
    assert log["q"][0, 2] == pytest.approx(0.5) and log["q"][-1, 2] < 0.2
    assert log["foot_contacts"][0].sum() == 0 and log["foot_contacts"][-1].all()
    np.testing.assert_allclose(np.linalg.norm(log["q"][:, 3:7], axis=1), 1.0, atol=1e-9)
    if rendering_unavailable_reason() is None and video_unavailable_reason() is None:
        video = Path(report["video"])
        assert video.is_file() and b"ftyp" in video.read_bytes()[:32]
    else:
        assert report["video"] is None
        assert "no video:" in capsys.readouterr().err


def test_human_readable_summary(main, capsys) -> None:
    assert main(["sim", "--duration", "0.3"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("drop / passive (seed 0): ") and "final base height" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenario", "moonwalk"], "scenario='moonwalk' not in {drop}"),
        (["--controller", "jedi"], "controller='jedi' not in {passive}"),
        (["--duration", "0"], "duration=0.0 not in (0, 600.0] s"),
        (["--duration", "nan"], "duration=nan not in (0, 600.0] s"),
        (["--seed", "-3"], "seed=-3 not in [0, 2**32)"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(main, capsys, args: list[str], message: str) -> None:
    assert main(["sim", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"mp-ompl sim: error: {message}"]


def test_sim_never_imports_ompl() -> None:
    code = (
        "import sys, sim.cli\n"
        "assert 'mujoco' not in sys.modules, 'importing the CLI must stay cheap'\n"
        "import argparse\n"
        "from sim.cli import run\n"
        "args = argparse.Namespace(scenario='drop', controller='passive', seed=0,"
        " duration=0.05, out=None, json=True)\n"
        "run(args)\n"
        "import sim.env, sim.render, sim.video, sim.runner\n"
        "assert not [m for m in sys.modules if m == 'ompl' or m.startswith('ompl.')]\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "ok"
