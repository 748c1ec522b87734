"""Identification end to end: campaign -> labels -> ε, (M, α) -> S -> soundness, coverage.

    from mp_ompl.identify import FitConfig, estimate_roa
    result, table = estimate_roa("mp_ompl.identify.toy:toy_system", {}, n_samples=2000, seed=0)
    result.save("toy.json")
    prim.safe_roa = result.state_set(features); prim.convergence = result.convergence()

Labels of a run (Definition 1, Proposition 1):
  safe       the rollout reported no failure and every sample lay in C(ξ);
  converged  ||W(x(t) - x*(t))|| <= ε for all t >= t0 + Δt_min(x0, ξ, t0), with the run
             lasting at least that long (a run too short to tell is not converged);
  success    safe and converged.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from mp_ompl.campaign import run_campaign
from mp_ompl.errors import OutOfRangeError, SolverError
from mp_ompl.identify.binomial import METHODS, BinomialEstimate, estimate
from mp_ompl.identify.envelope import fit_convergence, fit_envelope, settled_errors
from mp_ompl.identify.labels import (
    RunLabels,
    dead_times,
    features_of,
    label_runs,
    ok_rows,
    traces_of,
)
from mp_ompl.identify.region import (
    FAMILIES,
    FeatureRegion,
    RegionUnion,
    certify_scale,
    choose_region,
    grow_region,
    peel_boxes,
)
from mp_ompl.identify.result import IdentifiedRoa
from mp_ompl.identify.system import SYSTEM_KEY, TUBE_GRID_S, build_system, identification_trial
from mp_ompl.provenance import code_version, stack_versions
from mp_ompl.tube import ExitTube, measure_exit_tube

#: How S's shape is searched on the fit split (see :class:`FitConfig`).
SEARCHES = ("grow", "peel")


@dataclass(frozen=True)
class FitConfig:
    """Settings of :func:`fit_roa` (defaults: the certificate's 0.99 at 95 %, Clopper–Pearson).

    Attributes:
        target: required one-sided lower bound of P(success | x0 ∈ S).
        confidence: of every bound (one-sided).
        interval_method: ``"clopper-pearson"`` or ``"wilson"``.
        family: ``"box"`` or ``"ellipsoid"``.
        search: ``"grow"``: extents grow about the centre on the fit split, then the
            selection split scales the region down; ``"peel"`` (boxes only): PRIM's
            peeling path from the fit samples' bounding box down
            (:func:`~mp_ompl.identify.region.peel_boxes`), and the selection split picks
            the largest box on it that reaches ``select_target``. Peeling cuts off failures
            that sit in a corner of feature space, which growth can only exclude by
            scaling every direction down (on an L-shaped basin, measured in
            ``tests/identify/test_region.py``: coverage 0.83-0.85 against 0.49-0.57; on
            the A1's Stand, sounder on fresh starts at lower coverage, see
            ``loco.roa.A1_FIT``).
        peel_fraction: the share of a box's fit samples each peel cuts off.
        floor_features: features whose lower face is S's floor (boxes only): never
            searched, it stays at the lowest fit start's value whatever the search and
            the scale, and the certificate is measured with it there. For a robot's tilt
            and speeds, where the floor is the rest: a start more upright and slower than
            a successful one is no harder, while cutting that face only drops the
            sampler's exactly-at-rest starts (an artefact of how they are drawn) together
            with the failures they happen to hold.
        upper_minimums: (feature index, value) pairs (boxes only): S's upper face on that
            feature is never below the value, whatever the search and the scale, and the
            certificate is measured with it there; on a union, the main mode's (about
            ``center``). For what S must admit to be of use in a graph: the states the
            other primitives hand the robot over in (their exit tubes about a prediction
            at rest, :mod:`mp_ompl.tube`). A peel that cuts a face inside them fits a set
            nothing can be planned into. A value above the fit starts' range extends S
            where no fit start was: the held-out certificate covers that part only where
            held-out starts fall, and the samplers should reach it (a small run's
            seldom do).
        holdout_fraction: the last fraction of trials (by index), used only to certify and
            report: soundness, coverage and within-ε-at-Δt_min are measured there.
        select_fraction: the fraction before it, used only to choose S's scale (the
            largest scale whose lower bound there is >= ``select_target``; peeling: the
            largest box on the path). Choosing the scale and
            certifying it on the same samples makes the certificate optimistic (the scale
            is picked where the failures happen to fall outside); 0 does that anyway (the
            behaviour of data files without ``n_select``). The first
            1 - holdout_fraction - select_fraction fit ε, the envelope and S's shape. The
            selection split must be about as large as the held-out one: when it holds too
            few starts in S to reach the target at all, the scale with its highest lower
            bound is taken, which is the largest before its first failure.
        select_target: the lower bound the selection split must reach (None: halfway
            between target and 1, so 0.995 for 0.99). Aiming at the target itself picks
            the largest scale that passes, partly by luck, whose true rate then sits near
            the target, and the held-out certificate can fail (on the cubic toy with the
            Wilson ellipsoid: 451/452 selected, 464/468 held out, lower 0.981).
        epsilon_quantile, epsilon_margin: ε is the margin times this order statistic of
            the settled errors of safe runs (see
            :func:`~mp_ompl.identify.envelope.fit_convergence`).
        envelope_quantile: the envelope must hold for this fraction of the runs it is fitted
            on (1: all).
        settle_fraction: the settled error is sup e(t) over this last fraction of a run.
        center: S's nominal centre in features (None: median of successful fit starts).
        extra_centers: centres of further modes of the starts (features, each (k,)), e.g.
            a robot resting on the ground where most starts are upright: S is then the
            union of one region grown about each mode (``center`` first), certified
            together; a mode no successful start is nearest to is dropped.
        feature_scale: initial extent unit per feature (None: std of the fit starts).
        growth_step, scale_step: relative steps of the S search.
        refit_envelope_in_s: refit (M, α) on the runs that start in the first S found (the
            transfer applies only there), then refit S. A smaller M, still certified on
            held-out samples, but the envelope then comes from fewer, interior runs and can
            be beaten by starts at S's far corners (on the cubic toy a noise-free start at
            the corner exceeds it); off by default, the envelope then covers every
            settled run, inside S or not.
    """

    target: float = 0.99
    confidence: float = 0.95
    interval_method: str = "clopper-pearson"
    family: str = "box"
    search: str = "grow"
    peel_fraction: float = 0.05
    floor_features: tuple[int, ...] = ()
    upper_minimums: tuple[tuple[int, float], ...] = ()
    holdout_fraction: float = 1.0 / 3.0
    select_fraction: float = 1.0 / 3.0
    select_target: float | None = None
    epsilon_quantile: float = 0.999
    envelope_quantile: float = 1.0
    settle_fraction: float = 0.25
    epsilon_margin: float = 2.0
    center: tuple[float, ...] | None = None
    extra_centers: tuple[tuple[float, ...], ...] = ()
    feature_scale: tuple[float, ...] | None = None
    growth_step: float = 0.05
    scale_step: float = 0.02
    refit_envelope_in_s: bool = False

    def __post_init__(self) -> None:
        for name, lo, hi in (
            ("target", 0.0, 1.0),
            ("confidence", 0.5, 1.0),
            ("holdout_fraction", 0.0, 1.0),
        ):
            v = getattr(self, name)
            if not (lo < v < hi):
                raise OutOfRangeError(name, v, f"({lo:g}, {hi:g})")
        if self.select_target is not None and not (0.0 < self.select_target < 1.0):
            raise OutOfRangeError("select_target", self.select_target, "(0, 1) or None")
        if not (0.0 <= self.select_fraction < 1.0 - self.holdout_fraction):
            raise OutOfRangeError(
                "select_fraction",
                self.select_fraction,
                f"[0, 1 - holdout_fraction) = [0, {1.0 - self.holdout_fraction:g})",
            )
        if self.interval_method not in METHODS:
            raise OutOfRangeError("interval_method", self.interval_method, "|".join(METHODS))
        if self.family not in FAMILIES:
            raise OutOfRangeError("family", self.family, "|".join(FAMILIES))
        if self.search not in SEARCHES:
            raise OutOfRangeError("search", self.search, "|".join(SEARCHES))
        if self.search == "peel" and self.family != "box":
            raise OutOfRangeError("family", self.family, "box (search='peel' peels boxes)")
        if not 0.0 < self.peel_fraction < 0.5:
            raise OutOfRangeError("peel_fraction", self.peel_fraction, "(0, 0.5)")
        if any(not isinstance(i, int) or i < 0 for i in self.floor_features):
            raise OutOfRangeError("floor_features", self.floor_features, "feature indices >= 0")
        if self.floor_features and self.family != "box":
            raise OutOfRangeError("family", self.family, "box (floor_features floor boxes)")
        for pair in self.upper_minimums:
            if not (
                len(pair) == 2
                and isinstance(pair[0], int)
                and pair[0] >= 0
                and math.isfinite(pair[1])
            ):
                raise OutOfRangeError(
                    "upper_minimums", self.upper_minimums, "(index >= 0, finite value) pairs"
                )
        if self.upper_minimums and self.family != "box":
            raise OutOfRangeError("family", self.family, "box (upper_minimums hold box faces)")
        for c in self.extra_centers:
            if not all(math.isfinite(v) for v in c):
                raise OutOfRangeError("extra_centers", self.extra_centers, "finite centres")


def _nearest_centre(phi: np.ndarray, centres: list, scale: np.ndarray) -> np.ndarray:
    """Index (r,) of the centre nearest each start (phi (r, k)), in units of ``scale``."""
    u = phi / scale
    d2 = np.stack([np.sum((u - c / scale) ** 2, axis=1) for c in centres])  # (K, r)
    return np.argmin(d2, axis=0)


def _union(members: list) -> FeatureRegion | RegionUnion:
    """S from its modes' regions: the region itself when there is one."""
    return members[0] if len(members) == 1 else RegionUnion(tuple(members))


