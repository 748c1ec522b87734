"""Offscreen frames and MP4s where a backend works; a one-line reason where not; no GLFW noise.

The frame checks compare the rendered robot with a pinhole projection of its bodies (camera
pose and field of view from MuJoCo's data), and the MP4 checks decode the file again with
imageio-ffmpeg's bundled ffmpeg: frame count, size and each frame's colour.
"""

from __future__ import annotations

import ast
import ctypes.util
import os
import subprocess
import sys
from pathlib import Path

import imageio_ffmpeg
import mujoco
import numpy as np
import pytest

from mp_ompl.errors import MalformedArrayError, OutOfRangeError, UnknownNameError
from sim import Mp4Writer, OffscreenRenderer, QuadrupedSim, airborne_state
from sim._gl import osmesa_unavailable_reason
from sim.model import TRACKING_CAMERA
from sim.video import find_encoder, video_unavailable_reason

needs_gl = pytest.mark.usefixtures("needs_rendering")  # skips (or fails, see conftest)
WIDTH, HEIGHT = 160, 120


def headless_env(**extra: str) -> dict[str, str]:
    """This process's environment without a display or a GL choice, plus ``extra``."""
    drop = ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL", "PYOPENGL_PLATFORM")
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env.update(extra)
    return env


def run_python(code: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=180
    )


# ---------------------------------------------------------------- frames (need a backend)
def project_px(model: mujoco.MjModel, data: mujoco.MjData, p_world: np.ndarray) -> np.ndarray:
    """Pinhole projection (pixel column, row) of points p_world (n, 3) into the tracking
    camera (MuJoCo cameras look along their -z axis, y up; fovy is vertical, degrees)."""
    cam = model.camera(TRACKING_CAMERA).id
    rot_world_cam = data.cam_xmat[cam].reshape(3, 3)  # columns: camera axes in world
    p_cam = (np.atleast_2d(p_world) - data.cam_xpos[cam]) @ rot_world_cam  # (n, 3)
    focal_px = 0.5 * HEIGHT / np.tan(np.deg2rad(model.cam_fovy[cam]) / 2.0)
    depth = -p_cam[:, 2]
    assert np.all(depth > 0.0)  # in front of the camera
    col = 0.5 * WIDTH + focal_px * p_cam[:, 0] / depth
    row = 0.5 * HEIGHT - focal_px * p_cam[:, 1] / depth
    return np.stack([col, row], axis=1)  # (n, 2)


def robot_silhouette(
    sim: QuadrupedSim, renderer: OffscreenRenderer
) -> tuple[np.ndarray, np.ndarray]:
    """(frame, mask): the frame, and where it differs from the same view with the robot's
    geoms made invisible (alpha 0) — the robot's silhouette, (HEIGHT, WIDTH) bool."""
    frame = renderer.render(sim.data).astype(int)
    model = sim.model
    robot = np.flatnonzero(model.body_rootid[model.geom_bodyid] == model.body("trunk").id)
    alpha = model.geom_rgba[robot, 3].copy()
    model.geom_rgba[robot, 3] = 0.0
    try:
        background = renderer.render(sim.data).astype(int)
    finally:
        model.geom_rgba[robot, 3] = alpha
    return frame, np.abs(frame - background).sum(axis=2) > 30


@needs_gl
def test_the_robot_is_where_the_camera_geometry_puts_it() -> None:
    """Standing A1: its silhouette is a blob of plausible size that contains the projected
    trunk centre and whose bounding box holds the projected feet."""
    sim = QuadrupedSim("flat", 0)
    with OffscreenRenderer(sim.model, width=WIDTH, height=HEIGHT) as renderer:
        frame, mask = robot_silhouette(sim, renderer)
    assert frame.shape == (HEIGHT, WIDTH, 3)
    assert frame.std() > 10.0  # not a blank or uniform frame
    assert 0.02 < mask.mean() < 0.5, mask.mean()
    trunk_px = project_px(sim.model, sim.data, sim.data.xpos[sim.model.body("trunk").id])[0]
    col, row = np.round(trunk_px).astype(int)
    assert mask[row - 2 : row + 3, col - 2 : col + 3].any(), trunk_px
    rows, cols = np.nonzero(mask)
    feet_px = project_px(sim.model, sim.data, sim.foot_pos_world)  # (4, 2)
    assert np.all(feet_px[:, 0] > cols.min() - 3) and np.all(feet_px[:, 0] < cols.max() + 3)
    assert np.all(feet_px[:, 1] > rows.min() - 3) and np.all(feet_px[:, 1] < rows.max() + 4)
    # The silhouette is the robot, not the whole lower half: its centroid is near the trunk.
    assert abs(cols.mean() - trunk_px[0]) < 0.15 * WIDTH


