"""``mp-ompl plan``: JSON output, exit codes, one-line errors, quiet exit."""

import json
import subprocess
import sys

import pytest

from mp_ompl.cli import main


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mp_ompl", *args], capture_output=True, text=True, timeout=120
    )


def test_plan_chain_json(capsys):
    code = main(["plan", "--problem", "chain", "--json", "--seed", "1"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert out["status"] == "exact"
    assert out["primitives"][-1] == "dock"
    assert {"status", "primitives", "cost", "time_s", "planner"} <= out.keys()
    assert out["cost"] > 4.4


def test_plan_unreachable_is_not_exact_and_exits_1(capsys):
    code = main(["plan", "--problem", "unreachable", "--time-limit", "0.1", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["status"] in ("approximate", "timeout")
    assert code == 1


def test_plan_with_ompl_planner(capsys):
    code = main(
        ["plan", "--problem", "chain", "--planner", "kpiece", "--time-limit", "5", "--json"]
    )
    assert code == 0
    assert json.loads(capsys.readouterr().out)["status"] == "exact"


def test_readable_summary(capsys):
    assert main(["plan", "--problem", "chain"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("chain: exact in ")
    assert "dock(y=2 m)" in text


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--problem", "maze"],
            "problem='maze' not in {chain, unreachable, deep-4, deep-8, deep-16, deep-32, a1}",
        ),
        (
            ["--problem", "chain", "--planner", "prm"],
            "planner='prm' not in {mpg, rrt, kpiece, est}",
        ),
        (["--problem", "chain", "--time-limit", "-1"], "--time-limit=-1.0 not in (0, 3600] s"),
        (["--problem", "chain", "--p", "2"], "p=2.0 not in [0, 1]"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message):
    proc = run_cli("plan", *args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert lines == [f"mp-ompl plan: error: {message}"]
    assert "Traceback" not in proc.stderr


def test_plan_deep_8_from_the_shell():
    proc = run_cli("plan", "--problem", "deep-8", "--seed", "3", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["status"] == "exact" and out["primitives"][-1] == "finish"
    assert len(out["primitives"]) >= 9


def test_subprocess_run_prints_no_nanobind_leak_lines():
    proc = run_cli("plan", "--problem", "chain", "--json")
    assert proc.returncode == 0
    json.loads(proc.stdout)
    assert "leaked" not in proc.stderr
    assert proc.stderr == ""
