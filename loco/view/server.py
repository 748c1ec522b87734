"""Serve a replay on 127.0.0.1: the page (``static/``), ``replay.json`` and nothing else.

Binding to the loopback address keeps the run's files off the network; from another
machine, forward the port (``ssh -L 8050:127.0.0.1:8050 host``).
"""

from __future__ import annotations

import errno
import http.server
import threading
from importlib import resources
from pathlib import Path

from mp_ompl.errors import OutOfRangeError

HOST = "127.0.0.1"
#: Default port of ``mp-ompl view``.
DEFAULT_PORT = 8050
#: The page's files (package data of loco.view), with their content types.
STATIC_FILES: dict[str, str] = {
    "index.html": "text/html; charset=utf-8",
    "replay.js": "text/javascript; charset=utf-8",
    "replay.css": "text/css; charset=utf-8",
}


def static_bytes(name: str) -> bytes:
    """The bytes of the page file ``name`` (one of :data:`STATIC_FILES`)."""
    return resources.files("loco.view").joinpath("static", name).read_bytes()


def _handler(files: dict[str, tuple[bytes, str]]):
    class Handler(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            name = self.path.split("?", 1)[0].lstrip("/") or "index.html"
            entry = files.get(name)
            if entry is None:
                self.send_error(404, "not part of the replay")
                return
            body, ctype = entry
            self.send_response(200)
            self.send_header("Content-Type", ctype)
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, format: str, *args) -> None:
            pass  # one line per request would drown the URL the user needs

    return Handler


class ReplayServer:
    """An HTTP server on ``127.0.0.1:port`` for one replay (``port`` 0: any free port).

    Args:
        replay: the replay document's JSON bytes (see :func:`loco.view.record.load_replay`).
        port: TCP port.

    Raises:
        OutOfRangeError: the port is out of range or already in use.
    """

    def __init__(self, replay: bytes, port: int = DEFAULT_PORT) -> None:
        if not (isinstance(port, int) and 0 <= port <= 65535):
            raise OutOfRangeError("port", port, "[0, 65535] (int)")
        files = {name: (static_bytes(name), ctype) for name, ctype in STATIC_FILES.items()}
        files["replay.json"] = (replay, "application/json")
        try:
            self._httpd = http.server.ThreadingHTTPServer((HOST, port), _handler(files))
        except OSError as e:
            if e.errno in (errno.EADDRINUSE, errno.EACCES):
                why = "in use" if e.errno == errno.EADDRINUSE else "not permitted"
                raise OutOfRangeError(
                    "port", port, f"a free TCP port on {HOST} ({port} is {why}; try --port 0)"
                ) from e
            raise
        self._thread: threading.Thread | None = None

    @property
    def port(self) -> int:
        return int(self._httpd.server_address[1])

    @property
    def url(self) -> str:
        return f"http://{HOST}:{self.port}/"

    def serve_forever(self) -> None:
        """Serve until interrupted (Ctrl-C raises KeyboardInterrupt here)."""
        try:
            self._httpd.serve_forever()
        finally:
            self._httpd.server_close()

    def start(self) -> ReplayServer:
        """Serve from a daemon thread (tests, benchmarks); returns self."""
        self._thread = threading.Thread(target=self._httpd.serve_forever, daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop serving and release the port."""
        if self._thread is not None:
            self._httpd.shutdown()
            self._thread.join()
        self._httpd.server_close()

    def __enter__(self) -> ReplayServer:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()


def serve_run(directory: str | Path, port: int = DEFAULT_PORT) -> ReplayServer:
    """A (not yet started) server for the replay of run folder ``directory``.

    Raises:
        RunFolderError, MalformedArrayError: see :func:`loco.view.record.load_replay`.
        OutOfRangeError: bad or busy port.
    """
    from loco.view.record import load_replay

    return ReplayServer(load_replay(directory), port)


def standalone_html(replay: bytes) -> bytes:
    """One HTML file holding the page, its script, its style and the replay: it opens from
    disk (``file://``) without a server, e.g. from a campaign's report.html."""
    html = static_bytes("index.html").decode()
    css = static_bytes("replay.css").decode()
    js = static_bytes("replay.js").decode()
    # "</" ends a <script> element early; "<\/" is the same JSON string.
    data = replay.decode().replace("</", "<\\/")
    js = js.replace("</script", "<\\/script")
    html = html.replace('<link rel="stylesheet" href="replay.css">', f"<style>\n{css}</style>")
    html = html.replace(
        '<script src="replay.js"></script>',
        f'<script type="application/json" id="replay-data">{data}</script>\n'
        f"<script>\n{js}</script>",
    )
    return html.encode()


def write_standalone(directory: str | Path) -> Path:
    """Write ``directory/replay.html`` (see :func:`standalone_html`); returns its path.

    Raises:
        RunFolderError, MalformedArrayError: see :func:`loco.view.record.load_replay`.
    """
    from loco.view.record import load_replay

    path = Path(directory) / "replay.html"
    path.write_bytes(standalone_html(load_replay(directory)))
    return path
