"""Parametric regions in feature space and the search for the largest sound one.

Two families, both about a nominal centre c:

* ``box``: c - lo <= φ <= c + hi (2k extents, one per side: height and tilt need not be
  symmetric);
* ``ellipsoid``: Σ ((φ_i - c_i) / r_i)² <= 1 (k semi-axes, axis-aligned).

Fitting has three stages on disjoint samples. On the fit split the extents grow
round-robin by a factor (1 + step), each growth kept while the region's empirical success
rate is not confidently below the target (its one-sided upper bound stays >= target),
so isolated failures do not stop it but a wall of failures does. On the selection split
the region is then scaled down, s = 1, 0.98, 0.96, ..., until the one-sided lower bound of
its success rate is >= a selection target (:func:`certify_scale`). The held-out split
only measures the chosen region: its bound is the certificate, on samples that chose
nothing (see :class:`~mp_ompl.identify.estimate.FitConfig`).

Boxes can instead be peeled (:func:`peel_boxes`, PRIM): from the fit samples' bounding box,
cut a few per cent off the face whose cut raises the success rate most, until no failure
is left; the selection split then picks the largest box on that path that reaches the
selection target (:func:`choose_region`). Growth about a centre stops a direction at the
first wall of failures and can then only scale every direction down together; peeling
cuts a corner of failures off along the face that costs least.

Starts are often multimodal — a robot resting on the ground, one standing, one in the air
— and one box about one centre must then either span the empty space between the modes or
leave a mode out. :class:`RegionUnion` is S as the union of several such regions, one grown
about each mode's centre (given by the caller, who knows the modes); the scale and the
certificate are the union's, at a common scale.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace

import numpy as np

from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.identify.binomial import BinomialEstimate, estimate
from mp_ompl.ops import NUMPY, Ops, Vector

FAMILIES = ("box", "ellipsoid")


def _floats(values) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


@dataclass(frozen=True)
class FeatureRegion:
    """A box or axis-aligned ellipsoid in feature space.

    Attributes:
        family: ``"box"`` or ``"ellipsoid"``.
        center: c (k,).
        extent_low, extent_high: (k,) distances from c to the lower and upper faces (box);
            for the ellipsoid both are the semi-axes r.
    """

    family: str
    center: tuple[float, ...]
    extent_low: tuple[float, ...]
    extent_high: tuple[float, ...]

    def __post_init__(self) -> None:
        if self.family not in FAMILIES:
            raise UnknownNameError("region family", self.family, FAMILIES)
        k = len(self.center)
        if not (len(self.extent_low) == len(self.extent_high) == k >= 1):
            raise OutOfRangeError(
                "region extents", (self.extent_low, self.extent_high), f"{k} each"
            )
        for name, vals in (("extent_low", self.extent_low), ("extent_high", self.extent_high)):
            if any(not (math.isfinite(v) and v >= 0.0) for v in vals):
                raise OutOfRangeError(f"region {name}", vals, "finite values >= 0")
        if self.family == "ellipsoid" and self.extent_low != self.extent_high:
            raise OutOfRangeError("ellipsoid extents", self.extent_low, "extent_low == extent_high")

    @property
    def lower(self) -> np.ndarray:
        return np.asarray(self.center) - np.asarray(self.extent_low)

    @property
    def upper(self) -> np.ndarray:
        return np.asarray(self.center) + np.asarray(self.extent_high)

    def scaled(self, s: float) -> FeatureRegion:
        """The region with every extent multiplied by s >= 0."""
        return replace(
            self,
            extent_low=tuple(float(s * v) for v in self.extent_low),
            extent_high=tuple(float(s * v) for v in self.extent_high),
        )

    def floored(self, floors: Mapping[int, float]) -> FeatureRegion:
        """The box with the lower face of each feature i in ``floors`` moved down to
        ``floors[i]`` (where it is above it).

        Raises:
            OutOfRangeError: an ellipsoid (its extents are symmetric).
        """
        return self._widened(floors, upper=False, what="floored")

    def reaching(self, upper_minimums: Mapping[int, float]) -> FeatureRegion:
        """The box with the upper face of each feature i in ``upper_minimums`` moved up to
        ``upper_minimums[i]`` (where it is below it).

        Raises:
            OutOfRangeError: an ellipsoid (its extents are symmetric).
        """
        return self._widened(upper_minimums, upper=True, what="reaching")

    def _widened(self, faces: Mapping[int, float], upper: bool, what: str) -> FeatureRegion:
        if not faces:
            return self
        if self.family != "box":
            raise OutOfRangeError(f"{what} region family", self.family, "box")
        ext = list(self.extent_high if upper else self.extent_low)
        for i, v in faces.items():
            reach = float(v) - self.center[i] if upper else self.center[i] - float(v)
            ext[i] = max(ext[i], reach)
        if upper:
            return replace(self, extent_high=tuple(ext))
        return replace(self, extent_low=tuple(ext))

    def contains(self, phi: np.ndarray) -> np.ndarray:
        """Membership (r,) bool of feature points (r, k)."""
        phi = np.atleast_2d(phi)
        c = np.asarray(self.center)
        if self.family == "box":
            return np.all((phi >= self.lower) & (phi <= self.upper), axis=1)
        r = np.asarray(self.extent_high)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(r > 0, (phi - c) / r, np.where(phi == c, 0.0, np.inf))
        return np.sum(u * u, axis=1) <= 1.0

    def margins(self, phi: Vector, ops: Ops = NUMPY, shift: np.ndarray | None = None) -> Vector:
        """Smooth margins, >= 0 inside: 2k face distances (box, feature units) or one
        (1 - Σ u²)/2 (ellipsoid, dimensionless).

        ``shift`` (2k,): move the box's faces inward by these distances, lower faces first
        (an exit tube, :mod:`mp_ompl.tube`); boxes only (the caller checks)."""
        k = len(self.center)
        if self.family == "box":
            lo, hi = self.lower, self.upper
            if shift is not None:
                lo, hi = lo + shift[:k], hi - shift[k:]
            items = [phi[i] - float(lo[i]) for i in range(k)]
            items += [float(hi[i]) - phi[i] for i in range(k)]
            return ops.vector(items) if ops.symbolic else np.array(items, dtype=float)
        terms = [((phi[i] - self.center[i]) / self.extent_high[i]) ** 2 for i in range(k)]
        value = 0.5 * (1.0 - sum(terms))
        return ops.vector([value]) if ops.symbolic else np.array([value], dtype=float)

    @property
    def n_margins(self) -> int:
        return 2 * len(self.center) if self.family == "box" else 1


@dataclass(frozen=True)
class RegionUnion:
    """The union of regions (S with several modes; see the module text).

    Attributes:
        members: the regions (each a :class:`FeatureRegion`, at least two).
    """

    members: tuple[FeatureRegion, ...]

    def __post_init__(self) -> None:
        if len(self.members) < 2 or not all(isinstance(m, FeatureRegion) for m in self.members):
            raise OutOfRangeError("union members", self.members, "two or more FeatureRegions")
        k = {len(m.center) for m in self.members}
        if len(k) != 1:
            raise OutOfRangeError("union member dimensions", sorted(k), "one feature count")

    @property
    def family(self) -> str:
        return "union"

    @property
    def lower(self) -> np.ndarray:
        """(k,) lower corner of the members' bounding box."""
        return np.min([m.lower for m in self.members], axis=0)

    @property
    def upper(self) -> np.ndarray:
        """(k,) upper corner of the members' bounding box."""
        return np.max([m.upper for m in self.members], axis=0)

    def scaled(self, s: float) -> RegionUnion:
        """Every member scaled about its own centre."""
        return replace(self, members=tuple(m.scaled(s) for m in self.members))

    def floored(self, floors: Mapping[int, float]) -> RegionUnion:
        """Every member floored (:meth:`FeatureRegion.floored`)."""
        return replace(self, members=tuple(m.floored(floors) for m in self.members))

    def reaching(self, upper_minimums: Mapping[int, float]) -> RegionUnion:
        """The first member (the main mode, about ``FitConfig.center``: the one other
        primitives hand the robot over to) reaching ``upper_minimums``
        (:meth:`FeatureRegion.reaching`); the others as they are."""
        first, *rest = self.members
        return replace(self, members=(first.reaching(upper_minimums), *rest))

    def contains(self, phi: np.ndarray) -> np.ndarray:
        """Membership (r,) bool: in any member."""
        return np.any([m.contains(phi) for m in self.members], axis=0)

    def margins(
        self,
        phi: Vector,
        ops: Ops = NUMPY,
        shift: np.ndarray | Sequence[np.ndarray] | None = None,
    ) -> Vector:
        """One margin, max over members of each member's smallest margin (>= 0 inside).

        Piecewise smooth (a refinement NLP sees the member its iterate is in). ``shift``:
        every member's faces moved inward (see :meth:`FeatureRegion.margins`), by one
        (2k,) array for all or a sequence of one per member."""
        best = None
        shifts: Sequence[np.ndarray | None]
        if shift is None or isinstance(shift, np.ndarray):
            shifts = (shift,) * len(self.members)
        else:
            shifts = shift
        for j, m in enumerate(self.members):
            mm = m.margins(phi, ops, shifts[j])
            inner = mm[0]
            for i in range(1, m.n_margins):
                inner = ops.fmin(inner, mm[i])
            best = inner if best is None else ops.fmax(best, inner)
        # (np.array, not float(): under the batch backend ``best`` is a (B,) column.)
        return ops.vector([best]) if ops.symbolic else np.array([best], dtype=float)

    @property
    def n_margins(self) -> int:
        return 1

    def to_dict(self) -> dict:
        return {"family": "union", "members": [asdict(m) for m in self.members]}


