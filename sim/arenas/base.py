"""The arena interface: the world the A1 is put in, built into the robot's MjSpec."""

from __future__ import annotations

import abc
from typing import TYPE_CHECKING, ClassVar

import mujoco
import numpy as np

from sim.model import WORLD_CONAFFINITY, WORLD_CONTYPE

if TYPE_CHECKING:
    from dm_control import mujoco as dm_mujoco

#: Sliding friction of the floor and ledge (MuJoCo's default; the feet's priority makes
#: their own 0.8 apply in foot contacts).
GROUND_FRICTION = (1.0, 0.005, 0.0001)


class Arena(abc.ABC):
    """A world for the A1: static ground plus, optionally, loose bodies placed per episode.

    Lifecycle (dm-control composer style, explicit random state):
    :meth:`build` adds geoms and bodies to the spec once, drawing any random geometry from
    the given ``random_state``; :meth:`initialize_episode` runs at every reset, after the
    robot's state is set, and may re-place loose bodies with the episode's random state.
    """

    #: Registry name (``"flat"``, ``"stones"``, ``"ledge"``).
    name: ClassVar[str]

    @property
    @abc.abstractmethod
    def spawn_height_m(self) -> float:
        """Height of the surface under the spawn point (x = y = 0), m."""

    @abc.abstractmethod
    def build(self, spec: mujoco.MjSpec, random_state: np.random.RandomState) -> None:
        """Add this arena's geoms, bodies, lights and materials to ``spec``."""

    def initialize_episode(
        self, physics: dm_mujoco.Physics, random_state: np.random.RandomState
    ) -> None:
        """Place loose bodies for a new episode (no-op for static arenas)."""
        del physics, random_state

    def describe(self) -> dict[str, object]:
        """JSON-friendly summary of the arena's parameters."""
        return {"name": self.name}


def add_ground(spec: mujoco.MjSpec, *, half_size_m: float = 10.0) -> None:
    """Add a checkered floor plane at z = 0, a sky, a light and visual settings."""
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.45, 0.60, 0.80],
        rgb2=[0.05, 0.05, 0.10],
        width=64,
        height=384,
    )
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.25, 0.30, 0.35],
        rgb2=[0.35, 0.40, 0.45],
        width=256,
        height=256,
    )
    material = spec.add_material(name="grid", texrepeat=[2.0 * half_size_m, 2.0 * half_size_m])
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[half_size_m, half_size_m, 0.05],
        material="grid",
        contype=WORLD_CONTYPE,
        conaffinity=WORLD_CONAFFINITY,
        friction=list(GROUND_FRICTION),
    )
    spec.worldbody.add_light(
        name="sun",
        pos=[0.0, 0.0, 4.0],
        dir=[0.0, 0.0, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.7, 0.7, 0.7],
        castshadow=False,
    )
    spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
