"""What made a result: this package's version and commit, and the installed stack's.

Physics and solvers move between releases of their packages: the same seeded campaign
trial succeeded on one MuJoCo release and failed on another (stones trials 4 and 7,
2026-12). Results carry the versions they were made with, so a difference between two
tables can be told from a difference between two stacks.
"""

from __future__ import annotations

import subprocess
from importlib import metadata
from pathlib import Path


def code_version() -> str:
    """``mp-ompl <version>`` plus the git commit of the source tree when there is one."""
    try:
        ver = metadata.version("mp-ompl")
    except metadata.PackageNotFoundError:  # not installed (a source checkout on PYTHONPATH)
        ver = "unknown"
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--abbrev=12"],
            cwd=here, capture_output=True, text=True, timeout=5, check=True,
        )  # fmt: skip
        return f"mp-ompl {ver} git {out.stdout.strip()}"
    except (OSError, subprocess.SubprocessError):
        return f"mp-ompl {ver}"


def stack_versions() -> dict[str, str]:
    """{distribution name (lower case): version} of every installed distribution, sorted."""
    found: dict[str, str] = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            found.setdefault(name.lower(), dist.version)
    return dict(sorted(found.items()))