def region_from_dict(doc: dict) -> FeatureRegion | RegionUnion:
    """A region from its JSON form (``asdict`` of a FeatureRegion, or a union's).

    Raises:
        KeyError / TypeError: a malformed document (the caller names the file).
    """
    if doc["family"] == "union":
        return RegionUnion(tuple(_feature_region_from_dict(m) for m in doc["members"]))
    return _feature_region_from_dict(doc)


def _feature_region_from_dict(doc: dict) -> FeatureRegion:
    return FeatureRegion(
        doc["family"], tuple(doc["center"]), tuple(doc["extent_low"]), tuple(doc["extent_high"])
    )


def grow_region(
    phi: np.ndarray,
    success: np.ndarray,
    center: np.ndarray,
    scale: np.ndarray,
    family: str,
    target: float,
    confidence: float,
    method: str,
    step: float = 0.05,
    start: float = 0.05,
    max_steps: int = 2000,
    into_data_only: bool = False,
) -> FeatureRegion:
    """Grow a region about ``center`` on the fit samples (see the module text).

    Args:
        phi: (r, k) features of the fit samples; success: (r,) bool.
        center: (k,); scale: (k,) > 0, the initial extents are ``start * scale``.
        family: ``"box"`` or ``"ellipsoid"``.
        into_data_only: a direction also stops when its step takes in no new sample, so
            the region never spans empty feature space (a mode of S about a cluster of
            starts, with nothing sampled between it and the others).

    Raises:
        UnknownNameError: an unknown family.
        OutOfRangeError: a non-positive scale or step.
    """
    if family not in FAMILIES:
        raise UnknownNameError("region family", family, FAMILIES)
    if np.any(~(scale > 0)) or not step > 0:
        raise OutOfRangeError("feature scale / growth step", (scale, step), "> 0")
    k = center.size
    n_dirs = 2 * k if family == "box" else k
    ext = np.concatenate([start * scale] * (2 if family == "box" else 1))  # (n_dirs,)
    # Extents never pass the sampled range: nothing beyond it was tested.
    # (A centre outside the samples' range, e.g. exactly at rest, gets no extent there.)
    reach = np.maximum(np.concatenate([center - phi.min(axis=0), phi.max(axis=0) - center]), 0)
    if family == "ellipsoid":
        reach = np.maximum(reach[:k], reach[k:])
    ext = np.minimum(ext, reach)

    c = _floats(center)

    def region(e: np.ndarray) -> FeatureRegion:
        ext = _floats(e)
        if family == "box":
            return FeatureRegion(family, c, ext[:k], ext[k:])
        return FeatureRegion(family, c, ext, ext)

    def acceptable(e: np.ndarray, n_before: int) -> tuple[bool, int]:
        inside = region(e).contains(phi)
        n = int(inside.sum())
        if into_data_only and n <= n_before:
            return False, n
        if n == 0:
            return True, n
        ok = estimate(int(success[inside].sum()), n, confidence, method).upper >= target
        return ok, n

    frozen = np.zeros(n_dirs, dtype=bool)
    n_in = int(region(ext).contains(phi).sum())
    for _ in range(max_steps):
        if frozen.all():
            break
        for j in range(n_dirs):
            if frozen[j]:
                continue
            trial = ext.copy()
            trial[j] = min(trial[j] * (1.0 + step), reach[j])
            ok, n = (False, n_in) if trial[j] <= ext[j] else acceptable(trial, n_in)
            if not ok:
                frozen[j] = True
            else:
                ext, n_in = trial, n
    return region(ext)