@needs_gl
def test_a_fallen_robot_has_a_flatter_silhouette() -> None:
    """Dropped from 0.5 m with motors off the A1 ends folded on the floor: its silhouette is
    less tall than standing, and the frames differ."""
    sim = QuadrupedSim("flat", 0, initial_state=airborne_state(height_m=0.5))
    with OffscreenRenderer(sim.model, width=WIDTH, height=HEIGHT) as renderer:
        first, mask_first = robot_silhouette(sim, renderer)
        for _ in range(1500):
            sim.step_passive()
        later, mask_later = robot_silhouette(sim, renderer)
    assert sim.base_height_m < 0.12  # physics: it collapsed
    air_px, down_px = (np.ptp(np.nonzero(mask)[0]) for mask in (mask_first, mask_later))
    assert down_px < 0.8 * air_px, (air_px, down_px)
    assert np.abs(first - later).mean() > 1.0


@needs_gl
def test_stone_field_is_visible_in_front_of_the_robot() -> None:
    flat = QuadrupedSim("flat", 0)
    stones = QuadrupedSim("stones", 0)
    with OffscreenRenderer(flat.model, width=WIDTH, height=HEIGHT) as a:
        frame_flat = a.render(flat.data).astype(int)
    with OffscreenRenderer(stones.model, width=WIDTH, height=HEIGHT) as b:
        frame_stones = b.render(stones.data).astype(int)
    # The tracking camera looks from -y: the stones (x > 0.35 m) appear on the right.
    diff = np.abs(frame_flat - frame_stones).sum(axis=2)
    assert diff[:, 80:].mean() > 5.0 * max(diff[:, :40].mean(), 0.1)


def test_renderer_checks_its_arguments_before_needing_a_backend() -> None:
    sim = QuadrupedSim("flat", 0)
    with pytest.raises(UnknownNameError, match=r"^camera='nope' not in \{track\}$"):
        OffscreenRenderer(sim.model, camera="nope")
    with pytest.raises(OutOfRangeError, match=r"^width=5000 not in \[16, "):
        OffscreenRenderer(sim.model, width=5000)


# ---------------------------------------------------------------- MP4 (bundled ffmpeg)
def test_the_encoder_is_the_bundled_ffmpeg() -> None:
    """No system ffmpeg needed: imageio-ffmpeg's binary is the one used (with H.264)."""
    assert video_unavailable_reason() is None
    encoder = find_encoder()
    assert encoder is not None
    assert encoder.source == "imageio-ffmpeg"
    assert encoder.path == imageio_ffmpeg.get_ffmpeg_exe()
    if "IMAGEIO_FFMPEG_EXE" not in os.environ:  # imageio-ffmpeg's own override
        assert Path(encoder.path).is_relative_to(Path(imageio_ffmpeg.__file__).parent)
    assert encoder.codec == "libx264"


def test_mp4_decodes_back_to_the_frames_written(tmp_path: Path) -> None:
    """12 frames of distinct solid colours: decoding gives 12 frames of 64x48 whose colours
    match what was written (H.264 + yuv420p change a flat colour by a few levels only)."""
    path = tmp_path / "clip.mp4"
    colours = np.array([[20 * i, 230 - 15 * i, 60 + 10 * i] for i in range(12)], dtype=np.uint8)
    with Mp4Writer(path, width=64, height=48, fps=10) as writer:
        for colour in colours:
            writer.write(np.broadcast_to(colour, (48, 64, 3)).copy())
    assert writer.frames_written == 12
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    assert tuple(meta["size"]) == (64, 48)
    assert meta["fps"] == pytest.approx(10.0)
    decoded = [np.frombuffer(f, dtype=np.uint8).reshape(48, 64, 3) for f in reader]
    assert len(decoded) == 12
    means = np.array([f.reshape(-1, 3).mean(axis=0) for f in decoded])  # (12, 3)
    np.testing.assert_allclose(means, colours, atol=6.0)
    assert imageio_ffmpeg.count_frames_and_secs(str(path))[0] == 12


def test_mp4_writer_rejects_bad_frames_and_sizes(tmp_path: Path) -> None:
    with pytest.raises(OutOfRangeError, match=r"^width=63 not in even numbers"):
        Mp4Writer(tmp_path / "odd.mp4", width=63, height=48)
    with pytest.raises(OutOfRangeError, match=r"^fps=0.5 not in \[1, 240\]"):
        Mp4Writer(tmp_path / "slow.mp4", width=64, height=48, fps=0.5)
    with Mp4Writer(tmp_path / "x.mp4", width=64, height=48) as writer:
        with pytest.raises(MalformedArrayError, match=r"^frame='\(48, 63, 3\) uint8' not in"):
            writer.write(np.zeros((48, 63, 3), dtype=np.uint8))
        writer.write(np.zeros((48, 64, 3), dtype=np.uint8))
    assert imageio_ffmpeg.count_frames_and_secs(str(tmp_path / "x.mp4"))[0] == 1


