"""Exit tubes: how far the robot's features stay from a primitive's prediction.

A transfer function composes point-wise: the next primitive's S is tested at x*, the
state the previous primitive predicts (the Remark after Definition 2). That is sound only
if the robot is at x*, and Proposition 1 promises ||W (x - x*)|| <= ε, not x = x*. Where
ε is small against S's faces (the paper: "within the accuracy of sensing") the difference
does not matter. Where it is not, or where W ignores coordinates the next S constrains
(a trot's swinging legs, whose joint speeds a Walk setpoint does not predict), a chain
that is valid point-wise can hand the robot to a primitive whose S never admits it.

An :class:`ExitTube` is measured, not derived: over runs of a primitive from starts in
its S that succeeded, the signed deviation φ(x(t)) - φ(x*(t)) of each feature, for all
t >= t0 + Δt_min. ``below`` and ``above`` are high quantiles of how far the robot's
feature went under and over the prediction's. A set shrunk by the tube
(:meth:`mp_ompl.sets.base.StateSet.robust_to`) admits a prediction only if every state
within the tube about it is admitted: a lower face by ``below``, an upper one by
``above``. One tube serves every prediction, so ``below`` is not 0 at a feature's floor:
Stand's tilted setpoints give its tilt a ``below`` of 0.0024, which no level prediction
can go under. A face at or below the feature's least value
(:attr:`mp_ompl.identify.features.FeatureMap.lower_bounds`) holds for every state and
stays where it is; moved, it barred every level prediction from every S floored at 0.

Primitives may fit S over different features, matched by name. A tube over more features
than the next S applies on the ones it shares (:meth:`ExitTube.restricted_to`). A tube
that misses one of the next S's features cannot say where the robot is on it, so that S
admits no prediction of that primitive: the next primitive can then only start a path, from
a measured state. A tube that shares no feature with the next S is a wiring error.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mp_ompl.errors import OutOfRangeError


@dataclass(frozen=True)
class ExitTube:
    """Per-feature bounds on how far the robot leaves a primitive's prediction.

    Attributes:
        feature_names: (k,) the features, as the primitive's S names them.
        below, above: (k,) >= 0, feature units: the robot's φ_i stays within
            [φ_i(x*) - below_i, φ_i(x*) + above_i] after Δt_min (in the measured runs).
        quantile: the per-run extremes' quantile ``below``/``above`` are (e.g. 0.95).
        n_runs: successful runs from starts in S they are measured over.
        seed: the campaign seed of those runs (-1: unknown).

    Raises:
        OutOfRangeError: mismatched lengths, a negative or non-finite radius, a quantile
            outside (0, 1], or n_runs < 1.
    """

    feature_names: tuple[str, ...]
    below: tuple[float, ...]
    above: tuple[float, ...]
    quantile: float
    n_runs: int
    seed: int = -1

    def __post_init__(self) -> None:
        k = len(self.feature_names)
        if k < 1 or len(self.below) != k or len(self.above) != k:
            raise OutOfRangeError(
                "exit tube lengths",
                (len(self.feature_names), len(self.below), len(self.above)),
                "k >= 1 names and k radii each",
            )
        for name, vals in (("below", self.below), ("above", self.above)):
            if any(not (math.isfinite(v) and v >= 0.0) for v in vals):
                raise OutOfRangeError(f"exit tube {name}", vals, "finite values >= 0")
        if not (0.0 < self.quantile <= 1.0):
            raise OutOfRangeError("exit tube quantile", self.quantile, "(0, 1]")
        if self.n_runs < 1:
            raise OutOfRangeError("exit tube n_runs", self.n_runs, "integers >= 1")

    def restricted_to(self, names: Sequence[str]) -> ExitTube | None:
        """This tube over ``names`` only, in that order (a successor whose S uses fewer
        features than this primitive's); None if it does not measure one of them."""
        names = tuple(names)
        if names == self.feature_names:
            return self
        index = {n: i for i, n in enumerate(self.feature_names)}
        if any(n not in index for n in names):
            return None
        pick = [index[n] for n in names]
        below = tuple(self.below[i] for i in pick)
        above = tuple(self.above[i] for i in pick)
        return ExitTube(names, below, above, self.quantile, self.n_runs, self.seed)

    @property
    def faces(self) -> np.ndarray:
        """(2k,) the inward shift of each box face, lower faces first (a box's margins)."""
        return np.concatenate([self.below, self.above])

    def to_dict(self) -> dict[str, Any]:
        return {
            "feature_names": list(self.feature_names),
            "below": list(self.below),
            "above": list(self.above),
            "quantile": self.quantile,
            "n_runs": self.n_runs,
            "seed": self.seed,
        }

    @classmethod
    def from_dict(cls, doc: dict[str, Any]) -> ExitTube:
        """Raises KeyError / TypeError on a malformed document (the caller names the file)."""
        return cls(
            tuple(doc["feature_names"]),
            tuple(float(v) for v in doc["below"]),
            tuple(float(v) for v in doc["above"]),
            float(doc["quantile"]),
            int(doc["n_runs"]),
            int(doc.get("seed", -1)),
        )


def measure_exit_tube(
    feature_names: Sequence[str],
    lowest: np.ndarray,
    highest: np.ndarray,
    quantile: float = 0.95,
    seed: int = -1,
) -> ExitTube:
    """The tube over r runs from each run's extremes of φ(x(t)) - φ(x*(t)) after Δt_min:
    ``lowest`` and ``highest`` (r, k), feature units.

    Raises:
        OutOfRangeError: no run, or arrays that are not (r, k).
    """
    k = len(tuple(feature_names))
    lowest, highest = np.asarray(lowest, dtype=float), np.asarray(highest, dtype=float)
    if lowest.ndim != 2 or lowest.shape[1] != k or highest.shape != lowest.shape:
        raise OutOfRangeError(
            "exit tube extremes shape", (lowest.shape, highest.shape), f"(r, {k}) each"
        )
    if lowest.shape[0] == 0:
        raise OutOfRangeError("exit tube runs", 0, "at least one run with a sample after Δt_min")
    # How far under and over x*'s feature the robot went (0 where it never crossed it).
    below = np.quantile(np.maximum(-lowest, 0.0), quantile, axis=0, method="higher")
    above = np.quantile(np.maximum(highest, 0.0), quantile, axis=0, method="higher")
    return ExitTube(
        tuple(feature_names),
        tuple(float(v) for v in below),
        tuple(float(v) for v in above),
        float(quantile),
        int(lowest.shape[0]),
        int(seed),
    )