def choose_region(
    candidates: list,
    phi: np.ndarray,
    success: np.ndarray,
    target: float,
    confidence: float,
    method: str,
) -> tuple[int, BinomialEstimate, bool]:
    """The first of ``candidates`` (largest first) whose success bound on (phi (r, k),
    success (r,)) is >= target.

    Returns:
        (its index, the estimate inside it, whether the target was met); when none meets
        it, the candidate with the highest lower bound.

    Raises:
        OutOfRangeError: no candidates.
    """
    best: tuple[int, BinomialEstimate] | None = None
    for i, region in enumerate(candidates):
        inside = region.contains(phi)
        est = estimate(int(success[inside].sum()), int(inside.sum()), confidence, method)
        if est.lower >= target:
            return i, est, True
        if best is None or est.lower > best[1].lower:
            best = (i, est)
    if best is None:
        raise OutOfRangeError("candidate regions", candidates, "at least one")
    return best[0], best[1], False


def certify_scale(
    region: FeatureRegion | RegionUnion,
    phi: np.ndarray,
    success: np.ndarray,
    target: float,
    confidence: float,
    method: str,
    step: float = 0.02,
    floors: Mapping[int, float] | None = None,
    upper_minimums: Mapping[int, float] | None = None,
) -> tuple[float, BinomialEstimate, bool]:
    """The largest s in {1, 1 - step, ...} whose success bound on (phi, success) is >= target.

    ``floors``: lower faces held where they are whatever s (``s·region`` floored there);
    ``upper_minimums``: upper faces never scaled below these values (``reaching``).

    Returns:
        (s, the estimate inside s·region, whether the target was met); when no s meets it,
        the s with the highest lower bound.
    """
    scales = [float(s) for s in np.arange(1.0, 0.0, -step)]
    if not scales:
        raise OutOfRangeError("scale step", step, "(0, 1)")
    candidates = [
        region.scaled(s).floored(floors or {}).reaching(upper_minimums or {}) for s in scales
    ]
    i, est, met = choose_region(candidates, phi, success, target, confidence, method)
    return scales[i], est, met