def _mode_regions(
    phi: np.ndarray, ok: np.ndarray, centres: list, scale: np.ndarray, grow: dict
) -> list:
    """The regions of S's modes on the fit split (phi (r, k), ok (r,)), the first about
    ``centres[0]``. Each further mode takes the successful starts nearer (in units of
    ``scale``) to its centre than to the others, and its region grows about their median
    (one k-means step: a mode named roughly lands on its data, and a start cluster on the
    main region's edge keeps a region of its own when the certificate scales S down); it
    grows only into sampled starts, never across the empty space between the modes. A
    mode no successful start is nearest to was never tested and is dropped."""
    regions = [grow_region(phi, ok, centres[0], scale, **grow)]
    nearest = _nearest_centre(phi, centres, scale)
    for j in range(1, len(centres)):
        mine = ok & (nearest == j)
        if mine.any():
            centre = np.median(phi[mine], axis=0)
            regions.append(grow_region(phi, ok, centre, scale, into_data_only=True, **grow))
    return regions


def _peeled_region(
    phi: np.ndarray,
    success: np.ndarray,
    is_fit: np.ndarray,
    chooser: np.ndarray,
    centres: list,
    scale: np.ndarray,
    config: FitConfig,
    target: float,
    floors: dict,
    upper_minimums: dict,
) -> tuple:
    """S by peeling (``FitConfig.search = "peel"``; phi (r, k), the masks (r,)): per mode,
    the peeling path of the fit starts nearest its centre (in units of ``scale``) and the
    largest box on it whose bound on the choosing starts nearest it reaches ``target``.
    A mode no successful fit start is nearest to is dropped, as when growing. The main
    mode (j = 0) holds ``upper_minimums``.

    Returns:
        (S's region, its estimate on the choosing split).
    """
    nearest = _nearest_centre(phi, centres, scale)
    members = []
    for j, centre in enumerate(centres):
        mine = nearest == j
        fit_j = is_fit & mine
        if not (success & fit_j).any():
            continue
        if j > 0:  # as when growing: a named mode lands on its data
            centre = np.median(phi[fit_j & success], axis=0)
        path = peel_boxes(
            phi[fit_j],
            success[fit_j],
            centre,
            config.peel_fraction,
            floors=floors,
            upper_minimums=upper_minimums if j == 0 else None,
        )
        pick = chooser & mine
        i, _, _ = choose_region(
            path, phi[pick], success[pick], target, config.confidence, config.interval_method
        )
        members.append(path[i])
    if not members:
        raise SolverError("identify", "no successful fit start near any centre of S")
    region = _union(members)
    inside = region.contains(phi[chooser])
    ok = success[chooser]
    chosen = estimate(
        int((inside & ok).sum()), int(inside.sum()), config.confidence, config.interval_method
    )
    return region, chosen


