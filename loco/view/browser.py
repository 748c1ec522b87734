"""Headless Chromium driven through the DevTools protocol (tests, benchmarks, screenshots).

A minimal client over one websocket (the ``websockets`` package, in the ``test`` extra):
open a page, evaluate JavaScript (awaiting promises), take a PNG screenshot.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from mp_ompl.errors import SolverError, UnavailableError

#: Executable names tried, in order, on PATH.
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
#: Flags for a quiet, offline, sandbox-free headless browser with software WebGL.
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--mute-audio",
)


def find_chromium() -> str | None:
    """Path of a Chromium executable on PATH (``MP_OMPL_CHROMIUM`` overrides), or None."""
    override = os.environ.get("MP_OMPL_CHROMIUM")
    if override:
        return override if Path(override).exists() else None
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One headless Chromium process and one page.

    Args:
        width, height: the window (and screenshot) size in CSS pixels.
        timeout_s: how long to wait for the browser to start and for each reply.

    Raises:
        UnavailableError: no Chromium on PATH, or the ``websockets`` package is missing.
        SolverError: the browser did not start or answer.
    """

    def __init__(self, width: int = 1280, height: int = 1000, timeout_s: float = 30.0) -> None:
        exe = find_chromium()
        if exe is None:
            raise UnavailableError("chromium", "no chromium on PATH (apt-get install chromium)")
        try:
            from websockets.sync.client import connect
        except ImportError as e:
            raise UnavailableError("websockets", "pip install websockets (test extra)") from e
        self.timeout_s = float(timeout_s)
        self._profile = tempfile.mkdtemp(prefix="mp-ompl-chromium-")
        self._proc = subprocess.Popen(
            [
                exe,
                *CHROMIUM_FLAGS,
                f"--user-data-dir={self._profile}",
                "--remote-debugging-port=0",
                f"--window-size={width},{height}",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        port_file = Path(self._profile) / "DevToolsActivePort"
        deadline = time.monotonic() + self.timeout_s
        while not (port_file.exists() and len(port_file.read_text().splitlines()) >= 2):
            if self._proc.poll() is not None or time.monotonic() > deadline:
                self.close()
                raise SolverError("chromium", "did not open its DevTools port")
            time.sleep(0.05)
        port, path = port_file.read_text().splitlines()[:2]
        self._stack = contextlib.ExitStack()
        self._ws = self._stack.enter_context(
            connect(f"ws://127.0.0.1:{port}{path}", max_size=None, open_timeout=10)
        )
        self._next = 0
        self._events: list[dict] = []
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        self._session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"
        ]
        self.send("Page.enable", session=True)
        self.send("Runtime.enable", session=True)
        self.send(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
            session=True,
        )

    def send(self, method: str, params: dict | None = None, session: bool = False) -> dict:
        """Send one DevTools command; returns its result (events meanwhile are kept)."""
        self._next += 1
        msg = {"id": self._next, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = self._session
        self._ws.send(json.dumps(msg))
        deadline = time.monotonic() + self.timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise SolverError("chromium", f"no reply to {method} in {self.timeout_s:g} s")
            reply = json.loads(self._ws.recv(timeout=left))
            if reply.get("id") == self._next:
                if "error" in reply:
                    raise SolverError("chromium", f"{method}: {reply['error']}")
                return reply.get("result", {})
            self._events.append(reply)

    def wait_event(self, method: str) -> dict:
        """Wait for (and consume) the next event ``method``; returns its params."""
        deadline = time.monotonic() + self.timeout_s
        while True:
            for i, e in enumerate(self._events):
                if e.get("method") == method:
                    return self._events.pop(i).get("params", {})
            left = deadline - time.monotonic()
            if left <= 0:
                raise SolverError("chromium", f"no {method} event in {self.timeout_s:g} s")
            self._events.append(json.loads(self._ws.recv(timeout=left)))

    def open(self, url: str) -> float:
        """Navigate to ``url`` and wait for its load event; returns the wall time (s)."""
        self._events.clear()
        t0 = time.perf_counter()
        self.send("Page.navigate", {"url": url}, session=True)
        self.wait_event("Page.loadEventFired")
        return time.perf_counter() - t0

    def evaluate(self, expression: str, await_promise: bool = True):
        """The JSON value of a JavaScript expression in the page (promises awaited).

        Raises:
            SolverError: the expression threw.
        """
        result = self.send(
            "Runtime.evaluate",
            {"expression": expression, "awaitPromise": await_promise, "returnByValue": True},
            session=True,
        )
        if "exceptionDetails" in result:
            detail = result["exceptionDetails"]
            text = detail.get("exception", {}).get("description") or detail.get("text")
            raise SolverError("chromium", f"{expression[:60]}: {text}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout_s: float | None = None) -> float:
        """Poll until ``expression`` is truthy; returns the wait (s).

        Raises:
            SolverError: it did not become truthy in time.
        """
        limit = self.timeout_s if timeout_s is None else timeout_s
        t0 = time.perf_counter()
        while not self.evaluate(expression):
            if time.perf_counter() - t0 > limit:
                raise SolverError("chromium", f"{expression} still false after {limit:g} s")
            time.sleep(0.02)
        return time.perf_counter() - t0

    def screenshot(self, path: str | Path, full_page: bool = True) -> Path:
        """A PNG of the page (the whole document when ``full_page``) at ``path``."""
        params: dict = {"format": "png", "captureBeyondViewport": full_page}
        if full_page:
            size = self.send("Page.getLayoutMetrics", session=True)["cssContentSize"]
            params["clip"] = {
                "x": 0, "y": 0, "width": size["width"], "height": size["height"], "scale": 1
            }  # fmt: skip
        data = self.send("Page.captureScreenshot", params, session=True)["data"]
        path = Path(path)
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        """Close the browser and remove its profile."""
        ws = getattr(self, "_ws", None)
        if ws is not None:
            with contextlib.suppress(Exception):  # closing: the browser may be gone
                self.send("Browser.close")
            self._stack.close()
            self._ws = None
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
