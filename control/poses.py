"""Joint poses the primitives aim for (rad, pinocchio joint order)."""

from __future__ import annotations

import numpy as np

#: Nominal stance per leg (hip, thigh, calf), rad: the sim's standing start, base 0.2686 m
#: above flat ground with the URDF's link lengths.
STAND_LEG_RAD: tuple[float, float, float] = (0.0, 0.9, -1.8)
#: Lie's goal per leg (hip, thigh, calf), rad: legs folded under the hips with the calf
#: 0.1 rad inside its -2.6965 rad limit, feet on the ground, trunk 7 cm above it. The
#: crouch keeps four feet in contact, which Lie's safe set needs and Stand starts from.
LIE_LEG_RAD: tuple[float, float, float] = (0.0, 1.2, -2.6)


def all_legs(per_leg_rad: tuple[float, float, float]) -> np.ndarray:
    """The 12 joint angles (12,) with every leg at ``per_leg_rad``."""
    return np.tile(np.asarray(per_leg_rad, dtype=float), 4)
