"""``mp-ompl view`` and ``mp-ompl view --html``: the served page and replay, and bad input
(missing or partial folder, corrupt log, busy port): one line on stderr, exit 2."""

from __future__ import annotations

import json
import re
import shutil
import socket
import subprocess
import sys
import tomllib
import urllib.request
from pathlib import Path

import pytest

import mp_ompl.cli as cli

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def main(monkeypatch):
    """The CLI's main with the view subcommand (the installed metadata may predate it)."""
    if "loco.cli.view" not in cli.SUBCOMMAND_MODULES:
        monkeypatch.setattr(cli, "SUBCOMMAND_MODULES", (*cli.SUBCOMMAND_MODULES, "loco.cli.view"))
    return cli.main


def test_entry_point_declared():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert meta["project"]["entry-points"]["mp_ompl.subcommands"]["view"] == "loco.cli.view"


def _one_error_line(capsys, *words) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("mp-ompl view: error: ")
    for w in words:
        assert w in lines[0]
    return lines[0]


def test_missing_and_partial_folder(main, recorded_run, tmp_path, capsys):
    assert main(["view", str(tmp_path / "absent")]) == 2
    _one_error_line(capsys, "run folder", "absent")
    folder, _ = recorded_run
    partial = tmp_path / "partial"
    shutil.copytree(folder, partial)
    (partial / "summary.json").unlink()
    assert main(["view", str(partial)]) == 2
    _one_error_line(capsys, "missing summary.json", str(partial))


def test_corrupt_log(main, recorded_run, tmp_path, capsys):
    folder, _ = recorded_run
    bad = tmp_path / "bad"
    shutil.copytree(folder, bad)
    (bad / "log.npz").write_bytes(b"PK\x03\x04 truncated")
    assert main(["view", str(bad), "--port", "0"]) == 2
    _one_error_line(capsys, "log.npz")
    shutil.copy(folder / "log.npz", bad / "log.npz")
    (bad / "replay.json").write_text('{"version": 1, "frames": ')
    assert main(["view", str(bad), "--html"]) == 2
    _one_error_line(capsys, "replay.json")


def test_busy_port(main, recorded_run, capsys):
    folder, _ = recorded_run
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert main(["view", str(folder), "--port", str(port)]) == 2
    _one_error_line(capsys, f"port={port}", "in use")
    assert main(["view", str(folder), "--port", "70000"]) == 2
    _one_error_line(capsys, "port=70000", "[0, 65535]")


def test_serves_page_and_replay(recorded_run):
    """The real command in a subprocess: it prints the URL; the page and its replay are
    served from 127.0.0.1 and the page names no outside resource."""
    folder, _ = recorded_run
    code = (
        "import sys, mp_ompl.cli as c\n"
        "if 'loco.cli.view' not in c.SUBCOMMAND_MODULES:\n"
        "    c.SUBCOMMAND_MODULES += ('loco.cli.view',)\n"
        "sys.exit(c.main(sys.argv[1:]))\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "view", str(folder), "--port", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
    )  # fmt: skip
    try:
        line = proc.stdout.readline()
        assert "http://127.0.0.1:" in line, (line, proc.stderr.read() if proc.poll() else "")
        url = re.search(r"http://127\.0\.0\.1:\d+/", line).group(0)
        page = urllib.request.urlopen(url, timeout=10).read().decode()
        assert '<canvas id="scene"' in page and "http" not in page.replace("http-equiv", "")
        js = urllib.request.urlopen(url + "replay.js", timeout=10).read().decode()
        assert 'fetch("replay.json")' in js and "https://" not in js
        doc = json.loads(urllib.request.urlopen(url + "replay.json", timeout=10).read())
        assert doc["meta"]["experiment"] == "kick-stand"
        with pytest.raises(urllib.error.HTTPError):
            urllib.request.urlopen(url + "log.npz", timeout=10)  # only the replay is served
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_html_writes_standalone_page(main, recorded_run, tmp_path, capsys):
    folder, _ = recorded_run
    copy = tmp_path / "run"
    shutil.copytree(folder, copy)
    assert main(["view", str(copy), "--html"]) == 0
    page = (copy / "replay.html").read_text()
    assert 'id="replay-data"' in page and "<script src=" not in page
    capsys.readouterr()
