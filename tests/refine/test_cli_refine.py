"""``mp-ompl plan`` with --refine, --prune/--no-prune and --parallel."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from mp_ompl.cli import main

KEYS = {"cost_before", "cost_after", "nodes_before", "nodes_after"}


def plan_json(capsys, *args: str) -> dict:
    code = main(["plan", "--problem", "chain", "--json", "--time-limit", "2", *args])
    out = json.loads(capsys.readouterr().out)
    assert code == (0 if out["status"] == "exact" else 1)
    return out


@pytest.mark.parametrize("refine", ["nlp", "gradient", "none"])
@pytest.mark.parametrize("prune", ["--prune", "--no-prune"])
def test_every_step_can_be_switched(capsys, refine, prune):
    out = plan_json(capsys, "--seed", "3", "--refine", refine, prune)
    assert out.keys() >= KEYS
    assert out["refine"] == refine and out["prune"] == (prune == "--prune")
    assert out["cost"] == out["cost_after"] <= out["cost_before"]
    assert out["nodes_after"] == len(out["primitives"]) <= out["nodes_before"]
    if refine == "none" and prune == "--no-prune":
        assert out["cost_after"] == out["cost_before"]
    if refine != "none":
        assert out["cost_after"] < 0.9 * out["cost_before"]


def test_parallel_4_is_no_worse_than_the_same_four_seeds_one_after_another(capsys):
    par = plan_json(capsys, "--seed", "40", "--parallel", "4")
    one_by_one = [plan_json(capsys, "--seed", str(s)) for s in range(40, 44)]
    assert par["status"] == "exact" and par["parallel"] == 4
    assert par["cost"] <= min(o["cost"] for o in one_by_one)
    assert [w["seed"] for w in par["workers"]] == [40, 41, 42, 43]
    assert par["best_seed"] in range(40, 44)


def test_bad_refinement_flags_are_one_line_errors():
    for args, message in (
        (["--refine", "newton"], "refinement='newton' not in {nlp, gradient, none}"),
        (["--parallel", "0"], "--parallel=0 not in integers >= 1"),
    ):
        proc = subprocess.run(
            [sys.executable, "-m", "mp_ompl", "plan", "--problem", "chain", *args],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert proc.returncode == 2
        assert proc.stderr.strip().splitlines() == [f"mp-ompl plan: error: {message}"]
