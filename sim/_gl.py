"""Which OpenGL backend offscreen rendering uses.

MuJoCo (``mujoco.gl_context``) and dm_control (``dm_control._render``) read ``MUJOCO_GL``
once, when first imported, so a choice made after ``import mujoco`` comes too late for
them. :mod:`sim` therefore does not rely on it: :class:`sim.render.OffscreenRenderer`
creates its GL context from :func:`preferred_backend` whenever it is constructed, which
works whatever was imported first. Importing :mod:`sim` also exports that choice as
``MUJOCO_GL`` when the variable is unset (:func:`choose_gl_backend`), so that dm_control,
if it is imported afterwards, agrees. An explicit ``MUJOCO_GL`` is always respected.
"""

from __future__ import annotations

import ctypes.util
import os
import sys
from functools import cache


@cache
def _osmesa_installed() -> bool:
    return ctypes.util.find_library("OSMesa") is not None


def preferred_backend() -> str:
    """``MUJOCO_GL`` if set; else ``osmesa`` on a Linux machine without a display that has
    Mesa's OSMesa (software rendering; EGL renders black without a GPU); else ``glfw``."""
    explicit = os.environ.get("MUJOCO_GL", "").strip().lower()
    if explicit:
        return explicit
    headless = sys.platform.startswith("linux") and not os.environ.get("DISPLAY")
    if headless and _osmesa_installed():
        return "osmesa"
    return "glfw"


def choose_gl_backend() -> str:
    """Export :func:`preferred_backend` as ``MUJOCO_GL`` if it is unset; return it."""
    backend = preferred_backend()
    if not os.environ.get("MUJOCO_GL") and backend == "osmesa":
        os.environ["MUJOCO_GL"] = backend
    return backend
