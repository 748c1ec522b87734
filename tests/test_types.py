"""The type checker passes on the packages listed in pyproject.toml's ``[tool.mypy] files``.

A test rather than a separate CI step: CI runs the README's test command, which installs the
``test`` extra (mypy and the stubs it reads) into a fresh venv, so this runs there with the
same interpreter and packages as the other tests, and a type error fails CI like any test.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_passes_on_the_configured_packages() -> None:
    if importlib.util.find_spec("mypy") is None:
        if os.environ.get("CI"):
            pytest.fail("mypy is not installed: CI installs the 'test' extra, which has it")
        pytest.skip("mypy is not installed (pip install -e '.[test]')")
    # No paths on the command line: mypy checks pyproject.toml's `files`, the list CI holds
    # the packages to.
    done = subprocess.run(
        [sys.executable, "-m", "mypy"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Success: no issues found" in done.stdout, done.stdout
