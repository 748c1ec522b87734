"""Where the primitives' ground height comes from (one place, so it is easy to switch).

A primitive takes its flat ground height at construction (``ground_z_m``); the primitive
runner (:mod:`loco.runner`) passes the arena's spawn height. The executive needs more (the
ledge drops 0.5 m, stones raise feet a few cm), so :class:`GroundEstimate` starts at the
arena's spawn height and follows the highest foot the plant reports in contact.
"""

from __future__ import annotations

import math

import numpy as np

#: Ground estimates are quantised to this (m), so that graphs and sets can be cached.
GROUND_QUANTUM_M = 0.01


def spawn_ground_height_m(plant: object) -> float:
    """The ground height under the start: the arena's spawn height (m)."""
    arena = getattr(plant, "arena", None)
    return float(getattr(arena, "spawn_height_m", 0.0))


def quantise_ground_m(z_m: float) -> float:
    """``z_m`` rounded to :data:`GROUND_QUANTUM_M` (m)."""
    return round(round(z_m / GROUND_QUANTUM_M) * GROUND_QUANTUM_M, 6)


class GroundEstimate:
    """Flat-ground height for the primitives' sets: the highest contacting foot's bottom.

    ``update(contacts (4,) bool, foot_pos_world (4, 3))`` returns the quantised height (m);
    with no foot in contact the last estimate is kept. It also keeps each foot's latest
    foothold (its bottom's height when last in contact): :attr:`foothold_top_m`, the
    highest of them, is the ground a C's contact condition is checked against on uneven
    terrain (see :class:`loco.executive.Executive`). A foot keeps its foothold until it
    touches down again: off the ledge, the top's height counts until every foot has
    landed below, which leaves the contact condition slack for those few steps.

    Args:
        initial_z_m: the starting estimate (m).
        foot_radius_m: the robot's foot sphere radius (m): foot frames are sphere centres.
    """

    def __init__(self, initial_z_m: float, foot_radius_m: float) -> None:
        self.z_m = quantise_ground_m(float(initial_z_m))
        self._foot_radius_m = float(foot_radius_m)
        self._foothold_m = np.full(4, float(initial_z_m))  # (4,) latest foothold per foot
        self.foothold_top_m = self.z_m

    def update(self, contacts: np.ndarray, foot_pos_world: np.ndarray) -> float:
        best = -math.inf
        for i in range(4):
            if contacts[i]:
                z = float(foot_pos_world[i, 2])
                if z > best:
                    best = z
                if math.isfinite(z):
                    self._foothold_m[i] = z - self._foot_radius_m
        if best > -math.inf and math.isfinite(best):
            self.z_m = quantise_ground_m(best - self._foot_radius_m)
            self.foothold_top_m = max(self.z_m, quantise_ground_m(float(self._foothold_m.max())))
        return self.z_m