# ---------------------------------------------------------------- backend choice (subprocess)
def test_headless_import_is_silent_and_picks_osmesa_only_where_it_loads() -> None:
    """No display, MUJOCO_GL unset: importing sim, then dm_control, then building and
    stepping a simulation prints nothing on stderr (no GLFW "DISPLAY ... missing"); the
    exported MUJOCO_GL is osmesa exactly where libOSMesa exists and creates a context."""
    code = (
        "import os, sim\n"
        "import dm_control.mujoco\n"
        "from sim import QuadrupedEnv, QuadrupedSim\n"
        "QuadrupedSim('flat', 0).step_passive()\n"
        "QuadrupedEnv('flat', 0).reset()\n"
        "print(os.environ['MUJOCO_GL'])\n"
    )
    out = run_python(code, headless_env())
    assert out.returncode == 0, out.stderr
    assert out.stderr == ""
    exported = out.stdout.split()[-1]
    works = ctypes.util.find_library("OSMesa") is not None and osmesa_unavailable_reason() is None
    assert exported == ("osmesa" if works else "disable")


@pytest.mark.parametrize(
    ("extra_env", "exported", "preferred"),
    [
        ({"DISPLAY": ":99"}, None, "glfw"),  # a display: left to MuJoCo/dm_control (GLFW)
        ({"MUJOCO_GL": "egl"}, "egl", "egl"),  # an explicit choice is kept
        ({"MUJOCO_GL": "off"}, "off", "disable"),  # dm_control's and MuJoCo's alias
        ({"MUJOCO_GL": "1"}, "1", "glfw"),
    ],
)
def test_explicit_choices_and_displays_are_respected(
    extra_env: dict[str, str], exported: str | None, preferred: str
) -> None:
    code = (
        "import os, sys, sim, sim._gl\n"
        "assert 'mujoco' not in sys.modules\n"
        "print(repr(os.environ.get('MUJOCO_GL')), sim._gl.preferred_backend())\n"
    )
    out = run_python(code, headless_env(**extra_env))
    assert out.returncode == 0, out.stderr
    value, backend = out.stdout.split()
    assert ast.literal_eval(value) == exported and backend == preferred


@pytest.mark.parametrize(
    ("mujoco_gl", "expected"),
    [
        ("disable", "rendering disabled, MUJOCO_GL=disable set by the user"),
        ("glfw", "MUJOCO_GL=glfw"),
    ],
)
def test_missing_backend_is_one_line_and_raises(mujoco_gl: str, expected: str) -> None:
    """A backend that cannot work here (disabled, or GLFW without a display): the reason is
    one line naming it, and the renderer raises UnavailableError("rendering", reason)."""
    code = (
        "from mp_ompl.errors import UnavailableError\n"
        "from sim import QuadrupedSim, OffscreenRenderer, rendering_unavailable_reason\n"
        "reason = rendering_unavailable_reason()\n"
        "print(repr(reason))\n"
        "try:\n"
        "    OffscreenRenderer(QuadrupedSim('flat', 0).model)\n"
        "except UnavailableError as e:\n"
        "    print('raised', e.feature, e.reason == reason)\n"
    )
    out = run_python(code, headless_env(MUJOCO_GL=mujoco_gl))
    assert out.returncode == 0, out.stderr
    reason_line, raised_line = out.stdout.strip().splitlines()[-2:]
    reason = ast.literal_eval(reason_line)  # the repr printed above
    assert isinstance(reason, str) and "\n" not in reason and expected in reason
    assert raised_line == "raised rendering True"


def test_rendering_does_not_depend_on_import_order() -> None:
    """MuJoCo and dm_control imported before sim, with MUJOCO_GL unset and no display:
    the renderer still renders a non-uniform A1 frame where OSMesa works, and reports
    no rendering where it does not."""
    code = (
        "import mujoco, dm_control.mujoco\n"
        "import sim._gl\n"
        "backend = sim._gl.preferred_backend()\n"
        "from sim import QuadrupedSim, OffscreenRenderer, rendering_unavailable_reason\n"
        "reason = rendering_unavailable_reason()\n"
        "std = -1.0\n"
        "if reason is None:\n"
        "    s = QuadrupedSim('flat', 0)\n"
        "    with OffscreenRenderer(s.model, width=64, height=48) as r:\n"
        "        std = float(r.render(s.data).std())\n"
        "print(backend, reason is None, std)\n"
    )
    out = run_python(code, headless_env())
    assert out.returncode == 0, out.stderr
    backend, works, std = out.stdout.split()[-3:]
    assert backend == ("osmesa" if osmesa_unavailable_reason() is None else "disable")
    assert works == str(backend == "osmesa")
    if backend == "osmesa":
        assert float(std) > 10.0
