"""Offscreen rendering of the A1: is there a working backend, and frames from a camera."""

from __future__ import annotations

from functools import cache
from types import TracebackType

import mujoco
import numpy as np

from mp_ompl.errors import OutOfRangeError, UnavailableError, UnknownNameError
from sim._gl import backend_note, preferred_backend
from sim.model import TRACKING_CAMERA

_PROBE_XML = """
<mujoco>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1"/>
    <geom type="plane" size="1 1 0.1" rgba="0.8 0.8 0.8 1"/>
    <geom type="sphere" size="0.2" pos="0 0 0.2" rgba="0.9 0.2 0.2 1"/>
  </worldbody>
</mujoco>
"""


def _gl_context_class(backend: str) -> type:
    """MuJoCo's GL context class for ``backend`` (imports it; may raise ImportError)."""
    if backend == "osmesa":
        from mujoco.osmesa import GLContext
    elif backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "glfw":
        from mujoco.glfw import GLContext
    else:
        raise ImportError(f"MUJOCO_GL={backend!r} is not osmesa, egl, glfw or disable")
    return GLContext


class _Context:
    """A GL context plus MuJoCo's render context and scene, rendering offscreen."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        self.gl = None
        self.mjr = None
        self.gl = _gl_context_class(preferred_backend())(width, height)
        self.gl.make_current()
        self.mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self.mjr)
        self.scene = mujoco.MjvScene(model, maxgeom=10000)
        self.option = mujoco.MjvOption()
        self.camera = mujoco.MjvCamera()
        self.rect = mujoco.MjrRect(0, 0, width, height)
        self.rgb = np.empty((height, width, 3), dtype=np.uint8)

    def render(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        self.gl.make_current()
        mujoco.mjv_updateScene(
            model,
            data,
            self.option,
            None,
            self.camera,
            mujoco.mjtCatBit.mjCAT_ALL.value,
            self.scene,
        )
        mujoco.mjr_render(self.rect, self.scene, self.mjr)
        mujoco.mjr_readPixels(self.rgb, None, self.rect, self.mjr)
        return np.flipud(self.rgb).copy()  # OpenGL rows run bottom-up

    def close(self) -> None:
        if self.mjr is not None:
            self.mjr.free()
            self.mjr = None
        if self.gl is not None:
            self.gl.free()
            self.gl = None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


@cache
def rendering_unavailable_reason() -> str | None:
    """``None`` if offscreen rendering works here, otherwise one line saying why not.

    Works means: the preferred backend (:func:`sim._gl.preferred_backend`: ``MUJOCO_GL``,
    or OSMesa where it loads when headless) is not ``disable``, creates a context, and a
    probe scene renders a frame that is not uniform (EGL without a GPU renders black).
    """
    backend = preferred_backend()
    note = backend_note()
    hint = f"{note}; for OSMesa install Debian's libosmesa6 and unset MUJOCO_GL"
    if backend == "disable":
        return f"rendering disabled, {note}"
    model = mujoco.MjModel.from_xml_string(_PROBE_XML)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    context = None
    try:
        context = _Context(model, 64, 48)
        mujoco.mjv_defaultFreeCamera(model, context.camera)
        frame = context.render(model, data)
    except Exception as exc:  # backends fail in many ways: ImportError, RuntimeError, ...
        return f"no OpenGL backend (MUJOCO_GL={backend}: {_first_line(exc)}); {hint}"
    finally:
        if context is not None:
            context.close()
    if int(frame.max()) == int(frame.min()):
        return f"OpenGL backend MUJOCO_GL={backend} renders uniform frames; {hint}"
    return None


class OffscreenRenderer:
    """Frames of a MuJoCo model from a named camera (default: the A1's tracking camera).

    Close it (or use it as a context manager): GL contexts are not freed by the garbage
    collector reliably.

    Args:
        model: the MuJoCo model (``QuadrupedSim.model``).
        width, height: frame size, pixels (at most the model's offscreen buffer).
        camera: camera name, or ``None`` for MuJoCo's default free camera.

    Raises:
        UnavailableError: no working backend (``feature="rendering"``, one-line reason).
        OutOfRangeError: bad size. UnknownNameError: unknown camera.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        width: int = 320,
        height: int = 240,
        camera: str | None = TRACKING_CAMERA,
    ) -> None:
        self._context: _Context | None = None
        max_w, max_h = int(model.vis.global_.offwidth), int(model.vis.global_.offheight)
        if not 16 <= width <= max_w:
            raise OutOfRangeError("width", width, f"[16, {max_w}] pixels")
        if not 16 <= height <= max_h:
            raise OutOfRangeError("height", height, f"[16, {max_h}] pixels")
        camera_id = -1
        if camera is not None:
            camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
            if camera_id < 0:
                cam = mujoco.mjtObj.mjOBJ_CAMERA
                names = [mujoco.mj_id2name(model, cam, i) for i in range(model.ncam)]
                raise UnknownNameError("camera", camera, names)
        reason = rendering_unavailable_reason()
        if reason is not None:
            raise UnavailableError("rendering", reason)
        self._model = model
        self._context = _Context(model, width, height)
        if camera_id >= 0:
            self._context.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
            self._context.camera.fixedcamid = camera_id
        else:
            mujoco.mjv_defaultFreeCamera(model, self._context.camera)

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """A new RGB frame (height, width, 3) uint8 of ``data``'s current state."""
        if self._context is None:
            raise UnavailableError("rendering", "renderer is closed")
        return self._context.render(self._model, data)

    def close(self) -> None:
        """Free the GL context (idempotent)."""
        if self._context is not None:
            self._context.close()
            self._context = None

    def __enter__(self) -> OffscreenRenderer:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
