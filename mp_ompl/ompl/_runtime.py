"""Process-wide OMPL settings: log level, the global RNG seed, quiet interpreter exit."""

from __future__ import annotations

import atexit
import os
import sys

from ompl import util as ou

from mp_ompl.errors import UnknownNameError

LOG_LEVELS = {
    "debug": ou.LogLevel.LOG_DEBUG,
    "info": ou.LogLevel.LOG_INFO,
    "warn": ou.LogLevel.LOG_WARN,
    "error": ou.LogLevel.LOG_ERROR,
    "none": ou.LogLevel.LOG_NONE,
}

_seeded_with: int | None = None


def set_log_level(level: str) -> None:
    """OMPL's console log level: one of debug, info, warn, error, none.

    Raises:
        UnknownNameError: any other name.
    """
    try:
        ou.setLogLevel(LOG_LEVELS[level])
    except KeyError:
        raise UnknownNameError("OMPL log level", level, LOG_LEVELS) from None


def seed_ompl(seed: int) -> bool:
    """Seed OMPL's global RNG (used by RRT, KPIECE1, EST and OMPL's samplers).

    OMPL honours the seed only before its first RNG is created, so this takes effect once
    per process; later calls with another seed return False and change nothing (OMPL's own
    planners are then reproducible only in a fresh process). Our planner is unaffected:
    it owns a NumPy generator seeded per instance.
    """
    global _seeded_with
    if _seeded_with is None:
        ou.RNG.setSeed(int(seed) + 1)  # OMPL rejects 0: seeds map to seed + 1
        _seeded_with = int(seed)
        return True
    return _seeded_with == int(seed)


def _silence_stderr_at_exit() -> None:
    # nanobind reports "leaked" instances while the interpreter finalizes, after atexit
    # handlers: OMPL's bindings keep some objects alive on purpose. Those lines are
    # noise for users, so stderr is closed once everything else has been flushed.
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
    except OSError:
        pass


# OMPL defaults to DEBUG, which floods the console; warnings and errors stay visible.
set_log_level(os.environ.get("MP_OMPL_OMPL_LOG", "warn"))
atexit.register(_silence_stderr_at_exit)
