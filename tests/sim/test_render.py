"""Offscreen frames and MP4s where an OpenGL backend works; a one-line reason where not."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sim import (
    A1Sim,
    Mp4Writer,
    OffscreenRenderer,
    RenderingUnavailableError,
    rendering_unavailable_reason,
)
from sim.video import video_unavailable_reason

REASON = rendering_unavailable_reason()
needs_gl = pytest.mark.skipif(REASON is not None, reason=REASON or "")
needs_ffmpeg = pytest.mark.skipif(
    video_unavailable_reason() is not None, reason=video_unavailable_reason() or ""
)


@needs_gl
def test_frames_show_the_robot_moving() -> None:
    sim = A1Sim("flat", 0, initial_state="airborne")
    with OffscreenRenderer(sim.model, width=160, height=120) as renderer:
        first = renderer.render(sim.data).copy()
        for _ in range(300):
            sim.step_passive()
        later = renderer.render(sim.data)
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    assert first.std() > 10.0  # not a blank frame
    assert np.abs(first.astype(int) - later.astype(int)).mean() > 1.0  # the robot fell


@needs_gl
def test_stone_field_is_visible_in_front_of_the_robot() -> None:
    flat = A1Sim("flat", 0)
    stones = A1Sim("stones", 0)
    with OffscreenRenderer(flat.model, width=160, height=120) as a:
        frame_flat = a.render(flat.data).astype(int)
    with OffscreenRenderer(stones.model, width=160, height=120) as b:
        frame_stones = b.render(stones.data).astype(int)
    # The tracking camera looks from -y: the stones (x > 0.35 m) appear on the right.
    diff = np.abs(frame_flat - frame_stones).sum(axis=2)
    assert diff[:, 80:].mean() > 5.0 * max(diff[:, :40].mean(), 0.1)


@needs_gl
def test_renderer_checks_its_arguments() -> None:
    sim = A1Sim("flat", 0)
    from sim import OutOfRangeError

    with pytest.raises(OutOfRangeError, match=r"^camera='nope'"):
        OffscreenRenderer(sim.model, camera="nope")
    with pytest.raises(OutOfRangeError, match=r"^width=5000 not in"):
        OffscreenRenderer(sim.model, width=5000)


@needs_ffmpeg
def test_mp4_writer_writes_a_playable_file(tmp_path: Path) -> None:
    path = tmp_path / "clip.mp4"
    rng = np.random.default_rng(0)
    with Mp4Writer(path, width=64, height=48, fps=10) as writer:
        for _ in range(10):
            writer.write(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8))
    assert writer.frames_written == 10
    data = path.read_bytes()
    assert len(data) > 1000 and b"ftyp" in data[:32]
    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
         "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", str(path)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    if probe.returncode == 0:
        assert probe.stdout.strip() == "10"


@needs_ffmpeg
def test_mp4_writer_rejects_a_wrong_frame(tmp_path: Path) -> None:
    from sim import OutOfRangeError

    with Mp4Writer(tmp_path / "x.mp4", width=64, height=48) as writer:
        with pytest.raises(OutOfRangeError, match=r"^frame="):
            writer.write(np.zeros((48, 63, 3), dtype=np.uint8))
        writer.write(np.zeros((48, 64, 3), dtype=np.uint8))


def test_missing_backend_is_one_line_and_raises() -> None:
    """With a backend that cannot work here (GLFW without a display), the reason is one
    line naming the backend, and the renderer raises it."""
    code = (
        "import sim, numpy\n"
        "from sim import A1Sim, OffscreenRenderer, RenderingUnavailableError,"
        " rendering_unavailable_reason\n"
        "reason = rendering_unavailable_reason()\n"
        "print(repr(reason))\n"
        "try:\n"
        "    OffscreenRenderer(A1Sim('flat', 0).model)\n"
        "except RenderingUnavailableError as e:\n"
        "    print('raised', str(e) == reason)\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = "glfw"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    reason_line, raised_line = out.stdout.strip().splitlines()[-2:]
    reason = ast.literal_eval(reason_line)  # the repr printed above
    assert isinstance(reason, str) and "\n" not in reason and "MUJOCO_GL=glfw" in reason
    assert raised_line == "raised True"


def test_rendering_error_type_is_a_sim_error() -> None:
    from sim import MpOmplError

    assert issubclass(RenderingUnavailableError, MpOmplError)


def test_rendering_does_not_depend_on_import_order() -> None:
    """MuJoCo and dm_control imported before sim, with MUJOCO_GL unset, still render."""
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY")}
    code = (
        "import mujoco, dm_control.mujoco\n"
        "import sim._gl\n"
        "backend = sim._gl.preferred_backend()\n"
        "from sim import A1Sim, OffscreenRenderer, rendering_unavailable_reason\n"
        "reason = rendering_unavailable_reason()\n"
        "if reason is None:\n"
        "    with OffscreenRenderer(A1Sim('flat', 0).model, width=64, height=48) as r:\n"
        "        assert r.render(A1Sim('flat', 0).data).std() > 10.0\n"
        "print(backend, reason is None)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    backend, works = out.stdout.split()
    if backend == "osmesa" and REASON is None:
        assert works == "True"
