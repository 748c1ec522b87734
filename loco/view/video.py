"""An MP4 of a replay rendered by headless Chromium: no system OpenGL, no OSMesa.

The replay page draws the scene with WebGL; Chromium renders WebGL in software with the
SwiftShader it ships, so this works on a machine where MuJoCo has no OpenGL context (no
OSMesa, no EGL driver). Frames are taken from the page at the video's rate (the time,
the active primitive and any disturbance burnt into a strip at the top) and encoded by
:class:`sim.video.Mp4Writer` (PyPI's imageio-ffmpeg).
"""

from __future__ import annotations

import base64
import io
import json
from pathlib import Path

import numpy as np

from mp_ompl.errors import OutOfRangeError

#: Default video size (pixels, even for yuv420p) and rate (frames per second).
VIDEO_SIZE = (800, 480)
VIDEO_FPS = 30.0


def write_browser_mp4(
    directory: str | Path,
    path: str | Path | None = None,
    *,
    fps: float = VIDEO_FPS,
    size: tuple[int, int] = VIDEO_SIZE,
    progress: bool = False,
) -> Path:
    """Render the replay of run folder ``directory`` to ``path`` (default
    ``directory/replay.mp4``) at ``fps`` frames per second of sim time, ``size`` pixels.

    Raises:
        RunFolderError, MalformedArrayError: see :func:`loco.view.record.load_replay`.
        UnavailableError: no chromium, no websockets package, or no ffmpeg.
        OutOfRangeError: bad fps or size.
    """
    from PIL import Image

    from loco.view.browser import Browser
    from loco.view.record import load_replay
    from loco.view.server import ReplayServer
    from mp_ompl.errors import UnavailableError
    from sim.video import Mp4Writer, video_unavailable_reason

    if not 1.0 <= float(fps) <= 120.0:
        raise OutOfRangeError("fps", fps, "[1, 120] frames/s")
    w, h = (int(v) for v in size)
    if not (64 <= w <= 1920 and 64 <= h <= 1080 and w % 2 == 0 and h % 2 == 0):
        raise OutOfRangeError("size", size, "even (width, height) in [64, 1920] x [64, 1080]")
    reason = video_unavailable_reason()
    if reason is not None:
        raise UnavailableError("video", reason)
    replay = load_replay(directory)
    duration_s = float(json.loads(replay)["frames"]["t_s"][-1])
    out = Path(directory) / "replay.mp4" if path is None else Path(path)
    times = np.arange(0.0, duration_s + 1e-9, 1.0 / float(fps))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=times.size, desc="replay.mp4", unit="frame", mininterval=0.5)
    with (
        ReplayServer(replay, 0) as server,
        Browser(width=w + 400, height=h + 400) as browser,
    ):
        browser.open(server.url)
        browser.wait_for("window.replayState && (replayState.ready || replayState.error)")
        error = browser.evaluate("replayState.error")
        if error:
            raise UnavailableError("replay page", str(error).splitlines()[0])
        writer = Mp4Writer(out, width=w, height=h, fps=float(fps))
        try:
            for t in times:
                url = browser.evaluate(f"replayState.videoFrame({t:.6f}, {w}, {h})")
                png = base64.b64decode(url.split(",", 1)[1])
                frame = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
                writer.write(frame)
                if bar is not None:
                    bar.update(1)
        finally:
            writer.close()
            if bar is not None:
                bar.close()
    return out
