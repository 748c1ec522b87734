"""MP4 files from RGB frames, encoded by the system's ffmpeg."""

from __future__ import annotations

import shutil
import subprocess
from functools import cache
from pathlib import Path
from types import TracebackType

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnavailableError


@cache
def _ffmpeg() -> tuple[str, str] | None:
    """(ffmpeg path, H.264 encoder or mpeg4 fallback), or None without ffmpeg."""
    path = shutil.which("ffmpeg")
    if path is None:
        return None
    listing = subprocess.run(
        [path, "-hide_banner", "-encoders"], capture_output=True, text=True, check=False
    ).stdout
    return path, ("libx264" if "libx264" in listing else "mpeg4")


def video_unavailable_reason() -> str | None:
    """``None`` if MP4s can be written here, otherwise one line saying why not."""
    if _ffmpeg() is None:
        return "ffmpeg not found on PATH (apt-get install ffmpeg)"
    return None


class Mp4Writer:
    """Writes RGB frames (height, width, 3) uint8 to an MP4 through an ffmpeg pipe.

    Args:
        path: output file (parent directories must exist).
        width, height: frame size, pixels (even numbers: yuv420p needs them).
        fps: frames per second.

    Raises:
        UnavailableError: ffmpeg is missing, or it failed (its last line).
        OutOfRangeError: bad size, fps, or a frame of the wrong shape.
    """

    def __init__(self, path: str | Path, *, width: int, height: int, fps: float = 30.0) -> None:
        found = _ffmpeg()
        if found is None:
            raise UnavailableError(video_unavailable_reason() or "ffmpeg missing")
        for name, value in (("width", width), ("height", height)):
            if value < 16 or value % 2:
                raise OutOfRangeError(name, value, "even numbers >= 16 pixels")
        if not 1.0 <= fps <= 240.0:
            raise OutOfRangeError("fps", fps, "[1, 240] frames/s")
        self.path = Path(path)
        self._shape = (height, width, 3)
        self.frames_written = 0
        ffmpeg, codec = found
        command = [
            ffmpeg, "-hide_banner", "-loglevel", "error", "-y",
            "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
            "-r", f"{fps:g}", "-i", "-",
            "-an", "-c:v", codec, "-pix_fmt", "yuv420p", str(self.path),
        ]  # fmt: skip
        self._process: subprocess.Popen[bytes] | None = subprocess.Popen(
            command, stdin=subprocess.PIPE, stderr=subprocess.PIPE
        )

    def write(self, frame: np.ndarray) -> None:
        """Append one frame (height, width, 3) uint8."""
        if frame.shape != self._shape or frame.dtype != np.uint8:
            raise OutOfRangeError("frame", f"{frame.shape} {frame.dtype}", f"{self._shape} uint8")
        if self._process is None or self._process.stdin is None:
            raise UnavailableError("video writer is closed")
        try:
            self._process.stdin.write(np.ascontiguousarray(frame).tobytes())
        except BrokenPipeError as exc:
            raise UnavailableError(f"ffmpeg stopped: {self._stderr_tail()}") from exc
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
            raise UnavailableError(f"ffmpeg exited with {code}: {tail.strip()[-200:]}")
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
