"""Flat ground."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from sim.arenas.base import Arena, add_ground


@dataclass(frozen=True)
class FlatArena(Arena):
    """An infinite-looking flat floor at z = 0 (a 20 m x 20 m plane)."""

    name: ClassVar[str] = "flat"

    @property
    def spawn_height_m(self) -> float:
        return 0.0

    def build(self, spec: mujoco.MjSpec, random_state: np.random.RandomState) -> None:
        del random_state
        add_ground(spec)
