"""S as a state set: an identified region of feature space, read through a feature map."""

from __future__ import annotations

from typing import Any

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.identify.features import FeatureMap
from mp_ompl.identify.region import FeatureRegion, RegionUnion
from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.sets.base import StateSet
from mp_ompl.sets.nowhere import Nowhere
from mp_ompl.tube import ExitTube


class RegionSet(StateSet):
    """{x : φ(x, ξ) ∈ region}, optionally with the region's faces moved inward by a tube.

    Args:
        features: φ.
        region: a box, an ellipsoid, or a union of them (feature units).
        tube: None, or the exit tube a prediction entering this set must be robust to
            (boxes and unions of boxes only). A lower face at or below the feature's
            ``lower_bounds`` holds for every state and is not moved: a tube reaching
            below a prediction of 0 tilt cannot leave the box there (moved, it barred
            every level prediction of Stand, Lie and Walk from every S floored at 0).

    Raises:
        UnknownNameError: the tube names other features than φ.
        OutOfRangeError: a tube on a region with an ellipsoid.
    """

    def __init__(
        self,
        features: FeatureMap,
        region: FeatureRegion | RegionUnion,
        tube: ExitTube | None = None,
    ) -> None:
        self.features = features
        self.region = region
        self.tube = tube
        self.n_margins = region.n_margins
        # Faces moved inward by the exit tube: one (2k,) array for a single region, a list
        # of them (one per member) for a union, as the region's margins() takes it.
        self._shift: Any = None
        if tube is not None:
            if tuple(tube.feature_names) != tuple(features.names):
                raise _tube_mismatch(features, tube)
            members = region.members if isinstance(region, RegionUnion) else (region,)
            if any(m.family != "box" for m in members):
                raise OutOfRangeError("region family under an exit tube", region.family, "box")
            self._shift = [_member_shift(m, tube.faces, features.lower_bounds) for m in members]
            if not isinstance(region, RegionUnion):
                self._shift = self._shift[0]

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        return self.region.margins(self.features(x, xi, ops), ops, self._shift)

    @property
    def depends_on_args(self) -> bool:
        return self.features.depends_on_args

    def excludes_for_all_args(self, x: np.ndarray) -> bool:
        """True if a face on a feature that reads no ξ (not NaN in
        :meth:`FeatureMap.values_without_args`) excludes x in every member of the region:
        no ξ brings x back in. Ellipsoids: unknown (False)."""
        if not self.depends_on_args:
            return super().excludes_for_all_args(x)
        phi = self.features.values_without_args(x)  # (k,), NaN where φ reads ξ
        free = np.flatnonzero(~np.isnan(phi))
        if free.size == 0:
            return False
        faces = np.concatenate([free, free + len(phi)])
        union = isinstance(self.region, RegionUnion)
        members = self.region.members if isinstance(self.region, RegionUnion) else (self.region,)
        shifts = self._shift if union and self._shift is not None else [self._shift] * len(members)
        for member, shift in zip(members, shifts, strict=True):
            if member.family != "box":
                return False
            if not np.any(member.margins(phi, NUMPY, shift)[faces] < 0.0):
                return False
        return True

    def robust_to(self, tube: ExitTube | None) -> StateSet:
        """This region with its faces moved inward by ``tube`` (see :mod:`mp_ompl.tube`):
        on the features they share, or no state when the tube misses one of φ's.

        Raises:
            UnknownNameError: the tube shares no feature with φ.
        """
        if tube is None:
            return self
        fitted = tube.restricted_to(self.features.names)
        if fitted is None:
            if not set(tube.feature_names) & set(self.features.names):
                raise _tube_mismatch(self.features, tube)
            return Nowhere(like=self)
        return RegionSet(self.features, self.region, fitted)


def _tube_mismatch(features: FeatureMap, tube: ExitTube) -> UnknownNameError:
    return UnknownNameError(
        f"exit tube features for {features.feature_id}",
        list(tube.feature_names),
        (str(list(features.names)),),
    )


def _member_shift(box: FeatureRegion, faces: np.ndarray, lower_bounds) -> np.ndarray:
    """The tube's face shift (2k,) for one box, without the lower faces that bound nothing."""
    k = len(box.center)
    out = np.array(faces, dtype=float)
    out[:k][np.asarray(box.lower) <= np.asarray(lower_bounds)] = 0.0
    return out