@dataclass(frozen=True)
class RegionFit:
    """One round of fitting S under an envelope (M, α): what :func:`fit_roa` keeps.

    Attributes:
        labels: every usable run's labels under that envelope.
        region: S's region in feature space, at its certified scale.
        scale: the scale s chosen for the region's shape (1 when peeled).
        soundness: success rate inside the region on the held-out split.
        meets_target: whether soundness's lower bound reaches the target.
        selection: the estimate the scale was chosen on (the selection split, or the
            held-out one without a selection split).
    """

    labels: RunLabels
    region: FeatureRegion | RegionUnion
    scale: float
    soundness: BinomialEstimate
    meets_target: bool
    selection: BinomialEstimate


def fit_roa(
    table: pd.DataFrame,
    *,
    primitive: str,
    feature_id: str,
    feature_names: tuple[str, ...],
    feature_units: tuple[str, ...],
    campaign_seed: int,
    system: str = "",
    system_params: Mapping[str, Any] | None = None,
    config: FitConfig = FitConfig(),
) -> IdentifiedRoa:
    """Fit ε, (M, α) and S from an identification campaign table.

    Three splits by trial index: the first (1 - select_fraction - holdout_fraction) fit ε,
    the envelope and S's shape; the next select_fraction choose S's scale (peeling: the
    box on the peeling path); the last
    holdout_fraction only certify that scale and give soundness, coverage and
    within-ε-at-Δt_min, so the certificate is a bound on samples nothing was chosen on.

    Raises:
        OutOfRangeError: a table without the identification columns, or too few trials.
        SolverError: nothing to fit (no safe run, no decay).
    """
    need = {"trial", "error", "tau_s", "err", "d0", "features", "rollout_safe", "in_safe_set"}
    missing = sorted(need - set(table.columns))
    if missing:
        raise OutOfRangeError("campaign table columns", missing, "identification_trial's outputs")
    n_samples = len(table)
    n_holdout = round(config.holdout_fraction * n_samples)
    n_select = round(config.select_fraction * n_samples)
    n_fit = n_samples - n_holdout - n_select
    if n_fit < 2 or n_holdout < 2 or (config.select_fraction > 0 and n_select < 2):
        raise OutOfRangeError(
            "n_samples", n_samples, "enough for fit, selection and held-out splits of >= 2"
        )
    trial = table["trial"].to_numpy()
    # 0 fit, 1 select (scale), 2 held out (certificate)
    split_all = np.where(trial < n_fit, 0, np.where(trial < n_fit + n_select, 1, 2))
    ok = table["error"].isna().to_numpy()
    n_errors = int((~ok).sum())
    if "x0_in_safe_set" in table.columns:
        # S = C ∩ region: a start outside C is outside S whatever the region, so it says
        # nothing about the region and must not stop its growth nor count in its
        # certificate (nor in coverage: its run is never safe, its first sample leaves C).
        ok = ok & table["x0_in_safe_set"].fillna(False).to_numpy(bool)
    rows = table[ok].reset_index(drop=True)
    split = split_all[ok]
    is_fit, is_sel, is_hold = split == 0, split == 1, split == 2
    fit_rows = rows[is_fit].reset_index(drop=True)

    # ε: what safe runs settle to.
    fit_traces = traces_of(fit_rows)
    fit_safe = fit_rows["rollout_safe"].to_numpy(bool) & fit_rows["in_safe_set"].to_numpy(bool)
    safe_traces = [tr for tr, ok_ in zip(fit_traces, fit_safe, strict=True) if ok_]
    conv = fit_convergence(
        safe_traces,
        config.epsilon_quantile,
        config.envelope_quantile,
        config.settle_fraction,
        config.epsilon_margin,
    )
    eps, env = conv.epsilon, conv.envelope
    floor = eps

    phi = features_of(rows)
    if any(i >= phi.shape[1] for i in config.floor_features):
        raise OutOfRangeError(
            "floor_features", config.floor_features, f"indices < {phi.shape[1]} features"
        )
    floors = {i: float(phi[is_fit][:, i].min()) for i in config.floor_features}
    upper_minimums = {int(i): float(v) for i, v in config.upper_minimums}
    if any(i >= phi.shape[1] for i in upper_minimums):
        raise OutOfRangeError(
            "upper_minimums", config.upper_minimums, f"indices < {phi.shape[1]} features"
        )
    center = None if config.center is None else np.asarray(config.center, dtype=float)
    if config.feature_scale is not None:
        scale = np.asarray(config.feature_scale, dtype=float)
    else:
        scale = phi[is_fit].std(axis=0)
        scale = np.where(scale > 0, scale, 1.0)

    select_target = config.select_target
    if select_target is None:
        select_target = 0.5 * (1.0 + config.target) if n_select else config.target

    def fit_s(env) -> RegionFit:
        labels = label_runs(rows, env.m, env.alpha_per_s, eps, floor)
        ok_fit, ok_hold = labels.success[is_fit], labels.success[is_hold]
        c = center
        if c is None:
            if not ok_fit.any():
                raise SolverError("identify", "no successful run in the fit split to centre S on")
            c = np.median(phi[is_fit][ok_fit], axis=0)
        if c.shape != (phi.shape[1],) or scale.shape != (phi.shape[1],):
            raise OutOfRangeError(
                "center / feature_scale", (c.shape, scale.shape), f"({phi.shape[1]},)"
            )
        centres = [c] + [np.asarray(e, dtype=float) for e in config.extra_centers]
        if any(e.shape != c.shape for e in centres):
            raise OutOfRangeError("extra_centers", config.extra_centers, f"({c.size},) each")
        grow = dict(
            family=config.family,
            target=config.target,
            confidence=config.confidence,
            method=config.interval_method,
            step=config.growth_step,
        )
        chooser = is_sel if n_select else is_hold
        if config.search == "peel":
            s = 1.0
            region, chosen = _peeled_region(
                phi,
                labels.success,
                is_fit,
                chooser,
                centres,
                scale,
                config,
                select_target,
                floors,
                upper_minimums,
            )
        else:
            members = _mode_regions(phi[is_fit], ok_fit, centres, scale, grow)
            shape = _union(members)
            s, chosen, _ = certify_scale(
                shape,
                phi[chooser],
                labels.success[chooser],
                select_target,
                config.confidence,
                config.interval_method,
                step=config.scale_step,
                floors=floors,
                upper_minimums=upper_minimums,
            )
            region = shape.scaled(s).floored(floors).reaching(upper_minimums)
        inside = region.contains(phi[is_hold])
        sound = estimate(
            int((inside & ok_hold).sum()),
            int(inside.sum()),
            config.confidence,
            config.interval_method,
        )
        return RegionFit(labels, region, s, sound, sound.lower >= config.target, chosen)

    fit = fit_s(env)
    if config.refit_envelope_in_s:
        # The transfer applies only from S: refit the envelope on the settled fit runs that
        # start in it (ε unchanged), relabel, regrow and recertify; keep the second round
        # unless it loses the target the first one met.
        in_s = fit.region.contains(phi[is_fit])
        safe_in_s = fit_safe & np.asarray(in_s)
        tail = settled_errors(fit_traces, config.settle_fraction)
        settled_in_s = [
            tr for tr, ok_, t in zip(fit_traces, safe_in_s, tail, strict=True) if ok_ and t <= eps
        ]
        if settled_in_s:
            env2 = fit_envelope(settled_in_s, eps, floor, config.envelope_quantile)
            second = fit_s(env2)
            if second.meets_target or not fit.meets_target:
                env, fit = env2, second
    labels, region = fit.labels, fit.region
    ok_hold = labels.success[is_hold]
    phi_hold = phi[is_hold]
    in_hold = region.contains(phi_hold)
    cover = estimate(
        int((in_hold & ok_hold).sum()),
        int(ok_hold.sum()),
        config.confidence,
        config.interval_method,
    )
    at_hold = labels.within_eps_at_dt_min[is_hold]
    within = estimate(
        int((at_hold & in_hold).sum()),
        int(in_hold.sum()),
        config.confidence,
        config.interval_method,
    )
    settings = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(config).items()}
    settings["envelope_runs"] = env.n_runs
    settings["envelope_missed"] = env.n_missed
    # what chose the scale (the selection split, or the held-out one when select_fraction = 0)
    settings["scale_selection"] = fit.selection.as_dict()
    return IdentifiedRoa(
        primitive=primitive,
        feature_id=feature_id,
        feature_names=tuple(feature_names),
        feature_units=tuple(feature_units),
        region=region,
        scale=fit.scale,
        m=env.m,
        alpha_per_s=env.alpha_per_s,
        epsilon=eps,
        deviation_floor=floor,
        tau_c_s=env.tau_c_s,
        target=config.target,
        confidence=config.confidence,
        interval_method=config.interval_method,
        soundness=fit.soundness,
        coverage=cover,
        within_eps_at_dt_min=within,
        meets_target=fit.meets_target,
        n_samples=n_samples,
        n_fit=n_fit,
        n_holdout=n_holdout,
        n_trial_errors=n_errors,
        campaign_seed=int(campaign_seed),
        system=system,
        system_params=dict(system_params or {}),
        settings=settings,
        code_version=code_version(),
        n_select=n_select,
        stack=stack_versions("mp-ompl"),
        dead_time=bool(np.any(dead_times(table) > 0.0)),
    )