def peel_boxes(
    phi: np.ndarray,
    success: np.ndarray,
    center: np.ndarray,
    fraction: float = 0.05,
    min_support: int = 10,
    floors: Mapping[int, float] | None = None,
    upper_minimums: Mapping[int, float] | None = None,
) -> list[FeatureRegion]:
    """The peeling path of boxes on the fit samples, largest first (PRIM's top-down
    peeling: Friedman and Fisher, "Bump hunting in high-dimensional data", 1999).

    The first box is the samples' bounding box. Each next one cuts ``fraction`` of the
    current box's samples off the one face (2k candidates) whose cut raises the success
    rate most per sample it cuts off (ties: the cut that keeps more samples). Friedman and
    Fisher rank cuts by the rate they leave; per sample cut off is their variant for faces
    at a tied value, where a "5 %" cut can take a fifth of the samples (a sampler that
    draws many starts at one pose). The path ends when the box holds no failure or fewer
    than ``min_support`` samples. Failures in a corner of feature space (fast *and*
    violent, where slow-and-violent and fast-and-calm succeed) are cut off along one
    face, where growth about a centre stops at the corner and can then only scale every
    direction down. Failures sprinkled through the samples are not, and then the path
    ends early in a box the fit split happens to hold no failure in. The faces never pass
    the sampled range. ``center`` (k,) is kept as each box's nominal centre, moved inside
    the box when a cut passes it. ``floors`` {feature: value}: lower faces that are never
    cut and sit at that value on every box (S's floor, e.g. a robot at rest: see
    ``FitConfig.floor_features``). ``upper_minimums`` {feature: value}: upper faces never
    cut below that value (what S must admit, e.g. the states other primitives hand the
    robot over in: see ``FitConfig.upper_minimums``); a cut there stops at the value, and
    every sample at or below it stays; above the sampled range, the face sits at the
    value on every box (S then reaches where no fit start was).

    Raises:
        OutOfRangeError: a fraction not in (0, 0.5), no samples, or an upper minimum on a
            feature index not in [0, k).
    """
    if not 0.0 < fraction < 0.5:
        raise OutOfRangeError("peel fraction", fraction, "(0, 0.5)")
    if len(phi) == 0:
        raise OutOfRangeError("fit samples", 0, ">= 1")
    k = phi.shape[1]
    floors = dict(floors or {})
    mins = {int(i): float(v) for i, v in (upper_minimums or {}).items()}
    lo, hi = phi.min(axis=0), phi.max(axis=0)  # (k,) each
    if any(not 0 <= i < k for i in mins):
        raise OutOfRangeError("upper minimum feature indices", sorted(mins), f"[0, {k})")

    def box(lo: np.ndarray, hi: np.ndarray) -> FeatureRegion:
        lo, hi = lo.copy(), hi.copy()
        for i, v in floors.items():
            lo[i] = min(lo[i], v)
        for i, v in mins.items():
            hi[i] = max(hi[i], v)
        c = np.clip(center, lo, hi)
        # one ulp out, so that c - (c - lo) rounding above lo cannot drop the face's sample
        ext_lo, ext_hi = np.nextafter(c - lo, np.inf), np.nextafter(hi - c, np.inf)
        return FeatureRegion("box", _floats(c), _floats(ext_lo), _floats(ext_hi))

    inside = np.ones(len(phi), dtype=bool)
    path = [box(lo, hi)]
    while int(inside.sum()) >= min_support and not success[inside].all():
        n = int(inside.sum())
        rate = float(success[inside].mean())
        best = None
        for j in range(k):
            col = phi[:, j]
            for upper in (False, True) if j not in floors else (True,):
                cut = np.quantile(col[inside], 1.0 - fraction if upper else fraction)
                if upper and j in mins and cut <= mins[j]:
                    # the face stops at its minimum: the box keeps what lies below it
                    keep = inside & (col <= mins[j])
                else:
                    keep = inside & ((col < cut) if upper else (col > cut))
                n_keep = int(keep.sum())
                if 0 < n_keep < n:
                    # gain in rate per start cut off: a face at a tied value (many starts
                    # drawn at one pose) would otherwise cut far more than ``fraction``
                    key = ((float(success[keep].mean()) - rate) / (n - n_keep), n_keep)
                    if best is None or key > best[0]:
                        best = (key, keep)
        if best is None:  # every face is one tied value: nothing left to cut
            break
        inside = best[1]
        lo, hi = phi[inside].min(axis=0), phi[inside].max(axis=0)
        path.append(box(lo, hi))
    return path
