"""The features a quadruped primitive's safe region of attraction is fitted over.

φ(x0, ξ) (5,) = (tilt versine 1 − cos θ, base height above the ground (m), base speed about
the commanded velocity (m/s, base frame; Walk's command, else 0), angular speed (rad/s),
joint speed (rad/s, the norm over all joints)). Why these: they are what a disturbance
changes and what decides whether a controller can catch the robot — how far it leans, how
low it is, how fast it moves away from what the primitive wants, how fast it spins, how
violently the legs move. Positions in the plane and yaw are left out on purpose: every
primitive is invariant to them on flat ground. The joint angles' admissibility is C's job.

A primitive that gets up from the ground (``leg_fold=True``: Land) has a sixth feature, the
highest foot's height above its thigh joint in the leg's own plane (m, −(l₁ cos θ_thigh +
l₂ cos(θ_thigh + θ_calf)), the smooth maximum over the legs). Why: a collapsed robot can
come to rest with a leg swung back over its trunk, which none of the five features sees.
Starts with a foot level with its hip or above it fail far more often than lying and
collapsed ones with the feet well below the hips: a leg folded over the trunk cannot be
swung under it before the trunk is lifted.

Written against ``ops`` (NumPy for the planner, CasADi for refinement) and smooth
everywhere: the speeds are √(s² + δ²) − δ (δ = 1 mm/s, 1 mrad/s) rather than |s|, whose
gradient is undefined at rest, and the tilt is its versine, not acos(·), whose gradient is
infinite upright.
"""

from __future__ import annotations

import math

import numpy as np

from control.model import Robot
from mp_ompl.identify.features import FeatureMap
from mp_ompl.ops import NUMPY, Ops, Vector

#: Features whose natural minimum is 0 (the tilt versine and the three speeds): S's lower
#: face on them is moved to 0 when the primitives load it (see ``rest_floor``).
REST_FLOOR_FEATURES = (0, 2, 3, 4)
#: Smoothing of the speed norms (their unit): the feature is within δ of the true norm.
SMOOTH_DELTA = 1e-3

FEATURE_NAMES = ("tilt_versine", "height_m", "speed_mps", "omega_radps", "joint_speed_radps")
FEATURE_UNITS = ("1", "m", "m/s", "rad/s", "rad/s")
#: The versine and the (smoothed) norms are never negative; the height has no bound.
FEATURE_LOWER_BOUNDS = (0.0, -math.inf, 0.0, 0.0, 0.0)
#: The sixth feature of a primitive that gets up from the ground (``leg_fold=True``).
LEG_FOLD_NAME, LEG_FOLD_UNIT = "foot_above_hip_m", "m"
#: Its index in φ.
LEG_FOLD_INDEX = len(FEATURE_NAMES)


#: A ξ for evaluating the features that do not read it (Walk's (h, vx, vy, ω) size).
_NO_COMMAND = np.zeros(4)


def _smooth_norm(values, ops: Ops):
    s = 0.0
    for v in values:
        s = s + v * v
    return ops.sqrt(s + SMOOTH_DELTA * SMOOTH_DELTA) - SMOOTH_DELTA


def _smooth_max(values, ops: Ops):
    """max(values) + at most ``SMOOTH_DELTA`` (m) per pairing: (a + b + √((a − b)² + δ²)) / 2,
    folded pairwise, which is smooth where max is not (two legs equally high)."""
    out = values[0]
    for v in values[1:]:
        d = out - v
        out = 0.5 * (out + v + ops.sqrt(d * d + SMOOTH_DELTA * SMOOTH_DELTA))
    return out


class QuadrupedRoaFeatures(FeatureMap):
    """φ of one primitive (see the module text).

    Args:
        robot: the robot (sizes of q and v).
        primitive: the primitive's name (part of ``feature_id``).
        ground_z_m: height of the ground the primitive assumes (m).
        commanded_velocity: whether ξ[1:3] is a commanded (vx, vy) (Walk) the speed is
            measured about.
        leg_fold: add the sixth feature, the highest foot above its hip (``feature_id``
            version 2).
    """

    def __init__(
        self,
        robot: Robot,
        primitive: str,
        ground_z_m: float,
        commanded_velocity: bool,
        leg_fold: bool = False,
    ) -> None:
        names, units, lower = FEATURE_NAMES, FEATURE_UNITS, FEATURE_LOWER_BOUNDS
        if leg_fold:
            names, units = (*names, LEG_FOLD_NAME), (*units, LEG_FOLD_UNIT)
            lower = (*lower, -math.inf)
        version = 2 if leg_fold else 1
        self._init(f"{robot.description.name}.{primitive}.roa.v{version}", names, units, lower)
        self._nq, self._nx = robot.nq, robot.nx
        self._ground = float(ground_z_m)
        self._commanded = bool(commanded_velocity)
        self._leg_fold = bool(leg_fold)
        self._links_m = (robot.geometry.thigh_length_m, robot.geometry.calf_length_m)
        # (thigh, calf) indices into x of each leg: joints come per leg as (hip, thigh, calf).
        self._leg_joints = tuple(
            (7 + 3 * i + 1, 7 + 3 * i + 2) for i in range(robot.description.n_legs)
        )

    @property
    def depends_on_args(self) -> bool:
        return self._commanded

    def values_without_args(self, x: np.ndarray) -> np.ndarray:
        phi = self.numeric(x, _NO_COMMAND)
        if self._commanded:
            phi[2] = np.nan  # only the speed about Walk's command reads ξ
        return phi

    def __call__(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        nq = self._nq
        vx, vy = (xi[1], xi[2]) if self._commanded else (0.0, 0.0)
        phi = [
            2.0 * (x[3] * x[3] + x[4] * x[4]),
            x[2] - self._ground,
            _smooth_norm((x[nq] - vx, x[nq + 1] - vy, x[nq + 2]), ops),
            _smooth_norm([x[nq + 3 + i] for i in range(3)], ops),
            _smooth_norm([x[i] for i in range(nq + 6, self._nx)], ops),
        ]
        if self._leg_fold:
            l1, l2 = self._links_m
            rise = [-(l1 * ops.cos(x[t]) + l2 * ops.cos(x[t] + x[c])) for t, c in self._leg_joints]
            phi.append(_smooth_max(rise, ops))
        return ops.vector(phi)