def run_identification_campaign(
    system: str, system_params: Mapping[str, Any], *, n_samples: int, seed: int, **campaign: Any
) -> pd.DataFrame:
    """The campaign of :func:`identification_trial` (keyword arguments: :func:`run_campaign`'s)."""
    params = {SYSTEM_KEY: system, **system_params}
    campaign.setdefault("description", f"identify {system}")
    return run_campaign(identification_trial, params, n_trials=n_samples, seed=seed, **campaign)


def estimate_roa(
    system: str,
    system_params: Mapping[str, Any] | None = None,
    *,
    n_samples: int,
    seed: int,
    config: FitConfig = FitConfig(),
    out_dir: str | os.PathLike[str] | None = None,
    **campaign: Any,
) -> tuple[IdentifiedRoa, pd.DataFrame]:
    """Run the campaign, fit, and (with ``out_dir``) write the table, the data file and figures.

    ``out_dir`` receives ``<primitive>.parquet`` (resumable: pass ``resume=True``),
    ``<primitive>.json``, ``<primitive>_starts.png`` and ``<primitive>_envelope.png``.
    Remaining keyword arguments go to :func:`~mp_ompl.campaign.run_campaign` (backend,
    n_workers, scheduler_address, timeout_s, progress, resume, flush_every).
    """
    params = dict(system_params or {})
    sys_obj = build_system(system, params)
    name = sys_obj.primitive.name
    out = None if out_dir is None else Path(out_dir)
    if out is not None:
        campaign["out_path"] = out / f"{name}.parquet"
    table = run_identification_campaign(system, params, n_samples=n_samples, seed=seed, **campaign)
    feats = sys_obj.features
    result = fit_roa(
        table,
        primitive=name,
        feature_id=feats.feature_id,
        feature_names=feats.names,
        feature_units=feats.units,
        campaign_seed=seed,
        system=system,
        system_params=params,
        config=config,
    )
    if out is not None:
        from mp_ompl.identify.figures import plot_envelope, plot_starts

        result.save(out / f"{name}.json")
        plot_starts(result, table, out / f"{name}_starts.png")
        plot_envelope(result, table, out / f"{name}_envelope.png")
    return result, table


