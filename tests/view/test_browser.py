"""The replay and the campaign report in a real headless Chromium: the robot is drawn
(the 3D canvas is not blank and changes when the time moves), the timeline lists the run's
primitives, and report.html shows its figures and links the failed trial's replay."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from loco.view.record import load_replay
from loco.view.server import ReplayServer

ROOT = Path(__file__).resolve().parents[2]
# A browser start, page loads and (for the report) matplotlib figures: tens of seconds.
pytestmark = pytest.mark.slow

READY = "window.replayState && (window.replayState.ready || window.replayState.error)"


def _open_replay(browser, url: str) -> None:
    browser.open(url)
    browser.wait_for(READY, 20)
    assert browser.evaluate("replayState.error") is None


def test_replay_draws_the_robot_and_moves_with_time(browser, recorded_run, tmp_path):
    folder, result = recorded_run
    with ReplayServer(load_replay(folder), 0) as server:
        _open_replay(browser, server.url)
        n = browser.evaluate("replayState.nFrames")
        assert n >= 100
        standing = browser.evaluate("replayState.setTime(1.5), replayState.sceneStats()")
        kicked = browser.evaluate("replayState.setTime(2.15), replayState.sceneStats()")
        again = browser.evaluate("replayState.setTime(1.5), replayState.sceneStats()")
        # Not blank: floor, sky, robot and its shading give many colours.
        assert standing["distinct"] > 30 and kicked["distinct"] > 30
        assert kicked["checksum"] != standing["checksum"]  # time moved the picture
        assert again["checksum"] == standing["checksum"]  # and it is a function of time
        browser.screenshot(tmp_path / "replay.png")
        assert (tmp_path / "replay.png").stat().st_size > 20_000
        # The timeline and the switch table list the run's primitives.
        names = {"land", "stand"}
        assert set(browser.evaluate("replayState.primitives")) == names
        rows = browser.evaluate("replayState.timelineText()")
        assert len(rows) == sum(e["type"] == "switch" for e in result.events)
        # Each row says whether the switch was certified, as the log does ("unknown" for
        # a log without the field) and its kind.
        for row, e in zip(rows, [e for e in result.events if e["type"] == "switch"], strict=True):
            cert = e.get("certified")
            assert {True: "yes", False: "no", None: "unknown"}[cert] in row
            assert str(e.get("kind") or "unknown") in row
        assert "stand → land" in rows[-1].replace("  ", " ") or "stand → land" in rows[-1]
        # The status panel follows the time: Land active and the kick drawn at 2.05 s.
        browser.evaluate("replayState.setTime(2.05)")
        status = browser.evaluate("document.getElementById('now').textContent")
        assert "land" in status and "trunk_kick" in status


def test_report_html_shows_figures_and_links_failed_replay(browser, recorded_run, tmp_path):
    from loco.campaigns.report import write_report

    folder, result = recorded_run
    assert not result.success  # the fixture's run is cut during its recovery
    report = tmp_path / "report"
    report.mkdir()
    for table in (ROOT / "docs" / "campaigns").glob("kick-stand-*.parquet"):
        shutil.copy(table, report)
    shutil.copytree(folder, report / "replays" / "kick-stand-short")
    paths = write_report(report)
    pngs = [p for p in paths if p.suffix == ".png"]
    assert (report / "report.html") in paths and pngs
    browser.open((report / "report.html").as_uri())
    browser.wait_for("document.readyState === 'complete'")
    widths = browser.evaluate("Array.from(document.images).map((i) => i.naturalWidth)")
    assert len(widths) == len(pngs) and min(widths) > 100  # every figure loaded
    tables = browser.evaluate("document.querySelectorAll('table').length")
    assert tables >= 2
    links = browser.evaluate(
        "Array.from(document.querySelectorAll('#replays a')).map((a) => [a.textContent, a.href])"
    )
    assert [t for t, _ in links] == ["kick-stand-short"]
    browser.screenshot(tmp_path / "report.png")
    # The linked replay opens from disk, without a server.
    _open_replay(browser, links[0][1])
    stats = browser.evaluate("replayState.setTime(2.1), replayState.sceneStats()")
    assert stats["distinct"] > 30
    assert np.isclose(browser.evaluate("replayState.t"), 2.1, atol=0.02)


def test_mp4_rendered_by_the_browser(browser, recorded_run, tmp_path):
    """An MP4 with no OpenGL of our own: Chromium's software WebGL draws the frames. One
    frame per 1/fps of sim time, the replay's size, and the robot moves in it."""
    import imageio_ffmpeg

    from loco.view.video import write_browser_mp4

    browser.close()  # the writer starts its own browser
    folder, result = recorded_run
    path = write_browser_mp4(folder, tmp_path / "replay.mp4", fps=10, size=(320, 192))
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    assert tuple(meta["size"]) == (320, 192)
    frames = [np.frombuffer(f, np.uint8).reshape(192, 320, 3) for f in reader]
    assert abs(len(frames) - (result.log.t_s[-1] * 10 + 1)) <= 1
    assert all(f.std() > 10 for f in frames)  # none blank
    # The kick at 2.0 s: the frame after it differs from a standing frame far more than
    # two standing frames differ from each other.
    scene = [f[30:].astype(int) for f in frames]  # below the burnt-in text strip
    still = np.abs(scene[10] - scene[15]).mean()
    kicked = np.abs(scene[15] - scene[21]).mean()
    assert kicked > 2 * still + 0.5
