"""The identified safe RoA and convergence of a primitive: a frozen record and its data file."""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from mp_ompl.errors import OutOfRangeError, UnavailableError, UnknownNameError
from mp_ompl.identify.binomial import BinomialEstimate
from mp_ompl.identify.envelope import FlooredExponentialConvergence
from mp_ompl.identify.features import CoordinateFeatures, FeatureMap
from mp_ompl.identify.region import FeatureRegion, RegionUnion, region_from_dict
from mp_ompl.identify.region_set import RegionSet
from mp_ompl.sets import Ball, Box, StateSet
from mp_ompl.tube import ExitTube

FORMAT = "mp_ompl.identify/roa"
FORMAT_VERSION = 1


def _est_to_dict(e: BinomialEstimate) -> dict[str, Any]:
    return e.as_dict()


def _est_from_dict(d: dict[str, Any]) -> BinomialEstimate:
    tag = f"{100 * d['confidence']:g}".replace(".", "_")
    return BinomialEstimate(
        int(d["successes"]),
        int(d["trials"]),
        float(d["rate"]),
        float(d[f"lower{tag}"]),
        float(d[f"upper{tag}"]),
        float(d["confidence"]),
        str(d["method"]),
    )


@dataclass(frozen=True)
class IdentifiedRoa:
    """What identification measured for one primitive; serialises to a versioned JSON file.

    Attributes:
        primitive: the primitive's name.
        feature_id, feature_names, feature_units: the feature map S is expressed in.
        region: S in feature space (after the held-out scale ``scale``).
        m, alpha_per_s, epsilon, deviation_floor: the convergence (see
            :mod:`mp_ompl.identify.envelope`); ε in the units of ||W (x - x*)||.
        target, confidence, interval_method: the soundness requirement.
        soundness: P(success | x0 ∈ S) on held-out samples, with one-sided bounds.
        coverage: P(x0 ∈ S | success) on held-out samples.
        within_eps_at_dt_min: P(||W(x - x*)|| <= ε at t0 + Δt_min | x0 ∈ S), held-out.
        meets_target: soundness.lower >= target.
        n_samples, n_fit, n_holdout, n_trial_errors: sample counts (trials that raised are
            counted, not placed in feature space).
        n_select: trials that chose S's scale, between the fit and held-out ones; 0 in
            files made before the third split, whose scale was chosen on the held-out
            samples that also certify it.
        campaign_seed: trial i ran with ``trial_seed(campaign_seed, i)``, i < n_samples.
        system: the system factory; system_params: its parameters.
        settings: the fit settings (quantiles, fractions, growth step).
        code_version: the code that made it.
        stack: {distribution: version} of what the code ran on (mp-ompl and everything it
            requires, :func:`mp_ompl.provenance.stack_versions`): physics moves between
            MuJoCo releases, so S is a fact about one stack.
        dead_time: whether the runs were labelled, and the envelope fitted, from t0 plus
            the primitive's dead time (:meth:`MotionPrimitive.dead_time_s`). Such a file
            is sound only for a primitive with that dead time; one without (False) stays
            sound for a primitive with one, whose Δt_min is then only longer.
        exit_tube: how far the robot's features leave x* after Δt_min
            (:mod:`mp_ompl.tube`), measured by ``validate`` on fresh starts in S; None
            when not measured (the next primitive's S is then tested at x* alone).
    """

    primitive: str
    feature_id: str
    feature_names: tuple[str, ...]
    feature_units: tuple[str, ...]
    region: FeatureRegion | RegionUnion
    scale: float
    m: float
    alpha_per_s: float
    epsilon: float
    deviation_floor: float
    tau_c_s: float
    target: float
    confidence: float
    interval_method: str
    soundness: BinomialEstimate
    coverage: BinomialEstimate
    within_eps_at_dt_min: BinomialEstimate
    meets_target: bool
    n_samples: int
    n_fit: int
    n_holdout: int
    n_trial_errors: int
    campaign_seed: int
    system: str
    system_params: dict[str, Any] = field(default_factory=dict)
    settings: dict[str, Any] = field(default_factory=dict)
    code_version: str = ""
    n_select: int = 0
    exit_tube: ExitTube | None = None
    stack: dict[str, str] = field(default_factory=dict)
    dead_time: bool = False

    # -- what the planner uses --------------------------------------------------------

    def convergence(self) -> FlooredExponentialConvergence:
        """The identified convergence, for ``MotionPrimitive(convergence=...)``."""
        return FlooredExponentialConvergence(
            m=self.m,
            alpha_per_s=self.alpha_per_s,
            epsilon=self.epsilon,
            deviation_floor=self.deviation_floor,
        )

    def state_set(self, features: FeatureMap) -> StateSet:
        """S as an mp_ompl StateSet over the state, through ``features``.

        Coordinate features give a :class:`~mp_ompl.sets.Box` (or a Ball for a round
        ellipsoid); any other map a :class:`~mp_ompl.identify.region_set.RegionSet`, whose
        margins are the region's margins of φ(x, ξ) (either backend) and which can shrink by
        an exit tube.

        Raises:
            UnknownNameError: ``features`` is not the map the data was fitted over.
        """
        if features.feature_id != self.feature_id or tuple(features.names) != self.feature_names:
            raise UnknownNameError(
                f"feature map for {self.primitive}",
                f"{features.feature_id}{list(features.names)}",
                (f"{self.feature_id}{list(self.feature_names)}",),
            )
        region = self.region
        if isinstance(features, CoordinateFeatures) and isinstance(region, FeatureRegion):
            if region.family == "box":
                return Box(tuple(region.lower), tuple(region.upper), features.dims)
            radii = set(region.extent_high)
            if len(radii) == 1 and min(radii) > 0:
                return Ball(region.center, float(region.extent_high[0]), features.dims)

        return RegionSet(features, region)

    # -- data file ----------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The JSON document (format, version, then every field)."""
        doc = {"format": FORMAT, "format_version": FORMAT_VERSION}
        body = asdict(self)
        reg = self.region
        body["region"] = reg.to_dict() if isinstance(reg, RegionUnion) else asdict(reg)
        for key in ("soundness", "coverage", "within_eps_at_dt_min"):
            body[key] = _est_to_dict(getattr(self, key))
        if not self.stack:
            del body["stack"]  # files made before it was recorded keep their bytes
        if self.exit_tube is None:
            del body["exit_tube"]  # files without a tube keep their bytes
        else:
            body["exit_tube"] = self.exit_tube.to_dict()
        doc.update(body)
        return doc

    @classmethod
    def from_dict(cls, doc: dict[str, Any]) -> IdentifiedRoa:
        """Inverse of :meth:`to_dict`.

        Raises:
            UnknownNameError: another format or an unknown version.
            OutOfRangeError: a missing or malformed field.
        """
        if doc.get("format") != FORMAT:
            raise UnknownNameError("data file format", doc.get("format"), (FORMAT,))
        if doc.get("format_version") != FORMAT_VERSION:
            raise UnknownNameError("data file format_version", doc.get("format_version"), ("1",))
        try:
            body = {k: v for k, v in doc.items() if k not in ("format", "format_version")}
            body["region"] = region_from_dict(body["region"])
            for key in ("soundness", "coverage", "within_eps_at_dt_min"):
                body[key] = _est_from_dict(body[key])
            body["feature_names"] = tuple(body["feature_names"])
            body["feature_units"] = tuple(body["feature_units"])
            if body.get("exit_tube") is not None:
                body["exit_tube"] = ExitTube.from_dict(body["exit_tube"])
            return cls(**body)
        except (KeyError, TypeError, ValueError) as e:
            raise OutOfRangeError("data file field", str(e), "a complete roa document") from e

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the JSON data file (sorted keys, so the same result gives the same bytes)."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        text = json.dumps(self.to_dict(), indent=2, sort_keys=True, allow_nan=True)
        p.write_text(text + "\n")
        return p

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> IdentifiedRoa:
        """Read a data file written by :meth:`save`.

        Raises:
            UnavailableError: no such file, or not JSON.
            UnknownNameError / OutOfRangeError: see :meth:`from_dict`.
        """
        p = Path(path)
        try:
            doc = json.loads(p.read_text())
        except (OSError, json.JSONDecodeError) as e:
            raise UnavailableError(f"roa data file {p}", str(e)) from e
        return cls.from_dict(doc)

    def __post_init__(self) -> None:
        for name in ("m", "alpha_per_s", "epsilon"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise OutOfRangeError(name, v, "(0, inf)")
