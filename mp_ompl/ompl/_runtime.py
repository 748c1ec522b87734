"""Process-wide OMPL settings: log level, the global RNG seed, quiet interpreter exit."""

from __future__ import annotations

import atexit
import os
import sys

import numpy as np
from ompl import util as ou

from mp_ompl.errors import OutOfRangeError, UnknownNameError

LOG_LEVELS = {
    "debug": ou.LogLevel.LOG_DEBUG,
    "info": ou.LogLevel.LOG_INFO,
    "warn": ou.LogLevel.LOG_WARN,
    "error": ou.LogLevel.LOG_ERROR,
    "none": ou.LogLevel.LOG_NONE,
}


def set_log_level(level: str) -> None:
    """OMPL's console log level: one of debug, info, warn, error, none.

    Raises:
        UnknownNameError: any other name.
    """
    try:
        ou.setLogLevel(LOG_LEVELS[level])
    except KeyError:
        raise UnknownNameError("OMPL log level", level, LOG_LEVELS) from None


def seed_ompl(seed: int) -> None:
    """Seed OMPL's process-wide seed generator with ``seed`` (an int >= 0).

    Every OMPL RNG (the one of each planner, sampler and control sampler) takes its seed
    from that generator when it is constructed, so the RNGs created after this call, in
    the order they are created, are a function of ``seed`` alone: whatever ran before in
    the process does not matter. RNGs that already exist keep their streams. OMPL logs an
    error when the generator is seeded again after it handed out seeds (its warning is
    about such RNGs that already exist): it is not shown, the seed is taken anyway.
    :meth:`~mp_ompl.ompl.PlanningSetup.make_planner` calls this for OMPL's planners, so
    each planner it makes draws from its own seed.

    Raises:
        OutOfRangeError: seed not an int in [0, 2**32 - 1).
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise OutOfRangeError("OMPL seed", seed, "integers in [0, 2**32 - 1)")
    if not 0 <= int(seed) < 2**32 - 1:
        raise OutOfRangeError("OMPL seed", seed, "integers in [0, 2**32 - 1)")
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)  # the "already started" error, see above
    try:
        ou.RNG.setSeed(int(seed) + 1)  # OMPL takes 0 as 1: seeds map to seed + 1
    finally:
        ou.setLogLevel(level)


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
