"""What made a result: this package's version and commit, and the installed stack's.

Physics and solvers move between releases of their packages: the same seeded campaign
trial can succeed on one MuJoCo release and fail on another. Results carry the versions
they were made with, so a difference between two tables can be told from a difference
between two stacks.
"""

from __future__ import annotations

import re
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
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
        return f"mp-ompl {ver} git {out.stdout.strip()}"
    except (OSError, subprocess.SubprocessError):
        return f"mp-ompl {ver}"


def _normal(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def stack_versions(root: str | None = None) -> dict[str, str]:
    """{distribution name (normalised, PEP 503: ``dm-control``): version}, sorted: of every
    installed distribution, or with ``root`` of that distribution and everything it
    requires, directly or not (extras left out; requirements not installed are skipped)."""
    installed: dict[str, metadata.Distribution] = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            installed.setdefault(_normal(name), dist)
    if root is None:
        return {n: d.version for n, d in sorted(installed.items())}
    found: dict[str, str] = {}
    todo = [_normal(root)]
    while todo:
        name = todo.pop()
        entry = installed.get(name)
        if entry is None or name in found:
            continue
        found[name] = entry.version
        for req in entry.requires or ():
            if "extra ==" in req.replace('"', "").replace("'", ""):
                continue
            todo.append(_normal(re.split(r"[\s\[<>=!~;(]", req, maxsplit=1)[0]))
    return dict(sorted(found.items()))
