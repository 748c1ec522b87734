"""``mp-ompl sim`` through the project's CLI dispatcher."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest

import mp_ompl.cli
from sim.cli import VIDEO_FPS, VIDEO_HEIGHT, VIDEO_WIDTH
from sim.render import rendering_unavailable_reason
from sim.video import video_unavailable_reason

#: Why this machine makes no video (None: it does). The bundled ffmpeg is always there.
RENDER_REASON = rendering_unavailable_reason() or video_unavailable_reason()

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


def test_the_report_is_the_simulators_state_and_the_same_for_the_same_seed(main, capsys) -> None:
    from sim.initial_states import airborne_state
    from sim.quadruped_sim import QuadrupedSim

    a = run_json(main, capsys, "--duration", "0.4", "--seed", "5")
    b = run_json(main, capsys, "--duration", "0.4", "--seed", "5")
    keys = ("fell", "fall_time_s", "final_base_height", "final_max_speed")
    assert [a[k] for k in keys] == [b[k] for k in keys]
    # The drop draws nothing at random: another seed gives the same report.
    c = run_json(main, capsys, "--duration", "0.4", "--seed", "6")
    assert [a[k] for k in keys] == [c[k] for k in keys]
    # What it reports is the simulator's own state after 400 passive steps from 0.5 m.
    sim = QuadrupedSim("flat", 5, initial_state=airborne_state(height_m=0.5))
    for _ in range(400):
        sim.step_passive()
    assert a["final_base_height"] == sim.base_height_m
    assert a["final_max_speed"] == float(np.abs(sim.v).max())
    assert a["fell"] is sim.has_fallen and a["fall_time_s"] == sim.fall_time_s
    assert a["steps"] == 400
    # and that state has come down: below the height free fall reaches in 0.2 s
    assert a["final_base_height"] < 0.5 - 0.5 * 9.81 * 0.2**2


def check_log(path: Path) -> None:
    """log.npz of a 0.5 s passive drop from 0.5 m: shapes, times, a fall, unit quaternions."""
    log = np.load(path)
    assert log["q"].shape == (501, 19) and log["v"].shape == (501, 18)
    assert log["foot_contacts"].shape == (501, 4) and log["foot_contacts"].dtype == bool
    assert log["tau_nm"].shape == (500, 12) and np.all(log["tau_nm"] == 0.0)
    np.testing.assert_allclose(log["time_s"][[0, -1]], [0.0, 0.5], atol=1e-12)
    assert log["q"][0, 2] == pytest.approx(0.5) and log["q"][-1, 2] < 0.2
    assert log["foot_contacts"][0].sum() == 0 and log["foot_contacts"][-1].all()
    np.testing.assert_allclose(np.linalg.norm(log["q"][:, 3:7], axis=1), 1.0, atol=1e-9)


#: Frames of a 0.5 s run: one at t = 0, then one every round(1000 / 30) = 33 physics steps.
FRAMES_IN_HALF_A_SECOND = 1 + 500 // round(1000 / VIDEO_FPS)


@pytest.mark.usefixtures("needs_rendering")  # skips (or fails, see conftest)
def test_out_writes_log_and_a_video_that_decodes(main, capsys, tmp_path: Path) -> None:
    """Rendering path: log.npz, and an MP4 of 16 frames of 320x240 showing a robot that
    falls (first and last frames differ), and no "no video" line."""
    code = main(["sim", "--duration", "0.5", "--out", str(tmp_path / "run"), "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    report = json.loads(captured.out.strip().splitlines()[-1])
    assert "no video" not in captured.err
    check_log(tmp_path / "run" / "log.npz")
    video = Path(report["video"])
    assert video == tmp_path / "run" / "video.mp4"
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    assert tuple(meta["size"]) == (VIDEO_WIDTH, VIDEO_HEIGHT)
    frames = [np.frombuffer(f, np.uint8).reshape(VIDEO_HEIGHT, VIDEO_WIDTH, 3) for f in reader]
    assert len(frames) == FRAMES_IN_HALF_A_SECOND == 16
    assert all(f.std() > 10.0 for f in frames)  # rendered scenes, not blank frames
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 1.0


def no_render_run(out_dir: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    """``mp-ompl sim --out`` in a subprocess with ``MUJOCO_GL=disable`` and no display: the
    no-rendering path, forced even on a machine that could render."""
    code = (
        "import sys, mp_ompl.cli\n"
        "mp_ompl.cli.SUBCOMMAND_MODULES = ('sim.cli',)\n"
        "sys.exit(mp_ompl.cli.main(sys.argv[1:]))\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = "disable"
    args = ["sim", "--duration", "0.5", "--out", str(out_dir), *extra]
    return subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, timeout=180
    )


@pytest.mark.parametrize("as_json", [True, False])
def test_out_without_rendering_writes_the_log_and_says_so_once(
    tmp_path: Path, as_json: bool
) -> None:
    """No-rendering path: exit 0, log.npz written, no video file, and exactly one stderr
    line saying there is no video and why."""
    out = no_render_run(tmp_path / "run", *(["--json"] if as_json else []))
    assert out.returncode == 0, out.stderr
    assert out.stderr.splitlines() == [
        "mp-ompl sim: no video: rendering disabled, MUJOCO_GL=disable set by the user"
    ]
    check_log(tmp_path / "run" / "log.npz")
    assert not (tmp_path / "run" / "video.mp4").exists()
    if as_json:
        (line,) = out.stdout.strip().splitlines()
        report = json.loads(line)
        assert report["video"] is None and report["log"] == str(tmp_path / "run" / "log.npz")
        assert report["fell"] is True
    else:
        assert f"log: {tmp_path / 'run' / 'log.npz'}" in out.stdout
        assert "video:" not in out.stdout


def test_in_process_run_matches_this_machine(main, capsys, tmp_path: Path) -> None:
    """Whatever this machine has: a video exactly when rendering works, else one line."""
    assert main(["sim", "--duration", "0.2", "--out", str(tmp_path), "--json"]) == 0
    captured = capsys.readouterr()
    report = json.loads(captured.out.strip().splitlines()[-1])
    notes = [line for line in captured.err.splitlines() if "no video" in line]
    if RENDER_REASON is None:
        assert report["video"] == str(tmp_path / "video.mp4") and notes == []
    else:
        assert report["video"] is None
        assert notes == [f"mp-ompl sim: no video: {RENDER_REASON}"]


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
        " duration=0.05, out=None, json=True, robot='a1')\n"
        "run(args)\n"
        "import sim.env, sim.render, sim.video, sim.runner\n"
        "assert not [m for m in sys.modules if m == 'ompl' or m.startswith('ompl.')]\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "ok"
