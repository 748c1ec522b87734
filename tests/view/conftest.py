"""Shared fixtures of the viewer tests: one short recorded run, and the browser gate."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

#: Set to 1 (``.ci/run`` does where Debian's chromium is installed) to fail, not skip,
#: browser tests on a machine where the browser should work but does not.
REQUIRE_BROWSER = "MP_OMPL_REQUIRE_BROWSER"
#: The recorded run: kick-stand, seed 1, cut at 2.2 s. The 2.0 s kick takes the robot out
#: of Stand's S and the run ends during the Land recovery, so it fails its criterion.
RUN = {"name": "kick-stand", "seed": 1, "duration_s": 2.2, "mode": "lockstep"}


@pytest.fixture(scope="session")
def recorded_run(tmp_path_factory) -> tuple[Path, object]:
    """(run folder with its replay.json, the run's ExperimentResult)."""
    from loco.run import run_experiment

    folder = tmp_path_factory.mktemp("view") / "kick-stand-short"
    result = run_experiment(
        RUN["name"], RUN["seed"], RUN["duration_s"], RUN["mode"], folder, progress=False
    )
    return folder, result


@pytest.fixture
def browser():
    """A headless Chromium page (skip without chromium unless MP_OMPL_REQUIRE_BROWSER=1)."""
    from loco.view.browser import Browser, find_chromium

    reason = None
    if find_chromium() is None:
        reason = "no chromium on PATH (apt-get install chromium)"
    else:
        try:
            import websockets  # noqa: F401
        except ImportError:
            reason = "the websockets package is missing (pip install -e '.[test]')"
    if reason is not None:
        if os.environ.get(REQUIRE_BROWSER) == "1":
            pytest.fail(f"{REQUIRE_BROWSER}=1 but {reason}")
        pytest.skip(reason)
    b = Browser(width=1280, height=1000)
    try:
        yield b
    finally:
        b.close()
