"""MP4 files from RGB frames, encoded by the ffmpeg binary that imageio-ffmpeg ships.

PyPI's ``imageio-ffmpeg`` wheel bundles a static ffmpeg (with libx264), so no system
ffmpeg is needed; ``IMAGEIO_FFMPEG_EXE`` overrides it (imageio-ffmpeg's own switch), and
an ``ffmpeg`` on ``PATH`` is the fallback when the bundled one is missing or does not run.
"""

from __future__ import annotations

import shutil
import subprocess
from functools import cache
from pathlib import Path
from types import TracebackType
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import MalformedArrayError, OutOfRangeError, UnavailableError


class Encoder(NamedTuple):
    """An ffmpeg binary that runs here, and the codec it encodes MP4s with."""

    path: str  # the executable
    codec: str  # "libx264", or "mpeg4" where libx264 is missing
    source: str  # "imageio-ffmpeg" or "PATH"


def _encoders_listing(path: str) -> str | None:
    """ffmpeg's encoder list, or None if the binary does not run."""
    try:
        out = subprocess.run(
            [path, "-hide_banner", "-encoders"], capture_output=True, text=True, timeout=30
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def _candidates() -> list[tuple[str, str]]:
    """(path, source) of the ffmpeg binaries to try, bundled first."""
    found: list[tuple[str, str]] = []
    try:
        import imageio_ffmpeg

        found.append((imageio_ffmpeg.get_ffmpeg_exe(), "imageio-ffmpeg"))
    except (ImportError, RuntimeError):  # package missing, or no binary for this platform
        pass
    on_path = shutil.which("ffmpeg")
    if on_path is not None:
        found.append((on_path, "PATH"))
    return found


@cache
def find_encoder() -> Encoder | None:
    """The first ffmpeg that runs (imageio-ffmpeg's, then PATH's), or None."""
    for path, source in _candidates():
        listing = _encoders_listing(path)
        if listing is not None:
            return Encoder(path, "libx264" if " libx264 " in listing else "mpeg4", source)
    return None


def video_unavailable_reason() -> str | None:
    """``None`` if MP4s can be written here, otherwise one line saying why not."""
    if find_encoder() is None:
        return "no ffmpeg runs here (pip install imageio-ffmpeg, or put ffmpeg on PATH)"
    return None


class Mp4Writer:
    """Writes RGB frames (height, width, 3) uint8 to an MP4 through an ffmpeg pipe.

    Args:
        path: output file (parent directories must exist).
        width, height: frame size, pixels (even numbers: yuv420p needs them).
        fps: frames per second.

    Raises:
        UnavailableError: no ffmpeg, or it failed (``feature="video"``, its last line).
        OutOfRangeError: bad size or fps. MalformedArrayError: a frame of the wrong shape.
    """

    def __init__(self, path: str | Path, *, width: int, height: int, fps: float = 30.0) -> None:
        for name, value in (("width", width), ("height", height)):
            if value < 16 or value % 2:
                raise OutOfRangeError(name, value, "even numbers >= 16 pixels")
        if not 1.0 <= fps <= 240.0:
            raise OutOfRangeError("fps", fps, "[1, 240] frames/s")
        encoder = find_encoder()
        if encoder is None:
            raise UnavailableError("video", video_unavailable_reason() or "no ffmpeg")
        self.path = Path(path)
        self._shape = (height, width, 3)
        self.frames_written = 0
        command = [
            encoder.path, "-hide_banner", "-loglevel", "error", "-y",
            "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
            "-r", f"{fps:g}", "-i", "-",
            "-an", "-c:v", encoder.codec, "-pix_fmt", "yuv420p", str(self.path),
        ]  # fmt: skip
        self._process: subprocess.Popen[bytes] | None = subprocess.Popen(
            command, stdin=subprocess.PIPE, stderr=subprocess.PIPE
        )

    def write(self, frame: np.ndarray) -> None:
        """Append one frame (height, width, 3) uint8."""
        if frame.shape != self._shape or frame.dtype != np.uint8:
            raise MalformedArrayError(
                "frame", f"{frame.shape} {frame.dtype}", f"shape {self._shape} uint8"
            )
        if self._process is None or self._process.stdin is None:
            raise UnavailableError("video", "the writer is closed")
        try:
            self._process.stdin.write(np.ascontiguousarray(frame).tobytes())
        except BrokenPipeError as exc:
            raise UnavailableError("video", f"ffmpeg stopped: {self._stderr_tail()}") from exc
        self.frames_written += 1

    def close(self) -> None:
        """Finish the file (idempotent).

        Raises:
            UnavailableError: ffmpeg exited with an error.
        """
        process, self._process = self._process, None
        if process is None:
            return
        if process.stdin is not None:
            process.stdin.close()
        code = process.wait()
        if code != 0:
            tail = process.stderr.read().decode(errors="replace") if process.stderr else ""
            raise UnavailableError("video", f"ffmpeg exited with {code}: {tail.strip()[-200:]}")
        if process.stderr is not None:
            process.stderr.close()

    def _stderr_tail(self) -> str:
        if self._process is None or self._process.stderr is None:
            return ""
        self._process.wait()
        return self._process.stderr.read().decode(errors="replace").strip()[-200:]

    def __enter__(self) -> Mp4Writer:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
