"""S as a state set: an identified region of feature space, read through a feature map."""

from __future__ import annotations

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.identify.features import FeatureMap
from mp_ompl.identify.region import FeatureRegion, RegionUnion
from mp_ompl.ops import NUMPY, Ops, Vector
from mp_ompl.sets.base import StateSet
from mp_ompl.tube import ExitTube


class RegionSet(StateSet):
    """{x : φ(x, ξ) ∈ region}, optionally with the region's faces moved inward by a tube.

    Args:
        features: φ.
        region: a box, an ellipsoid, or a union of them (feature units).
        tube: None, or the exit tube a prediction entering this set must be robust to
            (boxes and unions of boxes only).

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
        self._shift: np.ndarray | None = None
        if tube is not None:
            if tuple(tube.feature_names) != tuple(features.names):
                raise UnknownNameError(
                    f"exit tube features for {features.feature_id}",
                    list(tube.feature_names),
                    (str(list(features.names)),),
                )
            members = region.members if isinstance(region, RegionUnion) else (region,)
            if any(m.family != "box" for m in members):
                raise OutOfRangeError("region family under an exit tube", region.family, "box")
            self._shift = tube.faces

    def margins(self, x: Vector, xi: Vector, ops: Ops = NUMPY) -> Vector:
        return self.region.margins(self.features(x, xi, ops), ops, self._shift)

    @property
    def depends_on_args(self) -> bool:
        return self.features.depends_on_args

    def robust_to(self, tube: ExitTube | None) -> StateSet:
        """This region with its faces moved inward by ``tube`` (see :mod:`mp_ompl.tube`)."""
        if tube is None:
            return self
        return RegionSet(self.features, self.region, tube)
