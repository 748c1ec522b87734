"""Shared fixtures of the sim tests: pinocchio's model of the same URDF, and the rendering gate."""

from __future__ import annotations

import os

import pinocchio as pin
import pytest

import sim  # noqa: F401  (selects the GL backend before MuJoCo is imported)
from robots import A1

#: Set to 1 (``.ci/run`` does where OSMesa is installed) to fail, not skip, rendering tests
#: on a machine where rendering should work but does not.
REQUIRE_RENDERING = "MP_OMPL_REQUIRE_RENDERING"


@pytest.fixture(scope="session")
def pin_model() -> pin.Model:
    """Pinocchio's free-flyer model of the A1 URDF."""
    return pin.buildModelFromUrdf(str(A1.urdf_path()), pin.JointModelFreeFlyer())


@pytest.fixture
def needs_rendering() -> None:
    """Skip where offscreen rendering or video encoding is unavailable (one-line reason);
    fail instead when ``MP_OMPL_REQUIRE_RENDERING=1``."""
    from sim.render import rendering_unavailable_reason
    from sim.video import video_unavailable_reason

    reason = rendering_unavailable_reason() or video_unavailable_reason()
    if reason is None:
        return
    if os.environ.get(REQUIRE_RENDERING) == "1":
        pytest.fail(f"{REQUIRE_RENDERING}=1 but no rendering: {reason}")
    pytest.skip(f"no rendering: {reason}")
