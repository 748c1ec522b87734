"""Where example-robot-data's files are: its ``robots`` folder and the URDFs in it."""

from __future__ import annotations

import sys
import sysconfig
from functools import cache
from pathlib import Path

from mp_ompl.errors import UnavailableError

_ROBOTS_DIR = Path("cmeel.prefix/share/example-robot-data/robots")


def robots_dir() -> Path:
    """example-robot-data's ``robots`` folder.

    Raises:
        UnavailableError: example-robot-data is not installed where Python looks.
    """
    return _robots_dir()


@cache
def _robots_dir() -> Path:
    roots = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"], *sys.path]
    searched = []
    for root in dict.fromkeys(roots):
        if not root:
            continue
        candidate = Path(root) / _ROBOTS_DIR
        searched.append(str(candidate))
        if candidate.is_dir():
            return candidate.resolve()
    raise UnavailableError(
        "example-robot-data",
        f"not found under {', '.join(searched) or '(no site-packages)'}; "
        "install it with `pip install example-robot-data`",
    )


@cache
def urdf_path(relative: str) -> Path:
    roots = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"], *sys.path]
    searched = []
    for root in dict.fromkeys(roots):
        if not root:
            continue
        candidate = Path(root) / _ROBOTS_DIR / relative
        searched.append(str(Path(root) / _ROBOTS_DIR))
        if candidate.is_file():
            return candidate.resolve()
    raise UnavailableError(
        relative,
        f"not found under {', '.join(searched) or '(no site-packages)'}; "
        "install it with `pip install example-robot-data`",
    )