class Validation(NamedTuple):
    """Fresh-sample measurement of an identified primitive (the ``roa validate`` JSON)."""

    primitive: str
    samples: int
    soundness: BinomialEstimate
    coverage: BinomialEstimate
    within_eps_at_dt_min: BinomialEstimate
    n_trial_errors: int
    exit_tube: ExitTube | None = None

    def as_dict(self) -> dict[str, Any]:
        return {
            "primitive": self.primitive,
            "samples": self.samples,
            "soundness": self.soundness.as_dict(),
            "coverage": self.coverage.as_dict(),
            "within_eps_at_dt_min": self.within_eps_at_dt_min.as_dict(),
            "trial_errors": self.n_trial_errors,
            "exit_tube": None if self.exit_tube is None else self.exit_tube.to_dict(),
        }


def validate_table(
    result: IdentifiedRoa,
    table: pd.DataFrame,
    tube_quantile: float = 0.95,
    seed: int = -1,
    tube_feature_names: tuple[str, ...] | None = None,
) -> Validation:
    """Soundness, coverage and within-ε-at-Δt_min of ``result`` on a fresh campaign table.

    Trials that raised have no features to place in or out of S: they are counted
    (``n_trial_errors``) and left out of the rates. S = C ∩ region, as in :func:`fit_roa`:
    a start outside C (``x0_in_safe_set`` false) is outside S whatever its features.

    ``tube_feature_names``: the table's features when it recorded more than S reads (see
    :func:`validate_roa`'s ``record_params``): S reads the first ``len(result.feature_names)``
    columns and the exit tube covers them all. None: the table's features are S's.

    Raises:
        OutOfRangeError: ``tube_feature_names`` does not start with S's, or the table's
            features are not as many as named.
    """
    names = _tube_names(result, tube_feature_names)
    rows = ok_rows(table)
    if rows.empty:
        raise SolverError("identify", "every validation trial raised")
    phi = features_of(rows)  # (r, k') with k' >= S's k
    if phi.shape[1] != len(names):
        raise OutOfRangeError("features size", phi.shape[1], f"{len(names)} ({', '.join(names)})")
    lab = label_runs(rows, result.m, result.alpha_per_s, result.epsilon, result.deviation_floor)
    inside = result.region.contains(phi[:, : len(result.feature_names)])
    if "x0_in_safe_set" in rows.columns:
        inside = inside & rows["x0_in_safe_set"].fillna(False).to_numpy(bool)
    conf, meth = result.confidence, result.interval_method
    sound = estimate(int((lab.success & inside).sum()), int(inside.sum()), conf, meth)
    cover = estimate(int((lab.success & inside).sum()), int(lab.success.sum()), conf, meth)
    within = estimate(int((lab.within_eps_at_dt_min & inside).sum()), int(inside.sum()), conf, meth)
    tube = exit_tube_of(
        result, rows, lab, inside, quantile=tube_quantile, seed=seed, feature_names=names
    )
    return Validation(
        result.primitive, len(table), sound, cover, within, len(table) - len(rows), tube
    )


