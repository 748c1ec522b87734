"""Identification of a primitive's convergence (M, α, ε) and safe RoA S from closed-loop runs.

Robot-agnostic: it imports no simulator. A robot package supplies a system factory (see
:mod:`mp_ompl.identify.system`): the primitive, a sampler of (x0, ξ, t0), a rollout that
returns the closed-loop trajectory and a safe flag, and a feature map. The campaign engine
(:mod:`mp_ompl.campaign`) runs the samples; :func:`fit_roa` turns its table into an
:class:`IdentifiedRoa`, a versioned data file that builds the primitive's StateSet and
ExponentialConvergence.
"""

from mp_ompl.identify.binomial import (
    BinomialEstimate,
    clopper_pearson_bounds,
    estimate,
    normal_quantile,
    wilson_bounds,
)
from mp_ompl.identify.envelope import (
    Envelope,
    FlooredExponentialConvergence,
    Trace,
    choose_epsilon,
    dt_min_s,
    fit_envelope,
    settled_errors,
)
from mp_ompl.identify.estimate import (
    FitConfig,
    RunLabels,
    Validation,
    estimate_roa,
    fit_roa,
    label_runs,
    run_identification_campaign,
    validate_roa,
    validate_table,
)
from mp_ompl.identify.features import CoordinateFeatures, FeatureMap, FunctionFeatures
from mp_ompl.identify.region import FeatureRegion, certify_scale, grow_region
from mp_ompl.identify.result import FORMAT, FORMAT_VERSION, IdentifiedRoa, code_version
from mp_ompl.identify.system import (
    ClosedLoopRun,
    IdentificationSystem,
    StartSample,
    build_system,
    identification_trial,
    tracking_errors,
)

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "BinomialEstimate",
    "ClosedLoopRun",
    "CoordinateFeatures",
    "Envelope",
    "FeatureMap",
    "FeatureRegion",
    "FitConfig",
    "FlooredExponentialConvergence",
    "FunctionFeatures",
    "IdentificationSystem",
    "IdentifiedRoa",
    "RunLabels",
    "StartSample",
    "Trace",
    "Validation",
    "build_system",
    "certify_scale",
    "choose_epsilon",
    "clopper_pearson_bounds",
    "code_version",
    "dt_min_s",
    "estimate",
    "estimate_roa",
    "fit_envelope",
    "fit_roa",
    "grow_region",
    "identification_trial",
    "label_runs",
    "normal_quantile",
    "run_identification_campaign",
    "settled_errors",
    "tracking_errors",
    "validate_roa",
    "validate_table",
    "wilson_bounds",
]
