"""Which OpenGL backend MuJoCo renders with, chosen before MuJoCo or dm_control load.

MuJoCo (``mujoco.gl_context``) and dm_control (``dm_control._render``) read ``MUJOCO_GL``
once, when first imported. With it unset, dm_control tries GLFW first, and GLFW on a
machine without a display warns "X11: The DISPLAY environment variable is missing" on
stderr. Importing :mod:`sim` therefore sets ``MUJOCO_GL`` when it is unset
(:func:`choose_gl_backend`):

- a display (``DISPLAY`` or ``WAYLAND_DISPLAY``), or not Linux: left unset (GLFW);
- Linux without a display, where Mesa's OSMesa actually creates and binds a context
  (probed through ctypes, :func:`osmesa_unavailable_reason`): ``osmesa`` — software
  rendering (EGL renders black frames without a GPU);
- otherwise ``disable``: MuJoCo's and dm_control's "no renderer". Physics works; rendering
  is unavailable and :func:`sim.render.rendering_unavailable_reason` says why in one line.

An explicit ``MUJOCO_GL`` is always respected: ``MUJOCO_GL=disable`` forces the no-video
path on a machine that could render. :class:`sim.render.OffscreenRenderer` creates its own
GL context from :func:`preferred_backend`, so it works whatever was imported first; only
the GLFW warning depends on importing :mod:`sim` before ``dm_control``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
from functools import cache

#: ``MUJOCO_GL`` values that mean "no renderer" to both MuJoCo and dm_control.
DISABLED = ("disable", "disabled", "off", "false", "0")
#: ``MUJOCO_GL`` values that mean GLFW to both (the empty string too, for dm_control).
GLFW = ("glfw", "on", "enable", "enabled", "true", "1")

_OSMESA_RGBA = 0x1908  # GL_RGBA
_GL_UNSIGNED_BYTE = 0x1401
_INSTALL_HINT = "apt-get install libosmesa6"

#: The value :func:`choose_gl_backend` exported, or ``None`` if MUJOCO_GL was the user's.
_exported: str | None = None


@cache
def osmesa_unavailable_reason() -> str | None:
    """``None`` if OSMesa creates and binds a 16x16 RGBA context here, else one line why.

    Loads libOSMesa with ctypes (not PyOpenGL: its platform choice is process-global) and
    destroys the probe context again.
    """
    pyopengl_platform = os.environ.get("PYOPENGL_PLATFORM", "").strip().lower()
    if pyopengl_platform not in ("", "osmesa"):
        return f"PYOPENGL_PLATFORM={pyopengl_platform} (OSMesa needs it unset or osmesa)"
    name = ctypes.util.find_library("OSMesa")
    if name is None:
        return f"libOSMesa not found ({_INSTALL_HINT})"
    try:
        lib = ctypes.CDLL(name)
        create = lib.OSMesaCreateContextExt
        make_current = lib.OSMesaMakeCurrent
        destroy = lib.OSMesaDestroyContext
    except (OSError, AttributeError) as exc:
        return f"{name} does not load: {exc}"
    create.restype = ctypes.c_void_p
    create.argtypes = [ctypes.c_uint, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_void_p]
    make_current.restype = ctypes.c_ubyte  # GLboolean
    make_current.argtypes = [
        ctypes.c_void_p,
        ctypes.c_void_p,
        ctypes.c_uint,
        ctypes.c_int,
        ctypes.c_int,
    ]
    destroy.restype = None
    destroy.argtypes = [ctypes.c_void_p]
    context = create(_OSMESA_RGBA, 24, 8, 0, None)
    if not context:
        return f"{name}: OSMesaCreateContextExt returned NULL"
    try:
        buffer = (ctypes.c_ubyte * (16 * 16 * 4))()  # (16, 16, 4) RGBA
        if not make_current(context, buffer, _GL_UNSIGNED_BYTE, 16, 16):
            return f"{name}: OSMesaMakeCurrent failed"
    finally:
        destroy(context)
    return None


def has_display() -> bool:
    """Whether a window system is reachable (``DISPLAY`` or ``WAYLAND_DISPLAY`` set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _canonical(value: str) -> str:
    value = value.strip().lower()
    if value in DISABLED:
        return "disable"
    if value in GLFW:
        return "glfw"
    return value  # osmesa, egl, or something MuJoCo will reject


def _automatic() -> tuple[str, str]:
    """(backend, why) for a machine where MUJOCO_GL is unset."""
    if not sys.platform.startswith("linux") or has_display():
        return "glfw", "a display is available"
    reason = osmesa_unavailable_reason()
    if reason is None:
        return "osmesa", "no display; OSMesa works"
    return "disable", f"no display and OSMesa unavailable: {reason}"


def preferred_backend() -> str:
    """The backend offscreen rendering uses: ``osmesa``, ``egl``, ``glfw`` or ``disable``.

    ``MUJOCO_GL`` if set (aliases canonicalised), else the automatic choice (see module).
    """
    explicit = os.environ.get("MUJOCO_GL", "").strip()
    if explicit:
        return _canonical(explicit)
    return _automatic()[0]


def backend_note() -> str:
    """One line: the backend and where the choice came from (for messages)."""
    backend = preferred_backend()
    value = os.environ.get("MUJOCO_GL", "").strip()
    if value and value != _exported:
        return f"MUJOCO_GL={value} set by the user"
    return f"MUJOCO_GL={backend} chosen by sim: {_automatic()[1]}"


def choose_gl_backend() -> str:
    """Export the automatic choice as ``MUJOCO_GL`` if it is unset and not GLFW; return
    :func:`preferred_backend`. Call before MuJoCo or dm_control is imported."""
    global _exported
    if not os.environ.get("MUJOCO_GL", "").strip():
        backend = _automatic()[0]
        if backend != "glfw":
            os.environ["MUJOCO_GL"] = backend
            _exported = backend
    return preferred_backend()