def _tube_names(
    result: IdentifiedRoa, names: tuple[str, ...] | None, field: str = "tube_feature_names"
) -> tuple[str, ...]:
    """The exit tube's feature names: S's, or ``names`` when they extend S's (else
    OutOfRangeError naming ``field``)."""
    if names is None:
        return tuple(result.feature_names)
    names, k = tuple(names), len(result.feature_names)
    if names[:k] != tuple(result.feature_names):
        raise OutOfRangeError(
            field, names, f"features starting with S's {tuple(result.feature_names)}"
        )
    return names


def exit_tube_of(
    result: IdentifiedRoa,
    rows: pd.DataFrame,
    labels: RunLabels,
    inside: np.ndarray,
    quantile: float = 0.95,
    seed: int = -1,
    feature_names: tuple[str, ...] | None = None,
) -> ExitTube | None:
    """The exit tube (:mod:`mp_ompl.tube`) over the rows that start in S and succeed, each
    read after its own Δt_min (at the last grid time <= it, ``TUBE_GRID_S``); None when
    the table has no tube columns (made before them) or no such row. ``feature_names``:
    the tube columns' features (default S's; see :func:`validate_table`).

    Raises:
        OutOfRangeError: the tube columns were recorded over other features (their size).
    """
    if "tube_low" not in rows.columns:
        return None
    names = _tube_names(result, feature_names)
    k = len(names)
    grid = np.asarray(TUBE_GRID_S)
    lows, highs = [], []
    picked = np.flatnonzero(labels.success & inside).tolist()
    size = np.asarray(rows["tube_low"].iloc[picked[0]]).size if picked else len(grid) * k
    if size != len(grid) * k:
        raise OutOfRangeError(
            "tube_low size",
            size,
            f"{len(grid) * k} ({len(grid)} grid times x the {k} features of {result.feature_id})",
        )
    for i in picked:
        g = max(int(np.searchsorted(grid, labels.dt_min_s[i], side="right")) - 1, 0)
        lo = np.asarray(rows["tube_low"].iloc[i], dtype=float).reshape(len(grid), k)[g]
        hi = np.asarray(rows["tube_high"].iloc[i], dtype=float).reshape(len(grid), k)[g]
        if np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)):  # NaN: the run ended first
            lows.append(lo)
            highs.append(hi)
    if not lows:
        return None
    return measure_exit_tube(names, np.array(lows), np.array(highs), quantile, seed)


def validate_roa(
    result: IdentifiedRoa,
    *,
    n_samples: int,
    seed: int,
    record_params: Mapping[str, Any] | None = None,
    **campaign: Any,
) -> tuple[Validation, pd.DataFrame]:
    """Run ``n_samples`` fresh trials (use a seed other than the estimate's) and measure.

    ``record_params``: system parameters over the file's, for runs that record more
    features than S reads, appended after S's (an A1 primitive's ``leg_fold``). S is
    measured over its own features; the exit tube covers them all, so that the next
    primitives' sets over the extra features can read this primitive's predictions.

    Raises:
        OutOfRangeError: ``seed`` equal to the campaign seed that made ``result``;
            ``record_params`` whose features do not extend S's.
    """
    if seed == result.campaign_seed:
        raise OutOfRangeError("seed", seed, f"any seed but the estimate's ({result.campaign_seed})")
    params, names = dict(result.system_params), None
    if record_params:
        params.update(record_params)
        recorded = build_system(result.system, params).features.names
        names = _tube_names(result, recorded, f"record_params={dict(record_params)} features")
    table = run_identification_campaign(
        result.system, params, n_samples=n_samples, seed=seed, **campaign
    )
    return validate_table(result, table, seed=seed, tube_feature_names=names), table
